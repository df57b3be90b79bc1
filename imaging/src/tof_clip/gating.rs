//! [`gate_bins`]: the time bins of a snapshot that hold signal, found from the data.

use serde::{Deserialize, Serialize};

use crate::ImagingError;

/// Settings of [`gate_bins`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GateParams {
    /// A bin is kept when its energy exceeds this fraction of the brightest bin's.
    pub relative: f64,
    /// ... and this many noise standard deviations above the median bin.
    pub noise_sigmas: f64,
    /// Kept bins are widened by this many bins on each side (the pulse's tails).
    pub dilate: usize,
}

impl Default for GateParams {
    /// 1e-3 of the brightest bin, 6 noise sigmas, widened by 2 bins.
    fn default() -> Self {
        GateParams {
            relative: 1e-3,
            noise_sigmas: 6.0,
            dilate: 2,
        }
    }
}

/// The bins a reconstruction solves, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gate {
    /// The kept bins, ascending.
    pub bins: Vec<usize>,
    /// The energy threshold a bin had to exceed.
    pub threshold: f64,
    /// The noise standard deviation of one bin's energy, from the median absolute deviation.
    pub noise_sigma: f64,
    /// Bins in the snapshot.
    pub total_bins: usize,
}

impl Gate {
    /// `first..end` of the kept bins (`0..0` when none).
    pub fn window(&self) -> std::ops::Range<usize> {
        match (self.bins.first(), self.bins.last()) {
            (Some(&f), Some(&l)) => f..l + 1,
            _ => 0..0,
        }
    }
}

/// Each bin's energy `sum_lines y[., t]` of a `[lines, bins]` snapshot.
pub(crate) fn bin_energy(snapshot: &[f64], bins: usize) -> Vec<f64> {
    let mut energy = vec![0.0; bins];
    for line in snapshot.chunks_exact(bins) {
        for (e, v) in energy.iter_mut().zip(line) {
            *e += v;
        }
    }
    energy
}

/// The median of `v` (which it sorts); 0 for no values.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// The bins of a `[lines, bins]` snapshot (time innermost) whose energy `E_t = sum_lines y[., t]`
/// holds signal: `E_t > max(relative max_t E_t, median E + noise_sigmas sigma)`, with the noise
/// `sigma = 1.4826 median |E - median E|` (the median absolute deviation, which the few signal
/// bins of a transient do not move), widened by `dilate` bins each side. Empty when the snapshot
/// has no positive energy.
///
/// # Errors
/// `bins = 0`, a snapshot that is not whole lines of `bins`, or a parameter that is negative or
/// not finite.
pub fn gate_bins(snapshot: &[f64], bins: usize, params: &GateParams) -> Result<Gate, ImagingError> {
    if bins == 0 || !snapshot.len().is_multiple_of(bins) {
        return Err(ImagingError::invalid(
            "snapshot",
            snapshot.len(),
            format!("must be whole lines of {bins} bins"),
        ));
    }
    for (name, v) in [
        ("relative", params.relative),
        ("noise_sigmas", params.noise_sigmas),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(ImagingError::invalid(
                name,
                v,
                "must be non-negative and finite",
            ));
        }
    }
    let energy = bin_energy(snapshot, bins);
    let mut sorted = energy.clone();
    let med = median(&mut sorted);
    let mut deviations: Vec<f64> = energy.iter().map(|e| (e - med).abs()).collect();
    let noise_sigma = 1.4826 * median(&mut deviations);
    let peak = energy.iter().copied().fold(0.0, f64::max);
    let threshold = (params.relative * peak).max(med + params.noise_sigmas * noise_sigma);
    let mut keep = vec![false; bins];
    if peak > 0.0 {
        for (t, &e) in energy.iter().enumerate() {
            if e > threshold {
                let lo = t.saturating_sub(params.dilate);
                let hi = (t + params.dilate + 1).min(bins);
                keep[lo..hi].iter_mut().for_each(|k| *k = true);
            }
        }
    }
    Ok(Gate {
        bins: (0..bins).filter(|&t| keep[t]).collect(),
        threshold,
        noise_sigma,
        total_bins: bins,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clip_operators::random::SplitMix64;

    #[test]
    fn the_gate_keeps_the_pulses_and_drops_the_noise() {
        let (lines, bins) = (50, 400);
        let mut rng = SplitMix64::new(7);
        let mut y: Vec<f64> = (0..lines * bins).map(|_| rng.normal()).collect();
        for line in y.chunks_exact_mut(bins) {
            for (t, v) in line.iter_mut().enumerate() {
                for centre in [100.0, 250.0] {
                    *v += 20.0 * (-0.5 * ((t as f64 - centre) / 2.0).powi(2)).exp();
                }
            }
        }
        let gate = gate_bins(&y, bins, &GateParams::default()).unwrap();
        // Noise of one bin's energy: sqrt(50) ~ 7.1; the pulses' tails (a tenth of the bins)
        // widen the MAD estimate, to within 30 % (8.6 here).
        assert!(
            (gate.noise_sigma / 50f64.sqrt() - 1.0).abs() < 0.3,
            "{}",
            gate.noise_sigma
        );
        for centre in [100, 250] {
            assert!((centre - 6..=centre + 6).all(|t| gate.bins.contains(&t)));
        }
        assert!(gate
            .bins
            .iter()
            .all(|&t| (88..=112).contains(&t) || (238..=262).contains(&t)));
        assert_eq!(
            gate.window(),
            gate.bins[0]..gate.bins[gate.bins.len() - 1] + 1
        );
        assert!(gate_bins(&vec![0.0; 40], 40, &GateParams::default())
            .unwrap()
            .bins
            .is_empty());
        assert!(gate_bins(&y[..bins + 1], bins, &GateParams::default()).is_err());
        let bad = GateParams {
            relative: f64::NAN,
            ..GateParams::default()
        };
        assert!(gate_bins(&y, bins, &bad).is_err());
    }
}
