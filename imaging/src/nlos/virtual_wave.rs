//! [`VirtualWave`]: the phasor-field virtual illumination (Liu et al., "Non-line-of-sight
//! imaging using phasor-field virtual wave optics", Nature 572 (2019)): a Gaussian-windowed
//! carrier of wavelength `lambda` with `cycles` periods, which turns each wall pixel's
//! transient into the complex field the virtual wave would have produced there.
//!
//! With bin `d` (metres of path), the kernel is sampled as LIFT's `Generate_phasor_data.m`
//! does: `P = round(cycles lambda / d)` taps, a cycle of `C = round(lambda / d)` taps,
//!
//! ```text
//! g_k = exp(-t_k^2 / (2 sigma^2)),   t_k = d (k - P/2),   sigma = cycles lambda / 6,   k = 1..P
//! cos_k = cos(2 pi k / C) g_k,       sin_k = sin(2 pi k / C) g_k
//! ```
//!
//! and each series is convolved with both (`conv(.., 'same')`): the real and imaginary parts of
//! the phasor data. In the frequency domain the same wave is a Gaussian around the carrier
//! `k_c = 2 pi / lambda` (rad per metre of path) with standard deviation `1 / sigma`; the
//! frequency-domain methods keep the DFT bins within 3 standard deviations of it
//! ([`VirtualWave::band`]).

use super::NlosError;

/// The virtual wave: wavelength and number of cycles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualWave {
    /// The carrier wavelength, metres (LIFT: 8 voxels of 6 mm = 48 mm).
    pub wavelength_m: f64,
    /// Cycles under the Gaussian envelope (LIFT: 3).
    pub cycles: f64,
}

/// The default wavelength on walls coarser than LIFT's, in wall spacings (above the Nyquist
/// minimum of 2, with a margin).
pub const WAVELENGTH_PER_SPACING: f64 = 2.5;

impl Default for VirtualWave {
    /// LIFT's published wave: 48 mm, 3 cycles.
    fn default() -> Self {
        VirtualWave {
            wavelength_m: 0.048,
            cycles: 3.0,
        }
    }
}

/// One kept frequency of a transient's DFT: its bin, its wavenumber `2 pi j / (nt d)` (rad per
/// metre of path) and the virtual wave's spectral weight there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandBin {
    /// The DFT bin `j`.
    pub bin: usize,
    /// Radians per metre of path.
    pub wavenumber: f64,
    /// `exp(-(k - k_c)^2 sigma^2 / 2)`.
    pub weight: f64,
}

impl VirtualWave {
    /// A checked wave.
    ///
    /// # Errors
    /// A wavelength or cycle count that is not positive and finite.
    pub fn new(wavelength_m: f64, cycles: f64) -> Result<Self, NlosError> {
        if !(wavelength_m > 0.0 && wavelength_m.is_finite()) {
            return Err(NlosError::invalid(
                "wavelength",
                wavelength_m,
                "must be positive (metres)",
            ));
        }
        if !(cycles > 0.0 && cycles.is_finite()) {
            return Err(NlosError::invalid("cycles", cycles, "must be positive"));
        }
        Ok(VirtualWave {
            wavelength_m,
            cycles,
        })
    }

    /// The wavelength the phasor methods use on a wall sampled every `spacing_m` metres when none
    /// is asked for: LIFT's published 48 mm, raised to [`WAVELENGTH_PER_SPACING`] times the
    /// spacing on coarser walls (a wave sampled fewer than twice a wavelength aliases, and the
    /// reconstruction is noise).
    pub fn default_wavelength_for(spacing_m: Option<f64>) -> f64 {
        let published = VirtualWave::default().wavelength_m;
        match spacing_m {
            Some(s) if s.is_finite() && s > 0.0 => published.max(WAVELENGTH_PER_SPACING * s),
            _ => published,
        }
    }

