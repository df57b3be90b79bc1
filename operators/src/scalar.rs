//! The element types operators act on: `f32`, `f64`, `Complex<f32>`, `Complex<f64>`.
//!
//! One trait, [`Scalar`], covers the four so that every operator, prior and solver is written once.
//! [`RealScalar`] is its real subset (`f32`, `f64`), the type of norms, step sizes and tolerances.

use std::fmt::{Debug, Display};
use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use num_complex::Complex;
use num_traits::{Float, FromPrimitive, One, ToPrimitive, Zero};
use rustfft::FftNum;

/// A field element an operator can act on: `f32`, `f64`, `Complex<f32>` or `Complex<f64>`.
///
/// Real scalars treat conjugation as the identity and drop imaginary parts given to
/// [`Scalar::from_parts`], so generic code (adjoints `A^H`, inner products `<u, v> = sum conj(u_i) v_i`)
/// is written once for both.
pub trait Scalar:
    Copy
    + Send
    + Sync
    + Debug
    + Display
    + Default
    + PartialEq
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Sum
    + bytemuck::Pod
    + 'static
{
    /// The real type underneath (`f32` for `f32` and `Complex<f32>`).
    type Real: RealScalar;

    /// Whether the type has an imaginary part.
    const IS_COMPLEX: bool;
    /// Short name used in reports: `f32`, `f64`, `c32`, `c64`.
    const NAME: &'static str;

    /// Embeds a real number.
    fn from_real(re: Self::Real) -> Self;
    /// Builds `re + i im`; real types drop `im`.
    fn from_parts(re: Self::Real, im: Self::Real) -> Self;
    /// Real part.
    fn re(self) -> Self::Real;
    /// Imaginary part (zero for real types).
    fn im(self) -> Self::Real;
    /// Complex conjugate (identity for real types).
    fn conj(self) -> Self;
    /// Squared modulus `|z|^2`.
    fn abs_sqr(self) -> Self::Real;
    /// `|z|^2` computed in f64 (no overflow or underflow for any f32 value, unlike
    /// `abs_sqr().to_f64_lossy()`, which squares in the type's own precision): what reductions use.
    #[inline(always)]
    fn abs_sqr_f64(self) -> f64 {
        self.to_c64().norm_sqr()
    }
    /// Modulus `|z|`, computed without intermediate overflow.
    fn modulus(self) -> Self::Real;
    /// Multiplies by a real number.
    fn scale(self, r: Self::Real) -> Self;
    /// `acc + self * r` with one rounding per part (fused multiply-add).
    ///
    /// Only worth calling inside kernels compiled with hardware FMA enabled (for example a
    /// `#[target_feature(enable = "fma")]` function): elsewhere it is a software `fma` call, far
    /// slower than `acc + self.scale(r)`.
    fn fused_scale_add(self, r: Self::Real, acc: Self) -> Self;
    /// `acc + self * r` with a separate multiply and add (what portable kernels and solvers use;
    /// the compiler vectorises it and contracts it to FMA where the target allows).
    #[inline(always)]
    fn scale_add(self, r: Self::Real, acc: Self) -> Self {
        acc + self.scale(r)
    }
    /// Whether both parts are finite (neither NaN nor infinite).
    fn is_finite_value(self) -> bool;

    /// The value as a double-precision complex number (for accumulations in tests and reports).
    fn to_c64(self) -> Complex<f64> {
        Complex::new(self.re().to_f64_lossy(), self.im().to_f64_lossy())
    }
    /// From a double-precision complex number; real types keep the real part.
    fn from_c64(z: Complex<f64>) -> Self {
        Self::from_parts(
            Self::Real::from_f64_lossy(z.re),
            Self::Real::from_f64_lossy(z.im),
        )
    }
    /// Converts from the complex type of the same precision (real types keep the real part).
    fn from_complex(z: Complex<Self::Real>) -> Self {
        Self::from_parts(z.re, z.im)
    }
    /// Converts into the complex type of the same precision.
    fn to_complex(self) -> Complex<Self::Real> {
        Complex::new(self.re(), self.im())
    }
    /// How many `Self` values hold one `Complex<Self::Real>` (2 for real types, 1 for complex).
    ///
    /// Operators that work in the Fourier domain size their scratch in units of `Self`, so a real
    /// operator asks for twice as many elements as the complex buffer it needs.
    const PER_COMPLEX: usize = if Self::IS_COMPLEX { 1 } else { 2 };
    /// Views a scratch buffer of `Self` as complex values of the same precision (`len / PER_COMPLEX`
    /// of them). Safe reinterpretation through `bytemuck`: `Complex<R>` is `repr(C)` of two `R`.
    fn as_complex_mut(buf: &mut [Self]) -> &mut [Complex<Self::Real>];
}

