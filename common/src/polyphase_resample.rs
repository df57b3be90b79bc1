//! [`PolyphaseResampler`]: change a signal's length by a rational factor `p / q` with an
//! anti-aliasing, Kaiser-windowed lowpass, as MATLAB's (and Octave's) `resample(x, p, q)`.
//!
//! The signal is (conceptually) upsampled by `p` with zeros, filtered by a linear-phase FIR `h`
//! of odd length `2 K + 1` centred on tap `K`, and kept every `q`-th sample. Written out, the
//! `ceil(n p / q)` outputs are
//!
//! ```text
//! y[m] = sum_n x[n] h[K + m q - n p]        (taps outside 0..=2K are zero)
//! h[k] = p (1 / M) sinc((k - K) / M) w_kaiser(k; beta),   M = max(p, q),  sinc(t) = sin(pi t) / (pi t)
//! ```
//!
//! i.e. an ideal lowpass at `1 / (2 M)` cycles per upsampled sample (the lower of the two Nyquist
//! rates), with gain `p` to restore the level lost to the zeros, windowed by a Kaiser window.
//! MATLAB's `resample` and `upfirdn` place the filter exactly so (its delay compensation drops the
//! first `K / q` outputs), which is the formula above. The designs differ only in `K` and `beta`:
//!
//! | design | half-length `K` | `beta` | |
//! |---|---|---|---|
//! | [`FilterDesign::Matlab`] | `10 M` | 5 | MATLAB `resample`: `firls` of the ideal lowpass, which for one band edge is the truncated sinc |
//! | [`FilterDesign::Octave`] | `ceil(52 / (28.714 f_c / 10))`, `f_c = 1/(2M)` | `0.1102 (60 - 8.7)` | Octave signal 1.4.3: 60 dB stop band, roll-off `f_c / 10` |
//!
//! SciPy's `resample_poly` uses MATLAB's `K` and `beta` but normalises the taps to a DC gain of
//! exactly `p`; the difference from the MATLAB design is that rescaling (a few parts in 10^4).

/// Which `resample` the filter reproduces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FilterDesign {
    /// MATLAB's `resample(x, p, q)`: `K = 10 max(p, q)`, Kaiser `beta = 5` (the default).
    #[default]
    Matlab,
    /// GNU Octave signal package's `resample`: 60 dB rejection, roll-off `f_c / 10`.
    Octave,
}

clip_operators::named_variants!(FilterDesign, "resampling filter", {
    Matlab => "matlab", "MATLAB's resample: 10 max(p, q) taps each side, Kaiser beta 5",
    Octave => "octave", "GNU Octave's resample: 60 dB Kaiser design",
});

