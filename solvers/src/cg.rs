//! [`cg`]: preconditioned conjugate gradients for Hermitian positive-definite systems.

use operators::{LinearOperator, RealScalar, Scalar};

use crate::error::{check_iterations, check_len, check_non_negative};
use crate::monitor::{Monitor, SolveSummary, StopReason};
use crate::vector::{axpy, check_finite, dot_re, norm, norm_sq};
use crate::SolverError;

/// Settings of [`cg`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgParams {
    /// Stop when `||b - M x|| <= tol ||b||`.
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for CgParams {
    /// `tol = 1e-6`, at most 1000 iterations.
    fn default() -> Self {
        CgParams {
            tol: 1e-6,
            max_iter: 1000,
        }
    }
}

/// What [`cg`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct CgInfo {
    /// Iterations, stop reason, history; the objective is `1/2 x^H M x - Re b^H x`.
    pub summary: SolveSummary,
    /// The final relative residual `||b - M x|| / ||b||` (recurrence value).
    pub relative_residual: f64,
}

/// Solves `M x = b` for Hermitian positive-definite `M` by (preconditioned) conjugate gradients,
/// starting from the `x` passed in (a warm start; zeros for a cold one).
///
/// ```text
/// r_0 = b - M x_0,  z_0 = P r_0,  p_0 = z_0
/// alpha_k = <r_k, z_k> / <p_k, M p_k>,  x_{k+1} = x_k + alpha_k p_k,  r_{k+1} = r_k - alpha_k M p_k
/// z_{k+1} = P r_{k+1},  p_{k+1} = z_{k+1} + (<r_{k+1}, z_{k+1}> / <r_k, z_k>) p_k
/// ```
///
/// `P` (optional) approximates `M^-1` and must itself be Hermitian positive definite. Stops when
/// the recurrence residual satisfies `||r_k|| <= tol ||b||`; reaching the cap is reported as
/// [`StopReason::IterationCap`] in the summary, not as an error.
///
/// # Errors
/// Mismatched lengths, a non-square `M`, non-finite `b` or `x`, bad settings; a breakdown
/// (`<p, M p> <= 0` or `<r, P r> <= 0`: `M` or `P` is not positive definite), or a non-finite
/// iterate ([`SolverError::Diverged`]). On error `x` holds the last finite iterate.
///
/// ```
/// use operators::algebra::Diagonal;
/// use solvers::{cg, CgParams, Monitor};
/// let m = Diagonal::new(vec![1.0f64, 2.0, 4.0], [3]).unwrap();
/// let mut x = vec![0.0; 3];
/// let info = cg(&m, &[1.0, 1.0, 1.0], &mut x, None, &CgParams::default(), &mut Monitor::new()).unwrap();
/// assert!(info.summary.converged());
/// assert!((x[2] - 0.25).abs() < 1e-12);
/// ```
pub fn cg<T, M>(
    m: &M,
    b: &[T],
    x: &mut [T],
    preconditioner: Option<&dyn LinearOperator<T>>,
    params: &CgParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<CgInfo, SolverError>
where
    T: Scalar,
    M: LinearOperator<T> + ?Sized,
{
    let n = m.domain().len();
    check_len("cg: operator range vs domain", m.range().len(), n)?;
    check_len("cg: right-hand side", b.len(), n)?;
    check_len("cg: solution", x.len(), n)?;
    if let Some(p) = preconditioner {
        check_len("cg: preconditioner domain", p.domain().len(), n)?;
        check_len("cg: preconditioner range", p.range().len(), n)?;
    }
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    check_finite("cg: right-hand side", b)?;
    check_finite("cg: warm start", x)?;
    monitor.begin(n)?;

    let scratch_len = m
        .scratch_len()
        .max(preconditioner.map_or(0, |p| p.scratch_len()));
    let mut scratch = vec![T::zero(); scratch_len];
    let mut r = vec![T::zero(); n];
    let mut mp = vec![T::zero(); n];
    m.apply(&mut r, x, &mut scratch[..m.scratch_len()]);
    for (ri, &bi) in r.iter_mut().zip(b) {
        *ri = bi - *ri;
    }
    let b_norm = norm(b);
    let objective = |x: &[T], r: &[T]| -0.5 * (dot_re(x, b) + dot_re(x, r));
    if b_norm == 0.0 {
        x.iter_mut().for_each(|v| *v = T::zero());
        let summary = monitor.finish(0, StopReason::Converged, 0.0, 0.0);
        return Ok(CgInfo {
            summary,
            relative_residual: 0.0,
        });
    }
    let mut rel = norm(&r) / b_norm;
    if rel <= params.tol {
        let summary = monitor.finish(0, StopReason::Converged, rel, objective(x, &r));
        return Ok(CgInfo {
            summary,
            relative_residual: rel,
        });
    }
    let precondition = |z: &mut [T], r: &[T], scratch: &mut [T]| match preconditioner {
        Some(p) => p.apply(z, r, &mut scratch[..p.scratch_len()]),
        None => z.copy_from_slice(r),
    };
    let mut z = vec![T::zero(); n];
    precondition(&mut z, &r, &mut scratch);
    let mut p = z.clone();
    let mut rz = dot_re(&r, &z);
    let mut stop = StopReason::IterationCap;
    let mut k = 0;
    while k < params.max_iter {
        k += 1;
        m.apply(&mut mp, &p, &mut scratch[..m.scratch_len()]);
        let pmp = dot_re(&p, &mp);
        if !pmp.is_finite() {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "<p, M p>",
                value: pmp,
            });
        }
        if pmp <= 0.0 {
            if norm_sq(&p) == 0.0 {
                break;
            }
            return Err(SolverError::Breakdown {
                iteration: k,
                reason: format!("<p, M p> = {pmp:e} <= 0: the operator is not positive definite"),
            });
        }
        let alpha = rz / pmp;
        axpy(x, alpha, &p);
        axpy(&mut r, -alpha, &mp);
        let r_norm = norm(&r);
        if !r_norm.is_finite() {
            axpy(x, -alpha, &p);
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "residual norm",
                value: r_norm,
            });
        }
        rel = r_norm / b_norm;
        if monitor
            .observe(k, x, || Ok(objective(x, &r)), rel, f64::NAN)?
            .is_break()
        {
            stop = StopReason::Observer;
            break;
        }
        if rel <= params.tol {
            stop = StopReason::Converged;
            break;
        }
        precondition(&mut z, &r, &mut scratch);
        let rz_new = dot_re(&r, &z);
        if rz_new <= 0.0 || !rz_new.is_finite() {
            return Err(SolverError::Breakdown {
                iteration: k,
                reason: format!(
                    "<r, P r> = {rz_new:e}: the preconditioner is not positive definite"
                ),
            });
        }
        let beta = rz_new / rz;
        rz = rz_new;
        for (pi, &zi) in p.iter_mut().zip(&z) {
            *pi = pi.scale_add(T::Real::from_f64_lossy(beta), zi);
        }
    }
    let summary = monitor.finish(k, stop, rel, objective(x, &r));
    Ok(CgInfo {
        summary,
        relative_residual: rel,
    })
}
