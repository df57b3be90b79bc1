//! [`Monitor`]: the history every solver records, the error against a reference, and an observer
//! callback that can report progress or stop a run.

use std::ops::ControlFlow;
use std::time::Instant;

use clip_operators::Scalar;

use clip_operators::VectorSpace;

use crate::vector::check_finite;
use crate::SolverError;

/// One row of a solver's history, recorded after iteration `iteration`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationRecord {
    /// Iterations done (1-based).
    pub iteration: usize,
    /// The objective at the current iterate; NaN on iterations where it was not evaluated
    /// ([`Monitor::objective_every`]) and for plug-and-play runs, which have none.
    pub objective: f64,
    /// The solver's primal residual: `||b - M x|| / ||b||` for CG (the recurrence residual),
    /// `||A^H (y - A x) - lambda x|| / ||A^H y||` for CGLS, `||x_k - x_{k-1}|| / ||x_k||` for
    /// FISTA, RED and PDHG, and `||K x - z|| / max(||K x||, ||z||)` for ADMM.
    pub primal_residual: f64,
    /// The dual residual: `||y_k - y_{k-1}|| / ||y_k||` of the dual variable for PDHG,
    /// `||K^H (z_k - z_{k-1})|| / ||K^H u_k||` for ADMM; NaN for the primal-only methods.
    pub dual_residual: f64,
    /// Seconds since the solve started.
    pub elapsed_s: f64,
    /// `||x_k - x_ref|| / ||x_ref||` when a reference was given ([`Monitor::with_reference`]).
    pub reference_error: Option<f64>,
}

/// The observer: called after every iteration with its record; returning
/// `ControlFlow::Break(())` stops the solve (reported as [`StopReason::Observer`]).
pub type Observer<'a> = Box<dyn FnMut(&IterationRecord) -> ControlFlow<()> + 'a>;

/// Why a solve returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The solver's stopping rule was met within the iteration cap.
    Converged,
    /// The iteration cap was reached first.
    IterationCap,
    /// The observer asked to stop.
    Observer,
}

/// What every solve reports, whatever the method.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveSummary {
    /// Iterations run.
    pub iterations: usize,
    /// Why it returned.
    pub stop: StopReason,
    /// The last primal residual (see [`IterationRecord::primal_residual`]).
    pub primal_residual: f64,
    /// The objective at the returned iterate (evaluated once at the end; NaN for plug-and-play).
    pub objective: f64,
    /// Wall-clock seconds of the whole solve.
    pub seconds: f64,
    /// One record per iteration.
    pub history: Vec<IterationRecord>,
}

impl SolveSummary {
    /// Whether the stopping rule was met.
    pub fn converged(&self) -> bool {
        self.stop == StopReason::Converged
    }
}

/// Collects a solve's history and forwards each record to an optional observer.
///
/// ```
/// use std::ops::ControlFlow;
/// use clip_operators::algebra::Diagonal;
/// use clip_solvers::{cg, CgParams, Monitor, StopReason};
/// let m = Diagonal::new((1..=50).map(f64::from).collect(), [50]).unwrap();
/// let truth: Vec<f64> = (0..50).map(|i| 1.0 / (i as f64 + 1.0)).collect();
/// let b = vec![1.0; 50]; // M truth = b
/// let mut seen = Vec::new();
/// let mut monitor = Monitor::new().with_reference(&truth).with_observer(|rec| {
///     seen.push(rec.iteration);
///     if rec.iteration == 5 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
/// });
/// let mut x = vec![0.0; 50];
/// let info = cg(&m, &b, &mut x, None, &CgParams::default(), &mut monitor).unwrap();
/// drop(monitor);
/// assert_eq!(info.summary.stop, StopReason::Observer);
/// assert_eq!(seen, [1, 2, 3, 4, 5]);
/// let errors: Vec<f64> = info.summary.history.iter().map(|r| r.reference_error.unwrap()).collect();
/// assert!(errors[4] < errors[0]); // the error against the reference falls
/// ```
pub struct Monitor<'a, T: Scalar> {
    reference: Option<(&'a [T], f64)>,
    observer: Option<Observer<'a>>,
    objective_every: usize,
    keep_history: bool,
    start: Instant,
    history: Vec<IterationRecord>,
}

impl<T: Scalar> std::fmt::Debug for Monitor<'_, T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Monitor")
            .field("reference", &self.reference.map(|r| r.0.len()))
            .field("observer", &self.observer.is_some())
            .field("objective_every", &self.objective_every)
            .field("keep_history", &self.keep_history)
            .field("records", &self.history.len())
            .finish()
    }
}

impl<T: Scalar> Default for Monitor<'_, T> {
    fn default() -> Self {
        Monitor::new()
    }
}