/// A rational resampler `p / q` (reduced by their greatest common divisor).
#[derive(Debug, Clone, PartialEq)]
pub struct PolyphaseResampler {
    p: usize,
    q: usize,
    half: usize,
    taps: Vec<f64>,
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The modified Bessel function of the first kind, order 0, by its power series (converges for
/// every argument; terms are added until they stop changing the sum).
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let mut term = 1.0;
    let mut sum = 1.0;
    for k in 1..500 {
        term *= q / (k as f64 * k as f64);
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

fn sinc(t: f64) -> f64 {
    if t == 0.0 {
        1.0
    } else {
        let a = std::f64::consts::PI * t;
        a.sin() / a
    }
}

impl PolyphaseResampler {
    /// Resampling by `p / q` with `design`'s filter.
    ///
    /// # Errors
    /// `p` or `q` is zero, or the filter would exceed 10^7 taps.
    pub fn new(p: usize, q: usize, design: FilterDesign) -> Result<Self, String> {
        if p == 0 || q == 0 {
            return Err(format!("resample factors must be positive, got {p} / {q}"));
        }
        let g = gcd(p, q);
        let (p, q) = (p / g, q / g);
        let m = p.max(q) as f64;
        let (half, beta) = match design {
            FilterDesign::Matlab => (10 * p.max(q), 5.0),
            FilterDesign::Octave => {
                let fc = 1.0 / (2.0 * m);
                let rejection_db = 60.0;
                let half = ((rejection_db - 8.0) / (28.714 * fc / 10.0)).ceil() as usize;
                (half, 0.1102 * (rejection_db - 8.7))
            }
        };
        if half > 5_000_000 {
            return Err(format!("resample {p} / {q} needs {} taps", 2 * half + 1));
        }
        let len = 2 * half + 1;
        let i0_beta = bessel_i0(beta);
        let taps = (0..len)
            .map(|k| {
                let r = 2.0 * k as f64 / (len - 1) as f64 - 1.0;
                let w = bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0_beta;
                p as f64 / m * sinc((k as f64 - half as f64) / m) * w
            })
            .collect();
        Ok(PolyphaseResampler { p, q, half, taps })
    }

    /// A resampler from `input_len` samples to `output_len` samples (`p / q = output / input`).
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn between_lengths(
        input_len: usize,
        output_len: usize,
        design: FilterDesign,
    ) -> Result<Self, String> {
        Self::new(output_len, input_len, design)
    }

    /// The reduced factors `(p, q)`.
    pub fn factors(&self) -> (usize, usize) {
        (self.p, self.q)
    }

    /// The filter taps `h` (length `2 K + 1`, centre tap `K`).
    pub fn taps(&self) -> &[f64] {
        &self.taps
    }

    /// The number of outputs for `input_len` inputs: `ceil(input_len p / q)`.
    pub fn output_len(&self, input_len: usize) -> usize {
        (input_len * self.p).div_ceil(self.q)
    }

    /// Resamples `x` into `out` (`out.len()` must be [`output_len`](Self::output_len)`(x.len())`).
    ///
    /// # Panics
    /// When `out` has the wrong length (a programming error, not a data error).
    pub fn apply(&self, x: &[f64], out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.output_len(x.len()),
            "resample output length"
        );
        let (p, q, half) = (self.p as i64, self.q as i64, self.half as i64);
        let last_tap = self.taps.len() as i64 - 1;
        let n_max = x.len() as i64 - 1;
        for (m, o) in out.iter_mut().enumerate() {
            // Taps k = half + m q - n p in 0..=last_tap  <=>  n in [ceil((c - last)/p), floor(c/p)].
            let c = half + m as i64 * q;
            let n_hi = (c / p).min(n_max);
            let n_lo = ((c - last_tap) + p - 1).div_euclid(p).max(0);
            let mut acc = 0.0;
            let mut n = n_lo;
            while n <= n_hi {
                acc += x[n as usize] * self.taps[(c - n * p) as usize];
                n += 1;
            }
            *o = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_i0_matches_known_values() {
        // Abramowitz & Stegun table 9.8: I0(1) = 1.266065878, I0(5) = 27.23987182.
        assert!((bessel_i0(1.0) - 1.266_065_877_752_008_4).abs() < 1e-14);
        assert!((bessel_i0(5.0) - 27.239_871_823_604_45).abs() < 1e-11);
    }

    #[test]
    fn identity_ratio_returns_the_signal() {
        let r = PolyphaseResampler::new(3, 3, FilterDesign::Matlab).unwrap();
        assert_eq!(r.factors(), (1, 1));
        let x: Vec<f64> = (0..20).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut y = vec![0.0; 20];
        r.apply(&x, &mut y);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() < 1e-12, "{a} {b}");
        }
    }

    #[test]
    fn slow_sinusoid_survives_a_rational_change_of_rate() {
        // 240 -> 174 samples of a sinusoid well inside the pass band: the output samples the same
        // continuous signal at the new rate, away from the edges (where the filter sees zeros).
        for design in [FilterDesign::Matlab, FilterDesign::Octave] {
            let r = PolyphaseResampler::between_lengths(240, 174, design).unwrap();
            let f = 3.0 / 240.0;
            let x: Vec<f64> = (0..240)
                .map(|n| (2.0 * std::f64::consts::PI * f * n as f64).cos())
                .collect();
            let mut y = vec![0.0; 174];
            r.apply(&x, &mut y);
            for (m, &v) in y.iter().enumerate().skip(30).take(114) {
                let t = m as f64 * 240.0 / 174.0;
                let want = (2.0 * std::f64::consts::PI * f * t).cos();
                assert!((v - want).abs() < 2e-3, "{design:?} m {m}: {v} vs {want}");
            }
        }
    }
}
