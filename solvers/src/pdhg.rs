//! [`pdhg`]: the primal-dual hybrid gradient (Chambolle-Pock) method for
//! `min_x f(x) + sum_i g_i(K_i x)`.

use clip_operators::algebra::Stack;
use clip_operators::analysis::{step_norm, OpNormParams};
use clip_operators::{axpy, LinearOperator, RealScalar, Scalar, VectorSpace};
use clip_priors::{Prox, SeparableSum};

use crate::driver::{run, Iteration, Progress};
use crate::error::{check_iterations, check_len, check_non_negative, check_positive};
use crate::monitor::{Monitor, SolveSummary};
use crate::split_terms::SplitTerms;
use crate::vector::{check_finite, extrapolate, relative_change, value_or_nan};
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
    /// `||K||` (or an upper bound on it) for the derived steps; `None` (the default): `K`'s own
    /// [`norm_bound`](LinearOperator::norm_bound) when it knows one, else the inflated
    /// power-iteration estimate ([`step_norm`]). Unused when both steps are given.
    pub operator_norm: Option<f64>,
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
            operator_norm: None,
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
    /// The `||K||` the steps were derived from (given, bounded or estimated); `None` when both
    /// steps were given.
    pub operator_norm: Option<f64>,
}

/// The fraction of the stability bound `tau sigma ||K||^2 < 1` the derived steps use: the one
/// step rule of the workspace (the pipelines pass `||K||` in [`PdhgParams::operator_norm`] and
/// let [`pdhg`] derive the steps).
pub const PDHG_STEP_SAFETY: f64 = 0.99;

/// Minimises `f(x) + g(K x)` by PDHG (Chambolle and Pock 2011), in PyProximal's order:
///
/// ```text
/// x_{k+1} = prox_{tau f}(x_k - tau K^H y_k)
/// xbar    = x_{k+1} + theta (x_{k+1} - x_k)
/// y_{k+1} = prox_{sigma g*}(y_k + sigma K xbar)
/// ```
///
/// converging for `tau sigma ||K||^2 < 1`. `f = None` means `f = 0`. `g(K x)` is
/// `sum_i g_i(K_i x)` given as [`SplitTerms`] (one term or several: `K` is their stack). `x` holds
/// the warm start on entry and the solution on return; `dual`, when given, holds the dual warm
/// start `y_0` (zeros otherwise) and receives the final `y`, so a sweep of related problems can
/// warm-start both.
///
/// # Errors
/// Mismatched lengths, bad settings, non-finite input, a failing prox, or a non-finite iterate
/// (`x` then holds the last finite primal iterate).
pub fn pdhg<T: Scalar>(
    f: Option<&dyn Prox<T>>,
    terms: &SplitTerms<'_, T>,
    x: &mut [T],
    dual: Option<&mut [T]>,
    params: &PdhgParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<PdhgInfo, SolverError> {
    let k_op = terms.operator();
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
    check_finite(k_op.domain_space(), "pdhg: warm start", x)?;
    let mut operator_norm = None;
    let mut norm_k = || -> Result<f64, SolverError> {
        let norm = match params.operator_norm {
            Some(given) => given,
            None => step_norm(k_op, &OpNormParams::default()),
        };
        operator_norm = Some(norm);
        check_positive("||K|| (operator norm)", norm)
    };
    let (tau, sigma) = match (params.tau, params.sigma) {
        (Some(t), Some(s)) => (check_positive("tau", t)?, check_positive("sigma", s)?),
        (Some(t), None) => {
            let l = norm_k()?;
            let t = check_positive("tau", t)?;
            (t, PDHG_STEP_SAFETY / (l * l * t))
        }
        (None, Some(s)) => {
            let l = norm_k()?;
            let s = check_positive("sigma", s)?;
            (PDHG_STEP_SAFETY / (l * l * s), s)
        }
        (None, None) => {
            let l = norm_k()?;
            (
                PDHG_STEP_SAFETY * params.ratio / l,
                PDHG_STEP_SAFETY / (params.ratio * l),
            )
        }
    };
    let mut y = vec![T::zero(); m];
    if let Some(d) = dual.as_deref() {
        check_len("pdhg: dual warm start vs K range", d.len(), m)?;
        check_finite(k_op.range_space(), "pdhg: dual warm start", d)?;
        y.copy_from_slice(d);
    }
    let mut state = PdhgIteration {
        f,
        g: terms.function(),
        k_op,
        tau,
        sigma,
        theta: params.theta,
        tol: params.tol,
        scratch: vec![T::zero(); k_op.scratch_len()],
        kty: vec![T::zero(); n],
        xbar: vec![T::zero(); n],
        v: vec![T::zero(); n],
        w: vec![T::zero(); m],
        y_prev: y.clone(),
        kx: vec![T::zero(); m],
        y,
    };
    let mut x_prev = vec![T::zero(); n];
    let summary = run(&mut state, x, &mut x_prev, params.max_iter, monitor)?;
    if let Some(d) = dual {
        d.copy_from_slice(&state.y);
    }
    Ok(PdhgInfo {
        summary,
        tau,
        sigma,
        operator_norm,
    })
}

/// PDHG's state between iterations.
struct PdhgIteration<'a, T: Scalar> {
    f: Option<&'a dyn Prox<T>>,
    g: &'a SeparableSum<'a, T>,
    k_op: &'a Stack<T>,
    tau: f64,
    sigma: f64,
    theta: f64,
    tol: f64,
    scratch: Vec<T>,
    /// `K^H y`.
    kty: Vec<T>,
    xbar: Vec<T>,
    v: Vec<T>,
    w: Vec<T>,
    y: Vec<T>,
    y_prev: Vec<T>,
    kx: Vec<T>,
}

