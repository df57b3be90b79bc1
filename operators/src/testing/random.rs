use rand::{RngExt, SeedableRng};

use crate::{RealScalar, Scalar};

/// The generator used across the kit: xoshiro256++, reproducible from a `u64` seed.
pub type TestRng = rand::rngs::Xoshiro256PlusPlus;

/// A generator seeded with `seed`.
pub fn seeded_rng(seed: u64) -> TestRng {
    TestRng::seed_from_u64(seed)
}

/// A random scalar with real (and, for complex types, imaginary) part uniform in `[-1, 1)`.
pub fn random_scalar<T: Scalar, R: rand::Rng + ?Sized>(rng: &mut R) -> T {
    let re: f64 = rng.random_range(-1.0..1.0);
    let im: f64 = if T::IS_COMPLEX {
        rng.random_range(-1.0..1.0)
    } else {
        0.0
    };
    T::from_parts(T::Real::from_f64_lossy(re), T::Real::from_f64_lossy(im))
}

/// A vector of `n` [`random_scalar`]s.
pub fn random_vector<T: Scalar, R: rand::Rng + ?Sized>(n: usize, rng: &mut R) -> Vec<T> {
    (0..n).map(|_| random_scalar(rng)).collect()
}
