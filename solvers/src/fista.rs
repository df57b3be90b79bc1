//! [`fista`]: accelerated proximal gradient for `min_x f(x) + h(x)`.

use clip_operators::{RealScalar, Scalar, VectorSpace};
use clip_priors::{Prox, Smooth};

use crate::driver::{run, Iteration, Progress};
use crate::error::{check_iterations, check_len, check_non_negative, check_positive};
use crate::monitor::{Monitor, SolveSummary};
use crate::vector::{
    check_finite, extrapolate, extrapolate_with_norms, prox_step_extrapolate_with_norms,
    re_conj_mul, value_or_nan,
};
use crate::SolverError;

/// Momentum restart of [`fista`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Restart {
    /// Plain FISTA (Beck and Teboulle 2009), as PyLops and PyProximal run it.
    Never,
    /// O'Donoghue and Candes' (2015) gradient scheme: reset the momentum when
    /// `<z_k - x_{k+1}, x_{k+1} - x_k> > 0` (the step goes against the momentum).
    Gradient,
}

/// Settings of [`fista`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FistaParams {
    /// The step `s`; `None` uses `1 / L` from [`Smooth::lipschitz`].
    pub step: Option<f64>,
    /// Backtracking (Beck-Teboulle): halve the step until
    /// `f(x+) <= f(z) + <grad f(z), x+ - z> + ||x+ - z||^2 / (2 s)`. Costs one more `f` per trial.
    pub backtracking: bool,
    /// Momentum restart.
    pub restart: Restart,
    /// Stop when `||x_k - x_{k-1}|| <= tol ||x_k||` (0: run every iteration).
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for FistaParams {
    /// Step `1/L`, no backtracking, gradient restart, `tol = 1e-5`, at most 200 iterations.
    fn default() -> Self {
        FistaParams {
            step: None,
            backtracking: false,
            restart: Restart::Gradient,
            tol: 1e-5,
            max_iter: 200,
        }
    }
}

/// What [`fista`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct FistaInfo {
    /// Iterations, stop reason, history; objective `f(x) + h(x)`, residual the relative step.
    pub summary: SolveSummary,
    /// The step in force at the end (smaller than the start when backtracking shrank it).
    pub step: f64,
    /// How many times the momentum was restarted.
    pub restarts: usize,
}

/// Slack of the sufficient-decrease test, in ulps: `D_f <= (1 + 8 eps) q / (2 s) + 8 eps |f(z)|`
/// absorbs the rounding of the two sides (the Bregman distance of [`Smooth::bregman_distance`]
/// is computed without cancellation where the function allows, so both sides are accurate to a
/// few ulps of themselves).
const BACKTRACKING_SLACK_ULPS: f64 = 8.0;

/// Smallest step backtracking may reach before the run is reported as diverged (`f` is not smooth
/// or not finite near the iterate).
const MIN_BACKTRACKING_STEP: f64 = 1e-30;

/// Minimises `f(x) + h(x)` (`f` smooth, `h` with a cheap prox: an L1 or TV prior, a constraint,
/// or a [`PlugAndPlay`](crate::PlugAndPlay) denoiser) by FISTA, from the `x` passed in.
///
/// ```text
/// x_{k+1} = prox_{s h}(z_k - s grad f(z_k))
/// t_{k+1} = (1 + sqrt(1 + 4 t_k^2)) / 2,   z_{k+1} = x_{k+1} + ((t_k - 1) / t_{k+1}) (x_{k+1} - x_k)
/// ```
///
/// with `z_0 = x_0`, `t_0 = 1`. Constraints enter through `h` (for example a
/// [`BoxConstraint`](clip_priors::BoxConstraint)). Backtracking tests the sufficient decrease as
/// `D_f(x+, z) <= ||x+ - z||^2 / (2 s)` with the Bregman distance `D_f` of
/// [`Smooth::bregman_distance`]: for least squares it is `w/2 ||A (x+ - z)||^2`, exact near the
/// solution, where `f(x+) - f(z)` would be rounding noise and would shrink the step for nothing.
///
/// # Errors
/// Mismatched lengths, a zero or non-finite Lipschitz constant without an explicit step, bad
/// settings, a failing prox, or a non-finite iterate (`x` then holds the last finite iterate).
pub fn fista<T, F>(
    f: &F,
    h: &dyn Prox<T>,
    x: &mut [T],
    params: &FistaParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<FistaInfo, SolverError>
where
    T: Scalar,
    F: Smooth<T> + ?Sized,
{
    let n = f.len();
    check_len("fista: solution vs smooth term", x.len(), n)?;
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    let step = match params.step {
        Some(s) => check_positive("step", s)?,
        None => 1.0 / check_positive("lipschitz constant of grad f", f.lipschitz())?,
    };
    check_finite(f.domain_space(), "fista: warm start", x)?;
    let mut state = FistaIteration {
        f,
        h,
        params: *params,
        step,
        restarts: 0,
        t: 1.0,
        eps: T::Real::EPS,
        scratch: vec![T::zero(); f.scratch_len()],
        z: x.to_vec(),
        g: vec![T::zero(); n],
        v: vec![T::zero(); n],
    };
    let mut x_prev = vec![T::zero(); n];
    let summary = run(&mut state, x, &mut x_prev, params.max_iter, monitor)?;
    Ok(FistaInfo {
        summary,
        step: state.step,
        restarts: state.restarts,
    })
}

/// FISTA's state between iterations.
struct FistaIteration<'a, T: Scalar, F: ?Sized> {
    f: &'a F,
    h: &'a dyn Prox<T>,
    params: FistaParams,
    step: f64,
    restarts: usize,
    t: f64,
    /// Machine epsilon of the data's precision.
    eps: f64,
    scratch: Vec<T>,
    /// The extrapolated point.
    z: Vec<T>,
    /// `grad f(z)`.
    g: Vec<T>,
    /// The gradient step `z - s g` (the scratch of [`Prox::prox_gradient_step`]; separable
    /// priors never touch it).
    v: Vec<T>,
}

