//! [`pdhg`]: the primal-dual hybrid gradient (Chambolle-Pock) method for `min_x f(x) + g(K x)`.

use operators::analysis::{opnorm, OpNormParams};
use operators::{LinearOperator, RealScalar, Scalar};
use priors::Prox;

use crate::error::{check_iterations, check_len, check_non_negative, check_positive};
use crate::monitor::{Monitor, SolveSummary, StopReason};
use crate::vector::{axpy, check_finite, extrapolate, norm, relative_change};
use crate::SolverError;

/// Settings of [`pdhg`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdhgParams {
    /// Primal step `tau`; with `sigma` also `None`, `tau = 0.99 r / ||K||`.
    pub tau: Option<f64>,
    /// Dual step `sigma`; with `tau` also `None`, `sigma = 0.99 / (r ||K||)`. When only one of the
    /// two is given the other is `0.99 / (||K||^2 step)`.
    pub sigma: Option<f64>,
    /// The ratio `r = sqrt(tau / sigma)` balancing the steps when both are derived from `||K||`.
    pub ratio: f64,
    /// Over-relaxation `theta` in `[0, 1]` (1: Chambolle-Pock).
    pub theta: f64,
    /// Stop when both `||x_k - x_{k-1}|| <= tol ||x_k||` and `||y_k - y_{k-1}|| <= tol ||y_k||`
    /// (0: run every iteration).
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for PdhgParams {
    /// Steps from `||K||` with ratio 1, `theta = 1`, `tol = 1e-5`, at most 500 iterations.
    fn default() -> Self {
        PdhgParams {
            tau: None,
            sigma: None,
            ratio: 1.0,
            theta: 1.0,
            tol: 1e-5,
            max_iter: 500,
        }
    }
}

/// What [`pdhg`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct PdhgInfo {
    /// Iterations, stop reason, history; objective `f(x) + g(K x)`, primal and dual residuals the
    /// relative changes of `x` and `y`.
    pub summary: SolveSummary,
    /// The primal step used.
    pub tau: f64,
    /// The dual step used.
    pub sigma: f64,
    /// `||K||` when it was estimated for the steps.
    pub operator_norm: Option<f64>,
}

