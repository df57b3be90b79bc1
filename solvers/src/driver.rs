//! The one iteration loop of every solver: a solver is its step ([`Iteration`]); [`run`] owns the
//! loop, the [`Monitor`], the stopping rules and the divergence guard (argmin's `Solver` and
//! `Executor` split).

use clip_operators::{LocalSpace, Scalar, VectorSpace};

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
    /// How the iterate spreads over processes ([`LocalSpace`] by default; a solver gives its
    /// operator's domain space): the driver's norm of `x` and the monitor's reference error
    /// are taken over it, so every process takes the same stopping decision.
    fn space(&self) -> &dyn VectorSpace {
        &LocalSpace
    }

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

    /// Whether [`step`](Self::step) writes every element of `x` without reading what `x` held on
    /// entry (FISTA: the prox writes the new iterate from the extrapolated point and the
    /// gradient). The driver then alternates two buffers, handing the step the older one to
    /// overwrite, instead of copying `x` to `x_prev` before every step: one pass over memory less
    /// per iteration, the same iterates. By default `false` (CG and the others update `x` in place).
    fn overwrites_iterate(&self) -> bool {
        false
    }
}

/// Runs `iteration` from the warm start `x` for at most `max_iter` steps, using `x_prev` (the
/// length of `x`) as the copy of the previous iterate:
///
/// 1. `start`; if it reports convergence, no step runs;
/// 2. for `k = 1..=max_iter`: copy `x` to `x_prev`, `step`; on an error or a non-finite `||x||`,
///    restore `x` from `x_prev` and return the error ([`SolverError::Diverged`] for `||x||`), so a
///    solve never hands back a NaN image; record the iteration in `monitor` (the observer may
///    stop the run); stop when the step reports convergence. For a method that
///    [overwrites its iterate](Iteration::overwrites_iterate) the two buffers take turns instead
///    of the copy, and the last good iterate is copied into `x` once at the end;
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
    monitor.begin(iteration.space(), x.len(), max_iter)?;
    let start = iteration.start(x)?;
    if start.converged {
        let objective = iteration.objective(x)?;
        return Ok(monitor.finish(0, StopReason::Converged, start.primal_residual, objective));
    }
    let mut last = start;
    let mut stop = StopReason::IterationCap;
    let alternate = iteration.overwrites_iterate();
    // Where the current iterate lives: `x`, or `x_prev` after an odd number of alternating steps.
    let mut current_in_x = true;
    let mut k = 0;
    let failure = loop {
        if k == max_iter {
            break None;
        }
        k += 1;
        let stepped = if alternate {
            let (out, prev) = if current_in_x {
                (&mut *x_prev, &*x)
            } else {
                (&mut *x, &*x_prev)
            };
            iteration.step(k, out, prev)
        } else {
            clip_operators::copy_parallel(x_prev, x);
            iteration.step(k, x, x_prev)
        };
        let progress = match stepped {
            Ok(p) => p,
            Err(e) => break Some(e),
        };
        // The step wrote into `x`, unless it alternated from an iterate held in `x`.
        let new_in_x = !(alternate && current_in_x);
        let new = if new_in_x { &*x } else { &*x_prev };
        let x_norm = progress
            .x_norm
            .unwrap_or_else(|| iteration.space().norm(new));
        if !x_norm.is_finite() {
            break Some(SolverError::Diverged {
                iteration: k,
                quantity: "||x||",
                value: x_norm,
            });
        }
        current_in_x = new_in_x;
        last = progress;
        let reference_error = monitor.reference_error(iteration.space(), new);
        let flow = monitor.observe(
            reference_error,
            k,
            || iteration.objective(new),
            progress.primal_residual,
            progress.dual_residual,
        )?;
        if flow.is_break() {
            stop = StopReason::Observer;
            break None;
        }
        if progress.converged {
            stop = StopReason::Converged;
            break None;
        }
    };
    // The last good iterate into `x`: from the other buffer after alternating steps, or back
    // from the copy when the copying step failed.
    if !current_in_x || (failure.is_some() && !alternate) {
        x.copy_from_slice(x_prev);
    }
    if let Some(e) = failure {
        return Err(e);
    }
    let objective = iteration.objective(x)?;
    Ok(monitor.finish(k, stop, last.primal_residual, objective))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x_{k+1} = x_k / 2 + 1` element by element (a contraction to 2), written without reading
    /// `x` on entry; it fails at step `fail_at` (after writing garbage into `x`).
    struct Halving {
        alternate: bool,
        fail_at: usize,
    }

    impl Iteration<f64> for Halving {
        fn step(
            &mut self,
            k: usize,
            x: &mut [f64],
            x_prev: &[f64],
        ) -> Result<Progress, SolverError> {
            for (o, &p) in x.iter_mut().zip(x_prev) {
                *o = if k == self.fail_at {
                    f64::NAN
                } else {
                    0.5 * p + 1.0
                };
            }
            if k == self.fail_at {
                return Err(SolverError::Diverged {
                    iteration: k,
                    quantity: "test",
                    value: f64::NAN,
                });
            }
            Ok(Progress::running())
        }
        fn objective(&mut self, x: &[f64]) -> Result<f64, SolverError> {
            Ok(x.iter().sum())
        }
        fn overwrites_iterate(&self) -> bool {
            self.alternate
        }
    }

    /// Alternating buffers and copying give the same iterate after odd and even step counts, the
    /// same objective, and on a failure the last good iterate in `x`.
    #[test]
    fn alternating_buffers_equal_the_copying_driver() {
        let closed_form = |x0: f64, k: i32| 2.0 + (x0 - 2.0) * 0.5f64.powi(k);
        for max_iter in [1, 2, 5, 6] {
            for fail_at in [usize::MAX, 3, 4] {
                let mut results = Vec::new();
                for alternate in [false, true] {
                    let mut x = vec![10.0, -6.0, 2.0];
                    let mut x_prev = vec![0.0; 3];
                    let mut it = Halving { alternate, fail_at };
                    let outcome = run(&mut it, &mut x, &mut x_prev, max_iter, &mut Monitor::new());
                    let good = max_iter.min(fail_at - 1) as i32;
                    for (v, x0) in x.iter().zip([10.0, -6.0, 2.0]) {
                        assert_eq!(
                            *v,
                            closed_form(x0, good),
                            "alternate {alternate}, {max_iter}, {fail_at}"
                        );
                    }
                    assert_eq!(outcome.is_err(), fail_at <= max_iter);
                    results.push((x, outcome.map(|s| s.objective).ok()));
                }
                assert_eq!(results[0], results[1]);
            }
        }
    }
}