    /// Refuses a wavelength the wall cannot sample: below twice its spacing (Nyquist along the
    /// wall), naming the shortest it can.
    ///
    /// # Errors
    /// `wavelength_m < 2 spacing_m`.
    pub fn check_sampled_by(&self, spacing_m: Option<f64>) -> Result<(), NlosError> {
        match spacing_m {
            Some(s) if self.wavelength_m < 2.0 * s => Err(NlosError::invalid(
                "wavelength",
                self.wavelength_m,
                format!(
                    "is below twice the wall's spacing ({s:.4} m): the virtual wave aliases and the volume is noise; use at least {:.4} m",
                    2.0 * s
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The envelope's standard deviation, `cycles lambda / 6` metres.
    pub fn sigma_m(&self) -> f64 {
        self.cycles * self.wavelength_m / 6.0
    }

    /// LIFT's `(cos, sin)` kernels for bins of `bin_m` metres (single precision, as there).
    ///
    /// # Errors
    /// A wavelength shorter than two bins (the carrier is not sampled).
    pub fn lift_kernels(&self, bin_m: f64) -> Result<(Vec<f32>, Vec<f32>), NlosError> {
        let cycle = (self.wavelength_m / bin_m).round();
        if cycle < 2.0 {
            return Err(NlosError::invalid(
                "wavelength",
                self.wavelength_m,
                format!("is under two bins of {bin_m} m: the carrier is not sampled"),
            ));
        }
        let taps = (self.cycles * self.wavelength_m / bin_m).round() as usize;
        let sigma = self.sigma_m();
        let mut cos = Vec::with_capacity(taps);
        let mut sin = Vec::with_capacity(taps);
        for k in 1..=taps {
            let t = bin_m * (k as f64 - taps as f64 / 2.0);
            let g = (-(t * t) / (2.0 * sigma * sigma)).exp();
            let phase = 2.0 * std::f64::consts::PI * (1.0 / cycle * k as f64);
            cos.push((phase.cos() * g) as f32);
            sin.push((phase.sin() * g) as f32);
        }
        Ok((cos, sin))
    }

    /// The DFT bins of an `nt`-bin transient (bins of `bin_m` metres) within 3 standard
    /// deviations of the carrier, positive frequencies only.
    ///
    /// # Errors
    /// A carrier above the Nyquist frequency, or no bin in the band.
    pub fn band(&self, nt: usize, bin_m: f64) -> Result<Vec<BandBin>, NlosError> {
        let kc = 2.0 * std::f64::consts::PI / self.wavelength_m;
        let sigma_k = 1.0 / self.sigma_m();
        let dk = 2.0 * std::f64::consts::PI / (nt as f64 * bin_m);
        if kc + 3.0 * sigma_k > std::f64::consts::PI / bin_m {
            return Err(NlosError::invalid(
                "wavelength",
                self.wavelength_m,
                format!("the virtual wave's band exceeds the Nyquist limit of {bin_m} m bins"),
            ));
        }
        let band: Vec<BandBin> = (1..nt / 2)
            .map(|j| (j, j as f64 * dk))
            .filter(|(_, k)| (k - kc).abs() <= 3.0 * sigma_k)
            .map(|(bin, k)| BandBin {
                bin,
                wavenumber: k,
                weight: (-0.5 * ((k - kc) / sigma_k).powi(2)).exp(),
            })
            .collect();
        if band.is_empty() {
            return Err(NlosError::invalid(
                "time window",
                nt,
                "is too short to resolve the virtual wave's band",
            ));
        }
        Ok(band)
    }
}

/// MATLAB's `conv(u, v, 'same')`: `out[t] = sum_k u[t + floor(P/2) - k] v[k]` (zero outside).
/// Each output is a dot product of two contiguous slices (`v` reversed beforehand by the caller:
/// `reversed[m] = v[P - 1 - m]`), so it vectorises.
pub(crate) fn convolve_same(out: &mut [f64], u: &[f64], reversed: &[f64]) {
    let p = reversed.len();
    let offset = p / 2;
    let n = u.len();
    for (t, o) in out.iter_mut().enumerate() {
        // k runs over max(0, i + 1 - n) ..= min(p - 1, i) with i = t + offset; u index i - k.
        let i = t + offset;
        let k_lo = (i + 1).saturating_sub(n);
        let k_hi = i.min(p - 1);
        if k_lo > k_hi {
            *o = 0.0;
            continue;
        }
        // u[i - k] for k = k_hi down to k_lo is u[i - k_hi ..= i - k_lo]; v[k] reversed is
        // reversed[p - 1 - k], from p - 1 - k_hi to p - 1 - k_lo.
        let us = &u[i - k_hi..=i - k_lo];
        let vs = &reversed[p - 1 - k_hi..=p - 1 - k_lo];
        *o = us.iter().zip(vs).map(|(a, b)| a * b).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clip_operators::physics::ROUNDED_SPEED_OF_LIGHT;

    /// The sliced convolution equals the definition term by term, for odd and even kernels
    /// longer and shorter than the signal.
    #[test]
    fn convolve_same_matches_the_definition() {
        for (n, p) in [(10, 3), (10, 4), (5, 8), (7, 7), (1, 2)] {
            let u: Vec<f64> = (0..n).map(|i| ((i * 7 % 5) as f64) - 1.5).collect();
            let v: Vec<f64> = (0..p).map(|k| 0.3 * k as f64 - 0.7).collect();
            let reversed: Vec<f64> = v.iter().rev().copied().collect();
            let mut out = vec![0.0; n];
            convolve_same(&mut out, &u, &reversed);
            for (t, &o) in out.iter().enumerate() {
                let i = (t + p / 2) as i64;
                let want: f64 = (0..p as i64)
                    .filter(|&k| (0..n as i64).contains(&(i - k)))
                    .map(|k| u[(i - k) as usize] * v[k as usize])
                    .sum();
                assert!((o - want).abs() < 1e-12, "n {n} p {p} t {t}: {o} vs {want}");
            }
        }
    }

    /// LIFT's published kernel sizes (DATA.md 3.6): 4.6 ps bins give C = 35, P = 104; 10 ps
    /// bins give C = 16, P = 48.
    #[test]
    fn lift_kernel_sizes_match_the_published_ones() {
        let wave = VirtualWave::default();
        let (cos, sin) = wave.lift_kernels(ROUNDED_SPEED_OF_LIGHT * 4.6e-12).unwrap();
        assert_eq!((cos.len(), sin.len()), (104, 104));
        let (cos, _) = wave.lift_kernels(ROUNDED_SPEED_OF_LIGHT * 10e-12).unwrap();
        assert_eq!(cos.len(), 48);
        // The envelope peaks mid-kernel: |cos| + |sin| is largest near P/2.
        let (c, s) = wave.lift_kernels(ROUNDED_SPEED_OF_LIGHT * 4.6e-12).unwrap();
        let mags: Vec<f32> = c.iter().zip(&s).map(|(a, b)| a.hypot(*b)).collect();
        let peak = mags
            .iter()
            .enumerate()
            .fold((0, 0.0f32), |a, (i, &m)| if m > a.1 { (i, m) } else { a });
        assert!((peak.0 as i64 - 51).abs() <= 1, "peak at {}", peak.0);
    }
}