impl<'a, T: Scalar> Monitor<'a, T> {
    /// No reference, no observer, the objective evaluated on every iteration.
    pub fn new() -> Self {
        Monitor {
            reference: None,
            observer: None,
            objective_every: 1,
            keep_history: true,
            start: Instant::now(),
            history: Vec::new(),
        }
    }

    /// No history, no objective, no reference, no observer: what an inner solve uses (an inner CG
    /// inside ADMM or RED), so that it records and allocates nothing per iteration.
    pub fn silent() -> Self {
        Monitor {
            objective_every: 0,
            keep_history: false,
            ..Monitor::new()
        }
    }

    /// Also record `||x_k - reference|| / ||reference||` (the absolute error when the reference is zero).
    ///
    /// On vectors spread over processes (a distributed solve) the reference is this process's
    /// part, and the error is over the whole vector.
    pub fn with_reference(mut self, reference: &'a [T]) -> Self {
        // Its norm is taken when the solve begins, over the solution's space.
        self.reference = Some((reference, 1.0));
        self
    }

    /// Call `observer` after every iteration (progress bars, logging, early stopping).
    pub fn with_observer(
        mut self,
        observer: impl FnMut(&IterationRecord) -> ControlFlow<()> + 'a,
    ) -> Self {
        self.observer = Some(Box::new(observer));
        self
    }

    /// Evaluate the objective only every `every` iterations (0: never during the run, only at the
    /// end). The objective can cost an extra operator application per iteration (FISTA evaluates
    /// `A x` where its gradient needs `A z`); timing runs switch it off.
    pub fn objective_every(mut self, every: usize) -> Self {
        self.objective_every = every;
        self
    }

    /// Whether the objective is wanted after iteration `k`.
    fn wants_objective(&self, k: usize) -> bool {
        self.objective_every != 0 && k.is_multiple_of(self.objective_every)
    }

    /// Records iteration `k` at iterate `x`, evaluating `objective` only on the iterations
    /// [`objective_every`](Self::objective_every) asks for (NaN otherwise); `Break` when the
    /// observer asks to stop.
    ///
    /// # Errors
    /// Whatever the objective's evaluation returns (a denoiser failing inside RED's energy).
    pub(crate) fn observe(
        &mut self,
        reference_error: Option<f64>,
        k: usize,
        objective: impl FnOnce() -> Result<f64, SolverError>,
        primal_residual: f64,
        dual_residual: f64,
    ) -> Result<ControlFlow<()>, SolverError> {
        let objective = if self.wants_objective(k) {
            objective()?
        } else {
            f64::NAN
        };
        Ok(self.record(
            reference_error,
            k,
            objective,
            primal_residual,
            dual_residual,
        ))
    }

    /// Checks the reference against the problem size; restarts the clock, clears the history and
    /// reserves room for `max_iter` records (up to a cap), so recording allocates nothing per
    /// iteration.
    pub(crate) fn begin(
        &mut self,
        space: &dyn VectorSpace,
        n: usize,
        max_iter: usize,
    ) -> Result<(), SolverError> {
        if let Some((r, norm)) = self.reference.as_mut() {
            crate::error::check_len("monitor: reference vs solution", r.len(), n)?;
            check_finite(space, "reference", r)?;
            let n = space.norm(r);
            *norm = if n > 0.0 { n } else { 1.0 };
        }
        self.start = Instant::now();
        self.history.clear();
        if self.keep_history {
            self.history.reserve(max_iter.min(1 << 16));
        }
        Ok(())
    }

    /// `||x - reference|| / ||reference||` over the whole vector, when a reference was given.
    pub(crate) fn reference_error(&self, space: &dyn VectorSpace, x: &[T]) -> Option<f64> {
        self.reference.map(|(r, n)| space.distance(x, r) / n)
    }

    /// Seconds since [`begin`](Self::begin).
    pub(crate) fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Records iteration `k` at iterate `x`; `Break` when the observer asks to stop.
    fn record(
        &mut self,
        reference_error: Option<f64>,
        k: usize,
        objective: f64,
        primal_residual: f64,
        dual_residual: f64,
    ) -> ControlFlow<()> {
        let rec = IterationRecord {
            iteration: k,
            objective,
            primal_residual,
            dual_residual,
            elapsed_s: self.elapsed(),
            reference_error,
        };
        if self.keep_history {
            self.history.push(rec);
        }
        match self.observer.as_mut() {
            Some(obs) => obs(&rec),
            None => ControlFlow::Continue(()),
        }
    }

    /// The summary of a finished run (moves the history out).
    pub(crate) fn finish(
        &mut self,
        iterations: usize,
        stop: StopReason,
        primal_residual: f64,
        objective: f64,
    ) -> SolveSummary {
        SolveSummary {
            iterations,
            stop,
            primal_residual,
            objective,
            seconds: self.elapsed(),
            history: std::mem::take(&mut self.history),
        }
    }
}
