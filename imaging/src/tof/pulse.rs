//! [`PulseKernel`]: a Gaussian pulse sampled on time bins, its samples normalised so that the
//! photons it carries are kept even when it is narrower than a bin.

use clip_operators::ParameterError;

/// Pulse samples beyond this many standard deviations are dropped (below 1.5e-8 of the peak).
const PULSE_HALF_WIDTH_SIGMAS: f64 = 6.0;

/// A Gaussian pulse of standard deviation `sigma_bins` (in bins), sampled at bin centres:
/// `w_k = exp(-(k - c)^2 / (2 sigma^2)) / sum_j exp(-(j - c)^2 / (2 sigma^2))` for a pulse centred at
/// `c` bins, over the bins within six standard deviations of `c`.
#[derive(Debug, Clone)]
pub struct PulseKernel {
    sigma_bins: f64,
    reach: i64,
    weights: Vec<(i64, f64)>,
}

impl PulseKernel {
    /// A pulse of `sigma_bins` bins. Each [`deposit`](Self::deposit) costs `12 sigma_bins + 1`
    /// exponentials.
    ///
    /// # Errors
    /// A `sigma_bins` that is not positive and finite.
    pub fn new(sigma_bins: f64) -> Result<Self, ParameterError> {
        if !(sigma_bins > 0.0 && sigma_bins.is_finite()) {
            return Err(ParameterError::new(
                "pulse width",
                sigma_bins,
                "must be a positive and finite number of bins",
            ));
        }
        let reach = (PULSE_HALF_WIDTH_SIGMAS * sigma_bins).ceil() as i64;
        Ok(PulseKernel {
            sigma_bins,
            reach,
            weights: Vec::with_capacity(2 * reach.max(0) as usize + 1),
        })
    }

    /// Adds `photons` to `line`, spread over the bins around `centre` (in bins) by the pulse;
    /// bins outside the line lose their share.
    pub fn deposit(&mut self, line: &mut [f64], centre: f64, photons: f64) {
        let k0 = centre.round() as i64;
        self.weights.clear();
        let mut total = 0.0;
        for k in k0 - self.reach..=k0 + self.reach {
            let w = (-0.5 * ((k as f64 - centre) / self.sigma_bins).powi(2)).exp();
            self.weights.push((k, w));
            total += w;
        }
        for &(k, w) in &self.weights {
            if let Some(bin) = usize::try_from(k).ok().and_then(|k| line.get_mut(k)) {
                *bin += photons * w / total;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pulse_keeps_its_photons_and_its_mean_time() {
        for (sigma, centre) in [(0.3, 50.2), (2.5, 40.7), (7.0, 49.5)] {
            let mut line = vec![0.0; 100];
            let mut pulse = PulseKernel::new(sigma).unwrap();
            pulse.deposit(&mut line, centre, 3.0);
            let total: f64 = line.iter().sum();
            let mean = line
                .iter()
                .enumerate()
                .map(|(k, v)| k as f64 * v)
                .sum::<f64>()
                / total;
            assert!((total - 3.0).abs() < 1e-12, "sigma {sigma}");
            // Narrow pulses sample to an uneven mean; wide ones are centred to 1e-7 bins (the
            // 6-sigma window is centred on the nearest bin, not on the pulse).
            let tol = if sigma < 1.0 { 0.2 } else { 1e-7 };
            assert!(
                (mean - centre).abs() < tol,
                "sigma {sigma}: {mean} vs {centre}"
            );
        }
        // Off the line: its photons are lost, nothing is written out of bounds.
        let mut line = vec![0.0; 10];
        PulseKernel::new(1.0)
            .unwrap()
            .deposit(&mut line, -20.0, 1.0);
        assert_eq!(line.iter().sum::<f64>(), 0.0);
    }
}