/// A real scalar (`f32` or `f64`): the type of norms, tolerances and step sizes.
pub trait RealScalar:
    Scalar<Real = Self> + Float + FftNum + FromPrimitive + ToPrimitive + PartialOrd + Sum
{
    /// Machine epsilon as `f64`.
    const EPS: f64;
    /// Converts from `f64`, rounding to the nearest representable value.
    fn from_f64_lossy(v: f64) -> Self;
    /// Converts to `f64` (exact).
    fn to_f64_lossy(self) -> f64;
    /// The dot-test tolerance of this precision (`testing::dot_test_tolerance`).
    const DOT_TEST_RTOL: f64;
}

macro_rules! real_scalar {
    ($t:ty, $name:literal, $cname:literal, $rtol:expr) => {
        impl Scalar for $t {
            type Real = $t;
            const IS_COMPLEX: bool = false;
            const NAME: &'static str = $name;
            #[inline(always)]
            fn from_real(re: $t) -> Self {
                re
            }
            #[inline(always)]
            fn from_parts(re: $t, _im: $t) -> Self {
                re
            }
            #[inline(always)]
            fn re(self) -> $t {
                self
            }
            #[inline(always)]
            fn im(self) -> $t {
                0.0
            }
            #[inline(always)]
            fn conj(self) -> Self {
                self
            }
            #[inline(always)]
            fn abs_sqr(self) -> $t {
                self * self
            }
            #[inline(always)]
            fn modulus(self) -> $t {
                self.abs()
            }
            #[inline(always)]
            fn scale(self, r: $t) -> Self {
                self * r
            }
            #[inline(always)]
            fn fused_scale_add(self, r: $t, acc: Self) -> Self {
                self.mul_add(r, acc)
            }
            #[inline(always)]
            fn is_finite_value(self) -> bool {
                self.is_finite()
            }
            fn as_complex_mut(buf: &mut [Self]) -> &mut [Complex<$t>] {
                let even = buf.len() - buf.len() % 2;
                bytemuck::cast_slice_mut(&mut buf[..even])
            }
        }
        impl RealScalar for $t {
            const EPS: f64 = <$t>::EPSILON as f64;
            const DOT_TEST_RTOL: f64 = $rtol;
            #[inline(always)]
            fn from_f64_lossy(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn to_f64_lossy(self) -> f64 {
                self as f64
            }
        }
        impl Scalar for Complex<$t> {
            type Real = $t;
            const IS_COMPLEX: bool = true;
            const NAME: &'static str = $cname;
            #[inline(always)]
            fn from_real(re: $t) -> Self {
                Complex::new(re, 0.0)
            }
            #[inline(always)]
            fn from_parts(re: $t, im: $t) -> Self {
                Complex::new(re, im)
            }
            #[inline(always)]
            fn re(self) -> $t {
                self.re
            }
            #[inline(always)]
            fn im(self) -> $t {
                self.im
            }
            #[inline(always)]
            fn conj(self) -> Self {
                Complex::new(self.re, -self.im)
            }
            #[inline(always)]
            fn abs_sqr(self) -> $t {
                self.re * self.re + self.im * self.im
            }
            #[inline(always)]
            fn modulus(self) -> $t {
                self.re.hypot(self.im)
            }
            #[inline(always)]
            fn scale(self, r: $t) -> Self {
                Complex::new(self.re * r, self.im * r)
            }
            #[inline(always)]
            fn fused_scale_add(self, r: $t, acc: Self) -> Self {
                Complex::new(self.re.mul_add(r, acc.re), self.im.mul_add(r, acc.im))
            }
            #[inline(always)]
            fn is_finite_value(self) -> bool {
                self.re.is_finite() && self.im.is_finite()
            }
            fn as_complex_mut(buf: &mut [Self]) -> &mut [Complex<$t>] {
                buf
            }
        }
    };
}

// Dot-test tolerances: rounding in an operator with `c` floating-point operations on each output's
// path perturbs `<Ax, y>` by at most about `c * eps * ||A|| ||x|| ||y||` (Cauchy-Schwarz on the
// per-entry relative errors). FFT-based operators have `c ~ 2 log2(N) <= 60` at the sizes we test and
// composition trees stack a few of them, so the tolerance allows `c ~ 4500` in f64 (1e-12) and
// `c ~ 80` in f32 (1e-5): both far below the `O(1)` error of a wrong adjoint.
real_scalar!(f32, "f32", "c32", 1e-5);
real_scalar!(f64, "f64", "c64", 1e-12);

/// Vectors shorter than this run the element-wise kernels and reductions below serially (and
/// allocation-free); longer ones are split over the rayon pool.
pub const PARALLEL_MIN_LEN: usize = 1 << 16;

/// Element-wise chunk of the parallel kernels (a few L2-sized pages of f32 or f64).
const PARALLEL_CHUNK: usize = 1 << 14;

/// Number of partial sums of a parallel reduction: fixed, so that the rounding of a long sum does
/// not depend on the number of threads or on how the pool splits the work.
pub const REDUCTION_BLOCKS: usize = 64;

/// Independent f64 accumulators of a [`LaneSum`]: with one running sum every add waits for the
/// one before it (about 4 cycles an element, slower than memory); with eight the adds pipeline
/// and vectorise.
pub const SUM_LANES: usize = 8;
// `LaneSum::total` spells out the pairwise tree of eight lanes.
const _: () = assert!(SUM_LANES == 8);

/// A sum of squares in [`SUM_LANES`] f64 lanes, the one summation of [`norm_sq_f64`] and
/// [`distance_f64`] within a block. Element `i` of a block goes to lane `i mod SUM_LANES`, and the
/// lanes are added pairwise at the end: a block summed in pieces that start at multiples of
/// `SUM_LANES` (solvers fusing a norm into another pass do) gives the bits of the block summed at
/// once.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LaneSum {
    lanes: [f64; SUM_LANES],
}

