//! [`SensorNoise`]: photon (Poisson) and read (Gaussian) noise on simulated measurements, from a
//! seeded [`SplitMix64`] (reproducible on every platform and thread count).

use clip_operators::random::SplitMix64;

use crate::ImagingError;

/// Photon and read noise of a detector: a clean value `v` (in scene units) becomes
///
/// ```text
/// v_noisy = (Poisson(g v) + sigma_read z) / g,     z ~ N(0, 1)
/// ```
///
/// with `g` photons per scene unit (the gain; large `g` is bright, low noise) and `sigma_read`
/// the read noise in photons. Negative clean values (which a physical intensity never has) count
/// as zero photons.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorNoise {
    /// Photons per unit of the clean signal.
    pub photons_per_unit: f64,
    /// Read-noise standard deviation, photons.
    pub read_noise: f64,
}

impl SensorNoise {
    /// Checks the parameters.
    ///
    /// # Errors
    /// A gain that is not positive and finite, or a read noise that is negative or not finite.
    pub fn new(photons_per_unit: f64, read_noise: f64) -> Result<Self, ImagingError> {
        if !(photons_per_unit.is_finite() && photons_per_unit > 0.0) {
            return Err(ImagingError::invalid(
                "photons per unit",
                photons_per_unit,
                "must be positive and finite",
            ));
        }
        if !(read_noise.is_finite() && read_noise >= 0.0) {
            return Err(ImagingError::invalid(
                "read noise",
                read_noise,
                "must be non-negative and finite",
            ));
        }
        Ok(SensorNoise {
            photons_per_unit,
            read_noise,
        })
    }

    /// Adds the noise to `values` in place, from `seed`.
    pub fn apply(&self, values: &mut [f64], seed: u64) {
        let mut rng = SplitMix64::new(seed);
        let g = self.photons_per_unit;
        for v in values.iter_mut() {
            let photons = rng.poisson(g * v.max(0.0));
            *v = (photons + self.read_noise * rng.normal()) / g;
        }
    }
}
