use crate::analysis::{opnorm, OpNormParams};
use crate::scalar::inner_c64;
use crate::testing::{random_vector, seeded_rng, TestRng};
use crate::{LinearOperator, RealScalar, Scalar};
use num_complex::Complex;

/// The dot-test tolerance of a precision: about `1e-12` for f64 and `1e-5` for f32.
///
/// Rounding inside an operator with `c` floating-point operations on each output's path perturbs
/// `<A x, y>` by at most about `c eps ||A|| ||x|| ||y||`. FFT-based operators have
/// `c ~ 2 log2 N <= 60` at test sizes and composition trees stack a few of them, so the tolerance
/// allows `c ~ 4500` in f64 (`eps = 2.2e-16`) and `c ~ 80` in f32 (`eps = 1.2e-7`); a wrong adjoint
/// (a missing conjugate, an off-by-one boundary) gives an `O(1)` error instead.
pub fn dot_test_tolerance<T: Scalar>() -> f64 {
    T::Real::DOT_TEST_RTOL
}

/// The normalised dot-test error `|<A x, y> - <x, A^H y>| / (||A|| ||x|| ||y||)` for random `x`, `y`
/// (complex for complex operators), with `||A||` from [`opnorm`].
///
/// Inner products `<u, v> = sum conj(u_i) v_i` are accumulated in double precision so that the figure
/// measures the operator, not the test. Returns 0 when both sides vanish; an operator whose norm
/// estimate is at rounding level is normalised by a floor (see `normalising_norm`).
pub fn dot_test<T, L>(op: &L, rng: &mut TestRng) -> f64
where
    T: Scalar,
    L: LinearOperator<T> + ?Sized,
{
    let norm = opnorm(op, &OpNormParams::default()).norm;
    dot_test_with_norm(op, norm, rng)
}

/// The norm used to normalise errors: the estimate, floored at `8 eps / rtol` of the precision
/// (about `1.8e-3` in f64 and `0.095` in f32).
///
/// A composite can cancel to the zero map in exact arithmetic (a periodic difference of a
/// constant-valued stack, say) while its parts have norm `O(1)`: rounding then leaves residues of
/// about `eps` in both `<A x, y>` and `<x, A^H y>`, and the power iteration converges to a norm of
/// the same size, so dividing by it would read rounding as an `O(1)` relative error. Below the
/// floor a residue of `eps` stays below the tolerance, while a wrong adjoint of an operator of
/// norm `||A||` still gives an error of `||A|| / floor`: it is caught for `||A||` above about
/// `2e-15` in f64 and `1e-6` in f32.
pub(crate) fn normalising_norm<T: Scalar>(norm: f64) -> f64 {
    let floor = 8.0 * T::Real::EPS / dot_test_tolerance::<T>();
    norm.max(floor)
}

/// [`dot_test`] with a known (or estimated) operator norm.
pub fn dot_test_with_norm<T, L>(op: &L, norm: f64, rng: &mut TestRng) -> f64
where
    T: Scalar,
    L: LinearOperator<T> + ?Sized,
{
    // One draw from `rng` per test, whatever the sizes, and x and y from streams of their own:
    // processes holding parts of different lengths stay in step, and a range held whole by every
    // process gets the same y on each.
    let seed = rng.next_u64();
    let x: Vec<T> = random_vector(op.domain().len(), &mut seeded_rng(seed));
    let y: Vec<T> = random_vector(op.range().len(), &mut seeded_rng(seed ^ RANGE_STREAM));
    let mut scratch = vec![T::zero(); op.scratch_len()];
    let mut ax = vec![T::zero(); op.range().len()];
    let mut ahy = vec![T::zero(); op.domain().len()];
    op.apply(&mut ax, &x, &mut scratch);
    op.apply_adjoint(&mut ahy, &y, &mut scratch);
    let (domain, range) = (op.domain_space(), op.range_space());
    let lhs = inner_c64(&y, &ax); // <A x, y> = y^H A x
    let (re, im) = range.sum2(lhs.re, lhs.im);
    let lhs = Complex::new(re, im);
    let rhs = inner_c64(&ahy, &x); // <x, A^H y> = (A^H y)^H x
    let (re, im) = domain.sum2(rhs.re, rhs.im);
    let rhs = Complex::new(re, im);
    let diff = (lhs - rhs).norm();
    let scale = normalising_norm::<T>(norm) * domain.norm(&x) * range.norm(&y);
    if diff == 0.0 {
        0.0
    } else if scale > 0.0 {
        diff / scale
    } else {
        f64::INFINITY
    }
}

/// Mixed into a seed for the stream of range-sized vectors, so that it is independent of the
/// domain-sized ones.
pub(crate) const RANGE_STREAM: u64 = 0x9e37_79b9_7f4a_7c15;
