//! [`cgls`]: conjugate gradients on the normal equations for (damped) least squares.

use operators::{LinearOperator, RealScalar, Scalar};

use crate::error::{check_iterations, check_len, check_non_negative};
use crate::monitor::{Monitor, SolveSummary, StopReason};
use crate::vector::{axpy, check_finite, norm, norm_sq};
use crate::SolverError;

/// Settings of [`cgls`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CglsParams {
    /// Tikhonov damping `lambda >= 0` in `||A x - y||^2 + lambda ||x||^2`.
    pub damping: f64,
    /// Stop when `||A^H (y - A x) - lambda x|| <= tol ||A^H y||` (the normal-equation residual).
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for CglsParams {
    /// No damping, `tol = 1e-8`, at most 500 iterations.
    fn default() -> Self {
        CglsParams {
            damping: 0.0,
            tol: 1e-8,
            max_iter: 500,
        }
    }
}

/// What [`cgls`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct CglsInfo {
    /// Iterations, stop reason, history; the objective is `1/2 ||A x - y||^2 + lambda/2 ||x||^2`.
    pub summary: SolveSummary,
    /// `||y - A x||` at the returned `x`.
    pub residual_norm: f64,
}

/// Minimises `||A x - y||^2 + lambda ||x||^2` by CGLS (CG on `(A^H A + lambda I) x = A^H y`
/// without forming `A^H A`, so the conditioning is that of the normal equations but every step
/// costs one `A` and one `A^H`), starting from the `x` passed in.
///
/// ```text
/// r = y - A x,  s = A^H r - lambda x,  p = s,  gamma = ||s||^2
/// q = A p,  alpha = gamma / (||q||^2 + lambda ||p||^2),  x += alpha p,  r -= alpha q
/// s = A^H r - lambda x,  p = s + (||s||^2 / gamma) p
/// ```
///
/// # Errors
/// Mismatched lengths, non-finite data, bad settings, or a non-finite iterate (then `x` holds the
/// last finite one).
pub fn cgls<T, A>(
    a: &A,
    y: &[T],
    x: &mut [T],
    params: &CglsParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<CglsInfo, SolverError>
where
    T: Scalar,
    A: LinearOperator<T> + ?Sized,
{
    let n = a.domain().len();
    let m = a.range().len();
    check_len("cgls: measurements vs operator range", y.len(), m)?;
    check_len("cgls: solution vs operator domain", x.len(), n)?;
    let lambda = check_non_negative("damping", params.damping)?;
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    check_finite("cgls: measurements", y)?;
    check_finite("cgls: warm start", x)?;
    monitor.begin(n)?;

    let mut scratch = vec![T::zero(); a.scratch_len()];
    let mut r = vec![T::zero(); m];
    a.apply(&mut r, x, &mut scratch);
    for (ri, &yi) in r.iter_mut().zip(y) {
        *ri = yi - *ri;
    }
    let mut s = vec![T::zero(); n];
    let mut aty = vec![T::zero(); n];
    a.apply_adjoint(&mut aty, y, &mut scratch);
    let scale = norm(&aty);
    let normal_residual = |s: &mut [T], r: &[T], x: &[T], scratch: &mut [T]| {
        a.apply_adjoint(s, r, scratch);
        if lambda > 0.0 {
            axpy(s, -lambda, x);
        }
    };
    normal_residual(&mut s, &r, x, &mut scratch);
    let objective = |r: &[T], x: &[T]| 0.5 * norm_sq(r) + 0.5 * lambda * norm_sq(x);
    let mut gamma = norm_sq(&s);
    if scale == 0.0 && lambda == 0.0 && gamma == 0.0 {
        let summary = monitor.finish(0, StopReason::Converged, 0.0, objective(&r, x));
        return Ok(CglsInfo {
            summary,
            residual_norm: norm(&r),
        });
    }
    let denom = if scale > 0.0 { scale } else { 1.0 };
    let mut rel = gamma.sqrt() / denom;
    let mut stop = StopReason::IterationCap;
    if rel <= params.tol {
        let summary = monitor.finish(0, StopReason::Converged, rel, objective(&r, x));
        return Ok(CglsInfo {
            summary,
            residual_norm: norm(&r),
        });
    }
    let mut p = s.clone();
    let mut q = vec![T::zero(); m];
    let mut k = 0;
    while k < params.max_iter {
        k += 1;
        a.apply(&mut q, &p, &mut scratch);
        let delta = norm_sq(&q) + lambda * norm_sq(&p);
        if delta == 0.0 {
            stop = StopReason::Converged;
            break;
        }
        let alpha = gamma / delta;
        if !alpha.is_finite() {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "step alpha",
                value: alpha,
            });
        }
        axpy(x, alpha, &p);
        axpy(&mut r, -alpha, &q);
        normal_residual(&mut s, &r, x, &mut scratch);
        let gamma_new = norm_sq(&s);
        if !gamma_new.is_finite() {
            axpy(x, -alpha, &p);
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "normal-equation residual",
                value: gamma_new,
            });
        }
        rel = gamma_new.sqrt() / denom;
        if monitor
            .observe(k, x, || Ok(objective(&r, x)), rel, f64::NAN)?
            .is_break()
        {
            stop = StopReason::Observer;
            break;
        }
        if rel <= params.tol {
            stop = StopReason::Converged;
            break;
        }
        let beta = T::Real::from_f64_lossy(gamma_new / gamma);
        gamma = gamma_new;
        for (pi, &si) in p.iter_mut().zip(&s) {
            *pi = pi.scale_add(beta, si);
        }
    }
    let summary = monitor.finish(k, stop, rel, objective(&r, x));
    Ok(CglsInfo {
        summary,
        residual_norm: norm(&r),
    })
}
