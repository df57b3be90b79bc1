//! Seeded pseudo-random generators: reproducible on every platform and thread count, with no
//! dependency.
//!
//! - [`SplitMix64`] (Steele, Lea and Flood 2014): the one splitmix generator of the workspace,
//!   with uniform, normal and Poisson draws (sensor noise) and its finaliser [`SplitMix64::mix`]
//!   (the counter-based hashes of the single-pixel codes);
//! - [`Xoshiro256PlusPlus`] (Blackman and Vigna 2018), seeded by [`SplitMix64`]: the start vectors
//!   of [`crate::analysis::opnorm`], the phase screens of [`crate::embodiments::caustic_psf`] and
//!   the test kit's random vectors. Seeding and uniform draws follow `rand` 0.10 bit for bit
//!   (`seed_from_u64`, `random_range(lo..hi)` on `f64`), so the values it gave before `rand` left
//!   the runtime dependencies are unchanged.

use crate::{RealScalar, Scalar};

/// The golden-ratio increment of splitmix64.
const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// splitmix64: a 64-bit counter passed through a bijective mixer.
///
/// ```text
/// state += 0x9e3779b97f4a7c15,   output = mix(state)
/// ```
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator started at `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The splitmix64 finaliser, a bijection of 64-bit words:
    /// `z ^= z >> 30; z *= 0xbf58476d1ce4e5b9; z ^= z >> 27; z *= 0x94d049bb133111eb; z ^= z >> 31`.
    #[inline(always)]
    pub fn mix(mut z: u64) -> u64 {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        Self::mix(self.state)
    }

    /// Uniform in `(0, 1)` (never exactly 0 or 1): `((bits >> 11) + 1/2) / 2^53`.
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

/// xoshiro256++: 256 bits of state, period `2^256 - 1`, seeded from a `u64` through
/// [`SplitMix64`] (the state words are its first four outputs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Xoshiro256PlusPlus {
    s: [u64; 4],
}

impl Xoshiro256PlusPlus {
    /// The generator seeded with `seed` (as `rand`'s `SeedableRng::seed_from_u64`).
    pub fn seed_from_u64(seed: u64) -> Self {
        let mut sm = SplitMix64::new(seed);
        Xoshiro256PlusPlus {
            s: [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()],
        }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[low, high)`: 52 random mantissa bits give `u` in `[0, 1)`, returned as
    /// `u (high - low) + low` (one draw; `rand`'s `random_range(low..high)` on `f64`).
    #[inline]
    pub fn uniform_in(&mut self, low: f64, high: f64) -> f64 {
        let u = f64::from_bits((self.next_u64() >> 12) | 0x3ff0_0000_0000_0000) - 1.0;
        u * (high - low) + low
    }

    /// Uniform in `0..n` (`n > 0`) by Lemire's multiply-shift; the bias is below `n / 2^64`.
    #[inline]
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }

    /// A scalar whose real part (and, for complex types, imaginary part) is uniform in `[-1, 1)`.
    pub fn uniform_scalar<T: Scalar>(&mut self) -> T {
        let re = self.uniform_in(-1.0, 1.0);
        let im = if T::IS_COMPLEX {
            self.uniform_in(-1.0, 1.0)
        } else {
            0.0
        };
        T::from_parts(T::Real::from_f64_lossy(re), T::Real::from_f64_lossy(im))
    }

    /// `n` [`uniform_scalar`](Self::uniform_scalar)s.
    pub fn uniform_vector<T: Scalar>(&mut self, n: usize) -> Vec<T> {
        (0..n).map(|_| self.uniform_scalar()).collect()
    }

    /// `true` with probability `p` (`p` in `[0, 1]`).
    #[inline]
    pub fn bernoulli(&mut self, p: f64) -> bool {
        self.uniform_in(0.0, 1.0) < p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference outputs of `rand` 0.10's `Xoshiro256PlusPlus::seed_from_u64(0)` (its own
    /// test `stable_seed_from_u64_and_from_seed`).
    #[test]
    fn xoshiro_matches_the_rand_reference_stream() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
        let expected: [u64; 10] = [
            5987356902031041503,
            7051070477665621255,
            6633766593972829180,
            211316841551650330,
            9136120204379184874,
            379361710973160858,
            15813423377499357806,
            15596884590815070553,
            5439680534584881407,
            1369371744833522710,
        ];
        for e in expected {
            assert_eq!(rng.next_u64(), e);
        }
    }

    /// splitmix64 from seed 0: the first outputs of the reference implementation (Vigna's
    /// `splitmix64.c`).
    #[test]
    fn splitmix_matches_the_reference_stream() {
        let mut rng = SplitMix64::new(0);
        assert_eq!(rng.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(rng.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(rng.next_u64(), 0x06c4_5d18_8009_454f);
    }

    #[test]
    fn uniform_draws_stay_in_range() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        for _ in 0..10_000 {
            let u = rng.uniform_in(-1.0, 1.0);
            assert!((-1.0..1.0).contains(&u));
            assert!(rng.below(13) < 13);
        }
        let mut sm = SplitMix64::new(3);
        let mean: f64 = (0..20_000).map(|_| sm.uniform()).sum::<f64>() / 20_000.0;
        // The mean of 20 000 uniforms has standard deviation 0.002.
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }
}