impl LaneSum {
    /// Adds `value` to lane `lane` (`lane < SUM_LANES`).
    #[inline(always)]
    pub fn add_at(&mut self, lane: usize, value: f64) {
        self.lanes[lane] += value;
    }

    /// Adds `|u_i|^2` for every element, `u_0` to lane 0.
    #[inline]
    pub fn add_squares<T: Scalar>(&mut self, u: &[T]) {
        let mut chunks = u.chunks_exact(SUM_LANES);
        for c in &mut chunks {
            for (l, &v) in self.lanes.iter_mut().zip(c) {
                *l += v.abs_sqr_f64();
            }
        }
        for (l, &v) in self.lanes.iter_mut().zip(chunks.remainder()) {
            *l += v.abs_sqr_f64();
        }
    }

    /// Adds `|u_i - v_i|^2` for every element of the shorter slice, the first to lane 0.
    #[inline]
    pub fn add_squared_differences<T: Scalar>(&mut self, u: &[T], v: &[T]) {
        let n = u.len().min(v.len());
        let (u, v) = (&u[..n], &v[..n]);
        let mut uc = u.chunks_exact(SUM_LANES);
        let mut vc = v.chunks_exact(SUM_LANES);
        for (a, b) in (&mut uc).zip(&mut vc) {
            for ((l, &x), &y) in self.lanes.iter_mut().zip(a).zip(b) {
                *l += (x - y).abs_sqr_f64();
            }
        }
        for ((l, &x), &y) in self
            .lanes
            .iter_mut()
            .zip(uc.remainder())
            .zip(vc.remainder())
        {
            *l += (x - y).abs_sqr_f64();
        }
    }

    /// The sum: the lanes added pairwise, `((l0 + l1) + (l2 + l3)) + ((l4 + l5) + (l6 + l7))`.
    #[inline]
    pub fn total(&self) -> f64 {
        let l = &self.lanes;
        ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]))
    }
}

/// `sum_b f(range_b)` over `REDUCTION_BLOCKS` fixed blocks of `0..n` (computed in parallel, added
/// in block order), or `f(0..n)` when `n < PARALLEL_MIN_LEN`. Deterministic; no heap allocation.
pub fn reduce_blocks_f64(n: usize, f: impl Fn(std::ops::Range<usize>) -> f64 + Sync) -> f64 {
    use rayon::prelude::*;
    if n < PARALLEL_MIN_LEN {
        return f(0..n);
    }
    let block = n.div_ceil(REDUCTION_BLOCKS);
    let mut partials = [0.0f64; REDUCTION_BLOCKS];
    partials.par_iter_mut().enumerate().for_each(|(b, p)| {
        let lo = (b * block).min(n);
        let hi = ((b + 1) * block).min(n);
        *p = f(lo..hi);
    });
    partials.iter().sum()
}

