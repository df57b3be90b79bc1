//! Small vector kernels shared by the solvers (reductions accumulate in f64 whatever `T` is).

use operators::{RealScalar, Scalar};

use crate::SolverError;

/// `Re <u, v>` accumulated in f64.
pub(crate) fn dot_re<T: Scalar>(u: &[T], v: &[T]) -> f64 {
    if T::IS_COMPLEX {
        operators::inner_c64(u, v).re
    } else {
        u.iter()
            .zip(v)
            .map(|(&a, &b)| a.re().to_f64_lossy() * b.re().to_f64_lossy())
            .sum()
    }
}

/// `Re(conj(a) b)` in f64.
#[inline]
pub(crate) fn re_conj_mul<T: Scalar>(a: T, b: T) -> f64 {
    a.re().to_f64_lossy() * b.re().to_f64_lossy() + a.im().to_f64_lossy() * b.im().to_f64_lossy()
}

/// `||u||_2^2` accumulated in f64.
pub(crate) fn norm_sq<T: Scalar>(u: &[T]) -> f64 {
    u.iter().map(|&a| a.abs_sqr_f64()).sum()
}

/// `||u||_2`.
pub(crate) fn norm<T: Scalar>(u: &[T]) -> f64 {
    norm_sq(u).sqrt()
}

/// `||u - v||_2`.
pub(crate) fn distance<T: Scalar>(u: &[T], v: &[T]) -> f64 {
    u.iter()
        .zip(v)
        .map(|(&a, &b)| (a - b).abs_sqr_f64())
        .sum::<f64>()
        .sqrt()
}

/// `out += a x`.
pub(crate) fn axpy<T: Scalar>(out: &mut [T], a: f64, x: &[T]) {
    let a = T::Real::from_f64_lossy(a);
    for (o, &v) in out.iter_mut().zip(x) {
        *o = v.scale_add(a, *o);
    }
}

/// `out = x + a (x - y)`, the extrapolation `x_k + a (x_k - x_{k-1})`.
pub(crate) fn extrapolate<T: Scalar>(out: &mut [T], x: &[T], y: &[T], a: f64) {
    let a = T::Real::from_f64_lossy(a);
    for ((o, &u), &v) in out.iter_mut().zip(x).zip(y) {
        *o = (u - v).scale_add(a, u);
    }
}

/// The index of the first non-finite entry.
pub(crate) fn first_non_finite<T: Scalar>(u: &[T]) -> Option<usize> {
    u.iter().position(|v| !v.is_finite_value())
}

/// `Err(NonFinite)` naming `context` when `u` holds a NaN or an infinity.
pub(crate) fn check_finite<T: Scalar>(context: &'static str, u: &[T]) -> Result<(), SolverError> {
    match first_non_finite(u) {
        Some(index) => Err(SolverError::NonFinite { context, index }),
        None => Ok(()),
    }
}

/// `||x||` after an update from `x_prev`; when it is not finite, `x` is restored to `x_prev` and
/// the update is reported as [`SolverError::Diverged`] at `iteration` (so a solver never hands
/// back a NaN image).
pub(crate) fn finite_norm_or_restore<T: Scalar>(
    x: &mut [T],
    x_prev: &[T],
    iteration: usize,
) -> Result<f64, SolverError> {
    let x_norm = norm(x);
    if x_norm.is_finite() {
        Ok(x_norm)
    } else {
        x.copy_from_slice(x_prev);
        Err(SolverError::Diverged {
            iteration,
            quantity: "||x||",
            value: x_norm,
        })
    }
}

/// `||x - x_prev|| / ||x||` (the absolute change when `x` is zero).
pub(crate) fn relative_change<T: Scalar>(x: &[T], x_prev: &[T], x_norm: f64) -> f64 {
    let dx = distance(x, x_prev);
    if x_norm > 0.0 {
        dx / x_norm
    } else {
        dx
    }
}
