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
    clip_operators::for_each_chunk_mut(out, |o, at| {
        for ((o, &u), &v) in o.iter_mut().zip(&x[at..]).zip(&y[at..]) {
            *o = (u - v).scale_add(a, u);
        }
    });
}

/// `z = x + a (x - x_prev)` in one pass that also returns `(||x||^2, ||x - x_prev||^2)`, summed
/// as [`clip_operators::norm_sq_f64`] and [`distance_f64`] sum them (the same fixed blocks, so the
/// values are bit-identical to the separate passes): FISTA's tail in one sweep over memory.
pub(crate) fn extrapolate_with_norms<T: Scalar>(
    z: &mut [T],
    x: &[T],
    x_prev: &[T],
    a: f64,
) -> (f64, f64) {
    use rayon::prelude::*;
    let a = T::Real::from_f64_lossy(a);
    let n = z.len();
    let sweep = |z: &mut [T], x: &[T], p: &[T]| {
        let (mut xx, mut dd) = (0.0f64, 0.0f64);
        for ((zi, &xi), &pi) in z.iter_mut().zip(x).zip(p) {
            let d = xi - pi;
            xx += xi.abs_sqr_f64();
            dd += d.abs_sqr_f64();
            *zi = d.scale_add(a, xi);
        }
        (xx, dd)
    };
    if n < clip_operators::PARALLEL_MIN_LEN {
        return sweep(z, x, x_prev);
    }
    // The block split of `reduce_blocks_f64`.
    const BLOCKS: usize = 64;
    let block = n.div_ceil(BLOCKS);
    let mut partials = [(0.0f64, 0.0f64); BLOCKS];
    partials
        .par_iter_mut()
        .zip(z.par_chunks_mut(block))
        .enumerate()
        .for_each(|(b, (p, zc))| {
            let lo = b * block;
            *p = sweep(zc, &x[lo..lo + zc.len()], &x_prev[lo..lo + zc.len()]);
        });
    partials
        .iter()
        .fold((0.0, 0.0), |(a, b), &(c, d)| (a + c, b + d))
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