/// Minimises `f(x) + g(K x)` by PDHG (Chambolle and Pock 2011), in PyProximal's order:
///
/// ```text
/// x_{k+1} = prox_{tau f}(x_k - tau K^H y_k)
/// xbar    = x_{k+1} + theta (x_{k+1} - x_k)
/// y_{k+1} = prox_{sigma g*}(y_k + sigma K xbar)
/// ```
///
/// converging for `tau sigma ||K||^2 < 1`. `f = None` means `f = 0`. `x` holds the warm start on
/// entry and the solution on return; `dual`, when given, holds the dual warm start `y_0` (zeros
/// otherwise) and receives the final `y`, so a sweep of related problems can warm-start both.
/// Several terms `g_i(K_i x)` stack into one: `K` a [`VStack`](operators::algebra::VStack) and `g`
/// a [`SeparableSum`](crate::SeparableSum).
///
/// # Errors
/// Mismatched lengths, bad settings, non-finite input, a failing prox, or a non-finite iterate
/// (`x` then holds the last finite primal iterate).
pub fn pdhg<T, K>(
    f: Option<&dyn Prox<T>>,
    g: &dyn Prox<T>,
    k_op: &K,
    x: &mut [T],
    dual: Option<&mut [T]>,
    params: &PdhgParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<PdhgInfo, SolverError>
where
    T: Scalar,
    K: LinearOperator<T> + ?Sized,
{
    let n = k_op.domain().len();
    let m = k_op.range().len();
    check_len("pdhg: solution vs K domain", x.len(), n)?;
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    if !(0.0..=1.0).contains(&params.theta) {
        return Err(SolverError::invalid(
            "theta",
            params.theta,
            "must lie in [0, 1]",
        ));
    }
    check_positive("ratio", params.ratio)?;
    check_finite("pdhg: warm start", x)?;
    let mut operator_norm = None;
    let mut norm_k = || -> Result<f64, SolverError> {
        let est = opnorm(k_op, &OpNormParams::default()).norm * 1.01;
        operator_norm = Some(est);
        check_positive("||K|| (operator norm)", est)
    };
    let (tau, sigma) = match (params.tau, params.sigma) {
        (Some(t), Some(s)) => (check_positive("tau", t)?, check_positive("sigma", s)?),
        (Some(t), None) => {
            let l = norm_k()?;
            let t = check_positive("tau", t)?;
            (t, 0.99 / (l * l * t))
        }
        (None, Some(s)) => {
            let l = norm_k()?;
            let s = check_positive("sigma", s)?;
            (0.99 / (l * l * s), s)
        }
        (None, None) => {
            let l = norm_k()?;
            (0.99 * params.ratio / l, 0.99 / (params.ratio * l))
        }
    };
    let mut y = vec![T::zero(); m];
    if let Some(d) = dual.as_deref() {
        check_len("pdhg: dual warm start vs K range", d.len(), m)?;
        check_finite("pdhg: dual warm start", d)?;
        y.copy_from_slice(d);
    }
    monitor.begin(n)?;

    let mut scratch = vec![T::zero(); k_op.scratch_len()];
    let mut kty = vec![T::zero(); n];
    if y.iter().any(|v| *v != T::zero()) {
        k_op.apply_adjoint(&mut kty, &y, &mut scratch);
    }
    let mut x_prev = x.to_vec();
    let mut xbar = vec![T::zero(); n];
    let mut v = vec![T::zero(); n];
    let mut w = vec![T::zero(); m];
    let mut y_prev = y.clone();
    let mut kx = vec![T::zero(); m];
    let tau_r = T::Real::from_f64_lossy(tau);
    let sigma_r = T::Real::from_f64_lossy(sigma);
    let objective = |x: &[T], kx: &mut [T], scratch: &mut [T]| {
        k_op.apply(kx, x, scratch);
        f.map_or(0.0, |f| f.value(x)) + g.value(kx)
    };
    let mut rel_x = f64::NAN;
    let mut stop = StopReason::IterationCap;
    let mut it = 0;
    while it < params.max_iter {
        it += 1;
        x_prev.copy_from_slice(x);
        y_prev.copy_from_slice(&y);
        v.copy_from_slice(x);
        axpy(&mut v, -tau, &kty);
        match f {
            Some(f) => f.prox(x, &v, tau_r)?,
            None => x.copy_from_slice(&v),
        }
        extrapolate(&mut xbar, x, &x_prev, params.theta);
        k_op.apply(&mut w, &xbar, &mut scratch);
        for (wi, &yi) in w.iter_mut().zip(&y) {
            *wi = wi.scale_add(sigma_r, yi);
        }
        g.prox_conjugate(&mut y, &w, sigma_r)?;
        k_op.apply_adjoint(&mut kty, &y, &mut scratch);
        let x_norm = norm(x);
        let y_norm = norm(&y);
        if !(x_norm.is_finite() && y_norm.is_finite()) {
            x.copy_from_slice(&x_prev);
            return Err(SolverError::Diverged {
                iteration: it,
                quantity: if x_norm.is_finite() { "||y||" } else { "||x||" },
                value: if x_norm.is_finite() { y_norm } else { x_norm },
            });
        }
        rel_x = relative_change(x, &x_prev, x_norm);
        let rel_y = relative_change(&y, &y_prev, y_norm);
        let flow = monitor.observe(
            it,
            x,
            || Ok(objective(x, &mut kx, &mut scratch)),
            rel_x,
            rel_y,
        )?;
        if flow.is_break() {
            stop = StopReason::Observer;
            break;
        }
        if params.tol > 0.0 && rel_x <= params.tol && rel_y <= params.tol {
            stop = StopReason::Converged;
            break;
        }
    }
    if let Some(d) = dual {
        d.copy_from_slice(&y);
    }
    let obj = objective(x, &mut kx, &mut scratch);
    let summary = monitor.finish(it, stop, rel_x, obj);
    Ok(PdhgInfo {
        summary,
        tau,
        sigma,
        operator_norm,
    })
}
