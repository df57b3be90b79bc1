//! Random vectors of the verification kit, from the seeded [`Xoshiro256PlusPlus`].

use crate::random::Xoshiro256PlusPlus;
use crate::Scalar;

/// The generator used across the kit: xoshiro256++, reproducible from a `u64` seed.
pub type TestRng = Xoshiro256PlusPlus;

/// A generator seeded with `seed`.
pub fn seeded_rng(seed: u64) -> TestRng {
    TestRng::seed_from_u64(seed)
}

/// A random scalar with real (and, for complex types, imaginary) part uniform in `[-1, 1)`.
pub fn random_scalar<T: Scalar>(rng: &mut TestRng) -> T {
    rng.uniform_scalar()
}

/// A vector of `n` [`random_scalar`]s.
pub fn random_vector<T: Scalar>(n: usize, rng: &mut TestRng) -> Vec<T> {
    rng.uniform_vector(n)
}