/// `kernel(out_chunk, offset)` over `out` in chunks, in parallel when `out.len() >=
/// PARALLEL_MIN_LEN` (`offset` is the chunk's first index). No heap allocation.
pub fn for_each_chunk_mut<T: Send>(out: &mut [T], kernel: impl Fn(&mut [T], usize) + Sync) {
    use rayon::prelude::*;
    if out.len() < PARALLEL_MIN_LEN {
        kernel(out, 0);
        return;
    }
    out.par_chunks_mut(PARALLEL_CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| kernel(chunk, c * PARALLEL_CHUNK));
}

/// `out = x`, in parallel for long vectors.
pub fn copy_parallel<T: Copy + Send + Sync>(out: &mut [T], x: &[T]) {
    for_each_chunk_mut(out, |o, at| o.copy_from_slice(&x[at..at + o.len()]));
}

/// `out += alpha x` for a real `alpha` (the BLAS `axpy`), one multiply-add per element
/// ([`Scalar::scale_add`]): the one `axpy` of the workspace. Parallel for long vectors.
#[inline]
pub fn axpy<T: Scalar>(out: &mut [T], alpha: f64, x: &[T]) {
    let a = T::Real::from_f64_lossy(alpha);
    for_each_chunk_mut(out, |o, at| {
        for (o, &v) in o.iter_mut().zip(&x[at..]) {
            *o = v.scale_add(a, *o);
        }
    });
}

/// Inner product `<u, v> = sum_i conj(u_i) v_i`, accumulated in double precision.
pub fn inner_c64<T: Scalar>(u: &[T], v: &[T]) -> Complex<f64> {
    u.iter()
        .zip(v)
        .map(|(&a, &b)| a.to_c64().conj() * b.to_c64())
        .sum()
}

/// `Re <u, v>`, accumulated in double precision (the real inner product of the solvers);
/// long real vectors are summed in fixed blocks ([`reduce_blocks_f64`]).
pub fn real_inner_f64<T: Scalar>(u: &[T], v: &[T]) -> f64 {
    if T::IS_COMPLEX {
        inner_c64(u, v).re
    } else {
        let n = u.len().min(v.len());
        reduce_blocks_f64(n, |r| {
            u[r.clone()]
                .iter()
                .zip(&v[r])
                .map(|(&a, &b)| a.re().to_f64_lossy() * b.re().to_f64_lossy())
                .sum()
        })
    }
}

/// `||u||_2^2`, each term squared and accumulated in double precision ([`Scalar::abs_sqr_f64`]:
/// no underflow or overflow for any f32 value); long vectors in fixed blocks.
pub fn norm_sq_f64<T: Scalar>(u: &[T]) -> f64 {
    reduce_blocks_f64(u.len(), |r| {
        let mut sum = LaneSum::default();
        sum.add_squares(&u[r]);
        sum.total()
    })
}

/// Euclidean norm `||u||_2`, accumulated in double precision.
pub fn norm_f64<T: Scalar>(u: &[T]) -> f64 {
    norm_sq_f64(u).sqrt()
}

/// `||u - v||_2`, accumulated in double precision.
pub fn distance_f64<T: Scalar>(u: &[T], v: &[T]) -> f64 {
    let n = u.len().min(v.len());
    reduce_blocks_f64(n, |r| {
        let mut sum = LaneSum::default();
        sum.add_squared_differences(&u[r.clone()], &v[r]);
        sum.total()
    })
    .sqrt()
}

#[cfg(test)]
mod lane_sum_tests {
    use super::*;
    use crate::testing::{random_vector, seeded_rng};

    #[test]
    fn lane_sums_in_pieces_give_the_bits_of_one_sum_and_the_value_of_an_exact_one() {
        let x: Vec<f64> = random_vector(1000, &mut seeded_rng(3));
        let mut whole = LaneSum::default();
        whole.add_squares(&x);
        let mut pieces = LaneSum::default();
        for piece in x.chunks(8 * 7) {
            pieces.add_squares(piece);
        }
        assert_eq!(whole.total().to_bits(), pieces.total().to_bits());
        // Against a sum of exactly representable squares: integers below 2^26 summed below 2^53.
        let ints: Vec<f64> = (0..1003).map(|i| ((i * 7919) % 4096) as f64).collect();
        let exact: u64 = ints.iter().map(|&v| (v as u64) * (v as u64)).sum();
        let mut s = LaneSum::default();
        s.add_squares(&ints);
        assert_eq!(s.total(), exact as f64);
        let mut d = LaneSum::default();
        d.add_squared_differences(&ints, &vec![1.0; 1003]);
        let exact_d: u64 = ints.iter().map(|&v| ((v - 1.0) * (v - 1.0)) as u64).sum();
        assert_eq!(d.total(), exact_d as f64);
    }
}
