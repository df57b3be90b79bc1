//! [`SensorNoise`]: photon (Poisson) and read (Gaussian) noise on simulated measurements, from a
//! seeded counter-based generator (reproducible on every platform and thread count).

use crate::ImagingError;

/// A small seeded generator: splitmix64 (Steele, Lea and Flood 2014), uniform and normal draws.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator started at `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `(0, 1)` (never exactly 0 or 1).
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// Poisson with mean `mean >= 0`: Knuth's product of uniforms below 30, the normal
    /// approximation `round(mean + sqrt(mean) z)` (clamped at 0) above, where its error in the
    /// variance is below 2 %.
    pub fn poisson(&mut self, mean: f64) -> f64 {
        if mean <= 0.0 {
            return 0.0;
        }
        if mean < 30.0 {
            let limit = (-mean).exp();
            let mut k = 0.0;
            let mut p = self.uniform();
            while p > limit {
                k += 1.0;
                p *= self.uniform();
            }
            k
        } else {
            (mean + mean.sqrt() * self.normal()).round().max(0.0)
        }
    }
}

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