impl<T: Scalar, F: Smooth<T> + ?Sized> Iteration<T> for FistaIteration<'_, T, F> {
    fn space(&self) -> &dyn VectorSpace {
        self.f.domain_space()
    }

    fn step(&mut self, k: usize, x: &mut [T], x_prev: &[T]) -> Result<Progress, SolverError> {
        let space = self.f.domain_space();
        let fz = self
            .f
            .value_and_gradient(&mut self.g, &self.z, &mut self.scratch);
        if !self.params.backtracking
            && self.params.restart == Restart::Never
            && self.h.is_elementwise()
        {
            // Nothing between the prox and the extrapolation needs all of `x` at once: one sweep
            // through cache-sized sub-blocks does both.
            let t_next = next_momentum(self.t);
            let (xx, dd) = prox_step_extrapolate_with_norms(
                self.h,
                x,
                &mut self.z,
                &self.g,
                x_prev,
                T::Real::from_f64_lossy(self.step),
                (self.t - 1.0) / t_next,
                &mut self.v,
            )?;
            self.t = t_next;
            let (xx, dd) = space.sum2(xx, dd);
            return Ok(norms_progress(xx, dd, self.params.tol));
        }
        loop {
            // x = prox_{s h}(z - s g): one pass over memory for separable priors.
            self.h.prox_gradient_step(
                x,
                &self.z,
                &self.g,
                T::Real::from_f64_lossy(self.step),
                &mut self.v,
            )?;
            if !self.params.backtracking {
                break;
            }
            let bregman = self
                .f
                .bregman_distance(x, &self.z, fz, &self.g, &mut self.scratch);
            let quad = space.distance(x, &self.z).powi(2);
            let slack = BACKTRACKING_SLACK_ULPS * self.eps;
            let bound = (1.0 + slack) * quad / (2.0 * self.step) + slack * fz.abs();
            if bregman.is_finite() && bregman <= bound {
                break;
            }
            self.step *= 0.5;
            if self.step < MIN_BACKTRACKING_STEP {
                return Err(SolverError::Diverged {
                    iteration: k,
                    quantity: "backtracking step (f is not smooth or not finite here)",
                    value: self.step,
                });
            }
        }
        let mut t_next = next_momentum(self.t);
        if self.params.restart == Restart::Never {
            // No restart test: the norms and the extrapolation share one pass over memory.
            let (xx, dd) = extrapolate_with_norms(&mut self.z, x, x_prev, (self.t - 1.0) / t_next);
            self.t = t_next;
            let (xx, dd) = space.sum2(xx, dd);
            return Ok(norms_progress(xx, dd, self.params.tol));
        }
        let x_norm = space.norm(x);
        let rel = crate::vector::relative_change(space, x, x_prev, x_norm);
        // <z - x, x - x_prev> > 0: the momentum points uphill.
        let mut c = 0.0;
        for ((&zi, &xi), &pi) in self.z.iter().zip(x.iter()).zip(x_prev) {
            c += re_conj_mul(zi - xi, xi - pi);
        }
        if space.sum(c) > 0.0 {
            self.restarts += 1;
            self.t = 1.0;
            t_next = 1.0;
        }
        extrapolate(&mut self.z, x, x_prev, (self.t - 1.0) / t_next);
        self.t = t_next;
        Ok(Progress::primal(rel, self.params.tol, Some(x_norm)))
    }

    fn objective(&mut self, x: &[T]) -> Result<f64, SolverError> {
        Ok(self.f.value(x, &mut self.scratch) + value_or_nan(self.f.domain_space(), self.h, x)?)
    }

    /// The prox writes all of `x` from `z` and `g`: the driver may alternate buffers.
    fn overwrites_iterate(&self) -> bool {
        true
    }
}

/// Beck and Teboulle's `t_{k+1} = (1 + sqrt(1 + 4 t_k^2)) / 2`.
fn next_momentum(t: f64) -> f64 {
    0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt())
}

/// The progress of a step from `||x||^2` and `||x - x_prev||^2`: the relative step
/// `||x - x_prev|| / ||x||` (absolute when `x = 0`).
fn norms_progress(xx: f64, dd: f64, tol: f64) -> Progress {
    let x_norm = xx.sqrt();
    let dx = dd.sqrt();
    let rel = if x_norm > 0.0 { dx / x_norm } else { dx };
    Progress::primal(rel, tol, Some(x_norm))
}
