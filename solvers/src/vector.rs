//! Small vector kernels of the solvers that the operator crate's reductions
//! ([`clip_operators::norm_f64`], [`clip_operators::axpy`] and friends) do not cover.

use clip_operators::{distance_f64, RealScalar, Scalar};
use clip_priors::{PriorError, Prox};

use crate::SolverError;

/// `Re(conj(a) b)` in f64.
#[inline]
pub(crate) fn re_conj_mul<T: Scalar>(a: T, b: T) -> f64 {
    a.re().to_f64_lossy() * b.re().to_f64_lossy() + a.im().to_f64_lossy() * b.im().to_f64_lossy()
}

/// `out = x + a (x - y)`, the extrapolation `x_k + a (x_k - x_{k-1})`.
pub(crate) fn extrapolate<T: Scalar>(out: &mut [T], x: &[T], y: &[T], a: f64) {
    let a = T::Real::from_f64_lossy(a);
    for ((o, &u), &v) in out.iter_mut().zip(x).zip(y) {
        *o = (u - v).scale_add(a, u);
    }
}

/// `Err(NonFinite)` naming `context` when `u` holds a NaN or an infinity.
pub(crate) fn check_finite<T: Scalar>(context: &'static str, u: &[T]) -> Result<(), SolverError> {
    match u.iter().position(|v| !v.is_finite_value()) {
        Some(index) => Err(SolverError::NonFinite { context, index }),
        None => Ok(()),
    }
}

/// `||x - x_prev|| / ||x||` (the absolute change when `x` is zero).
pub(crate) fn relative_change<T: Scalar>(x: &[T], x_prev: &[T], x_norm: f64) -> f64 {
    let dx = distance_f64(x, x_prev);
    if x_norm > 0.0 {
        dx / x_norm
    } else {
        dx
    }
}

/// `g(x)`, or NaN for a function without a value (a plug-and-play denoiser).
pub(crate) fn value_or_nan<T: Scalar, P: Prox<T> + ?Sized>(
    g: &P,
    x: &[T],
) -> Result<f64, SolverError> {
    match g.value(x) {
        Ok(v) => Ok(v),
        Err(PriorError::NoObjective(_)) => Ok(f64::NAN),
        Err(e) => Err(e.into()),
    }
}
