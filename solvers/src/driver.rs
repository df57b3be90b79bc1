//! The one iteration loop of every solver: a solver is its step ([`Iteration`]); [`run`] owns the
//! loop, the [`Monitor`], the stopping rules and the divergence guard (argmin's `Solver` and
//! `Executor` split).

use clip_operators::{norm_f64, Scalar};

use crate::monitor::{Monitor, SolveSummary, StopReason};
use crate::SolverError;

/// What one step (or the start) of an iteration reports to the driver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The method's primal residual (see [`IterationRecord`](crate::IterationRecord)).
    pub primal_residual: f64,
    /// Its dual residual (NaN for the primal-only methods).
    pub dual_residual: f64,
    /// Whether the method's own stopping rule is met at the new iterate.
    pub converged: bool,
    /// `||x||` at the new iterate when the step computed it anyway (saves the driver a pass).
    pub x_norm: Option<f64>,
}

impl Progress {
    /// Not converged, no residuals yet: the start of a method that checks nothing before its first
    /// step.
    pub fn running() -> Self {
        Progress {
            primal_residual: f64::NAN,
            dual_residual: f64::NAN,
            converged: false,
            x_norm: None,
        }
    }

    /// Converged with primal residual `primal` (a start that already meets the rule).
    pub fn done(primal: f64) -> Self {
        Progress {
            primal_residual: primal,
            dual_residual: f64::NAN,
            converged: true,
            x_norm: None,
        }
    }

    /// A primal-only step with residual `primal`, converged when `tol > 0` and `primal <= tol`.
    pub fn primal(primal: f64, tol: f64, x_norm: Option<f64>) -> Self {
        Progress {
            primal_residual: primal,
            dual_residual: f64::NAN,
            converged: tol > 0.0 && primal <= tol,
            x_norm,
        }
    }
}

/// An iterative method as its step: the state it carries between iterations and what one
/// iteration does to `x`. [`run`] drives it.
pub trait Iteration<T: Scalar> {
    /// Called once with the warm start before the first step; a method whose start already meets
    /// its rule (CG with `b = 0`) returns `converged` and no step runs.
    ///
    /// # Errors
    /// Whatever the method refuses at its start.
    fn start(&mut self, _x: &mut [T]) -> Result<Progress, SolverError> {
        Ok(Progress::running())
    }

    /// Iteration `k` (1-based): updates `x` in place; `x_prev` holds the iterate before the step.
    ///
    /// # Errors
    /// A breakdown, a non-finite quantity, a failing prox or inner solve. The driver then
    /// restores `x` to `x_prev`.
    fn step(&mut self, k: usize, x: &mut [T], x_prev: &[T]) -> Result<Progress, SolverError>;

    /// The objective at `x` (recorded in the history on the iterations the monitor asks for, and
    /// once at the end); NaN where the method has none.
    ///
    /// # Errors
    /// An evaluation that fails (a denoiser inside RED's energy).
    fn objective(&mut self, x: &[T]) -> Result<f64, SolverError>;
}

/// Runs `iteration` from the warm start `x` for at most `max_iter` steps, using `x_prev` (the
/// length of `x`) as the copy of the previous iterate:
///
/// 1. `start`; if it reports convergence, no step runs;
/// 2. for `k = 1..=max_iter`: copy `x` to `x_prev`, `step`; on an error or a non-finite `||x||`,
///    restore `x` from `x_prev` and return the error ([`SolverError::Diverged`] for `||x||`), so a
///    solve never hands back a NaN image; record the iteration in `monitor` (the observer may
///    stop the run); stop when the step reports convergence;
/// 3. evaluate the objective at the returned `x` once and close the summary.
///
/// Allocates nothing beyond what `monitor` records.
///
/// # Errors
/// The monitor's reference does not fit `x`, or what `start`, `step` and `objective` return.
pub fn run<T: Scalar, I: Iteration<T> + ?Sized>(
    iteration: &mut I,
    x: &mut [T],
    x_prev: &mut [T],
    max_iter: usize,
    monitor: &mut Monitor<'_, T>,
) -> Result<SolveSummary, SolverError> {
    crate::error::check_len(
        "driver: previous iterate vs solution",
        x_prev.len(),
        x.len(),
    )?;
    monitor.begin(x.len(), max_iter)?;
    let start = iteration.start(x)?;
    if start.converged {
        let objective = iteration.objective(x)?;
        return Ok(monitor.finish(0, StopReason::Converged, start.primal_residual, objective));
    }
    let mut last = start;
    let mut stop = StopReason::IterationCap;
    let mut k = 0;
    while k < max_iter {
        k += 1;
        clip_operators::copy_parallel(x_prev, x);
        let progress = match iteration.step(k, x, x_prev) {
            Ok(p) => p,
            Err(e) => {
                x.copy_from_slice(x_prev);
                return Err(e);
            }
        };
        let x_norm = progress.x_norm.unwrap_or_else(|| norm_f64(x));
        if !x_norm.is_finite() {
            x.copy_from_slice(x_prev);
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "||x||",
                value: x_norm,
            });
        }
        last = progress;
        let flow = monitor.observe(
            k,
            x,
            || iteration.objective(x),
            progress.primal_residual,
            progress.dual_residual,
        )?;
        if flow.is_break() {
            stop = StopReason::Observer;
            break;
        }
        if progress.converged {
            stop = StopReason::Converged;
            break;
        }
    }
    let objective = iteration.objective(x)?;
    Ok(monitor.finish(k, stop, last.primal_residual, objective))
}