impl<T: Scalar> Iteration<T> for PdhgIteration<'_, T> {
    fn space(&self) -> &dyn VectorSpace {
        self.k_op.domain_space()
    }

    fn start(&mut self, _x: &mut [T]) -> Result<Progress, SolverError> {
        // Decided alike on every process: the adjoint may be a collective call.
        let nonzero = self.y.iter().any(|v| *v != T::zero());
        if self.k_op.range_space().sum(f64::from(u8::from(nonzero))) > 0.0 {
            self.k_op
                .apply_adjoint(&mut self.kty, &self.y, &mut self.scratch);
        }
        Ok(Progress::running())
    }

    fn step(&mut self, k: usize, x: &mut [T], x_prev: &[T]) -> Result<Progress, SolverError> {
        self.y_prev.copy_from_slice(&self.y);
        self.v.copy_from_slice(x);
        axpy(&mut self.v, -self.tau, &self.kty);
        match self.f {
            Some(f) => f.prox(x, &self.v, T::Real::from_f64_lossy(self.tau))?,
            None => x.copy_from_slice(&self.v),
        }
        extrapolate(&mut self.xbar, x, x_prev, self.theta);
        self.k_op.apply(&mut self.w, &self.xbar, &mut self.scratch);
        let sigma_r = T::Real::from_f64_lossy(self.sigma);
        for (wi, &yi) in self.w.iter_mut().zip(&self.y) {
            *wi = wi.scale_add(sigma_r, yi);
        }
        self.g.prox_conjugate(&mut self.y, &self.w, sigma_r)?;
        self.k_op
            .apply_adjoint(&mut self.kty, &self.y, &mut self.scratch);
        let (domain, range) = (self.k_op.domain_space(), self.k_op.range_space());
        let x_norm = domain.norm(x);
        let y_norm = range.norm(&self.y);
        if x_norm.is_finite() && !y_norm.is_finite() {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "||y||",
                value: y_norm,
            });
        }
        let rel_x = relative_change(domain, x, x_prev, x_norm);
        let rel_y = relative_change(range, &self.y, &self.y_prev, y_norm);
        Ok(Progress {
            primal_residual: rel_x,
            dual_residual: rel_y,
            converged: self.tol > 0.0 && rel_x <= self.tol && rel_y <= self.tol,
            x_norm: Some(x_norm),
        })
    }

    fn objective(&mut self, x: &[T]) -> Result<f64, SolverError> {
        self.k_op.apply(&mut self.kx, x, &mut self.scratch);
        let fx = match self.f {
            Some(f) => value_or_nan(self.k_op.domain_space(), f, x)?,
            None => 0.0,
        };
        Ok(fx + value_or_nan(self.k_op.range_space(), self.g, &self.kx)?)
    }
}
