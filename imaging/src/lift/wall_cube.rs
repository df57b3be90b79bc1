//! The transient wall cube from a LIFT measurement: LIFT's objective solved with clip's FISTA on
//! every time bin at once, through the batched per-time-bin lenslet model; then the crop to the
//! wall grid, LIFT's normalisation and the unwarp to wall time.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::time::Instant;

use clip_operators::algebra::Scaled;
use clip_operators::analysis::{opnorm, step_norm, OpNormParams};
use clip_operators::embodiments::{PerTimeBin, Projector};
use clip_operators::physics::ROUNDED_SPEED_OF_LIGHT;
use clip_operators::transforms::{Boundary, Gradient};
use clip_operators::{RealScalar, SharedOperator};
use clip_priors::{GroupL21, L2Data, LeastSquares, NonNegativeL1, Prox, Smooth};
use clip_solvers::{
    fista, pdhg, FistaParams, IterationRecord, Monitor, PdhgParams, Restart, SplitTerms,
};

use super::model::lift_frame_model;
use super::{LiftError, LiftMeasurement, WallGeometry};
use clip_operators::{BinSharing, WholeCube};

/// The floating-point precision of the solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// `f32`: half the memory and bandwidth of `f64`; LIFT's GPU code runs in single precision.
    #[default]
    F32,
    /// `f64`.
    F64,
}

clip_operators::named_variants!(Precision, "precision", {
    F32 => "f32", "single precision (as LIFT's GPU code)",
    F64 => "f64", "double precision",
});

/// The solver of [`solve_wall_cube`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum WallCubeSolver {
    /// LIFT's objective `1/2 ||A x - b||^2 + lambda ||x||_1`, `x >= 0`, by FISTA (Beck-Teboulle
    /// momentum, no restart, step `1 / ||A||^2`, `x_0 = 0`).
    #[default]
    Fista,
    /// LIFT's objective plus `tv_weight sum_t TV(x_t)`, the isotropic total variation of every
    /// time bin's wall image (spatial only, so that bins stay independent and gating stays
    /// exact), by PDHG (Chambolle-Pock) on `K = [A; s D]` with `s = ||A|| / sqrt 8` (both blocks of
    /// norm `||A||`, as `||D|| <= sqrt 8` in 2-D), `f = lambda ||.||_1 + i_{>= 0}` as the primal
    /// prox, `g = 1/2 ||. - b||^2 (+) (tv_weight / s) ||.||_{2,1}`, steps
    /// `tau = sigma = 0.99 / (sqrt 2 ||A||)`, from `x_0 = 0`, `y_0 = 0`.
    PdhgTv {
        /// The weight of the TV term (in the units of `lambda`).
        tv_weight: f64,
    },
}

impl WallCubeSolver {
    /// The default TV weight of [`WallCubeSolver::PdhgTv`] (`clip lift --tv-weight`).
    pub const DEFAULT_TV_WEIGHT: f64 = 0.05;

    /// Both solvers, the TV one at [`Self::DEFAULT_TV_WEIGHT`].
    pub const ALL: [WallCubeSolver; 2] = [
        WallCubeSolver::Fista,
        WallCubeSolver::PdhgTv {
            tv_weight: Self::DEFAULT_TV_WEIGHT,
        },
    ];

    /// Its name in flags and reports: `fista` or `pdhg-tv`.
    pub fn name(self) -> &'static str {
        match self {
            WallCubeSolver::Fista => "fista",
            WallCubeSolver::PdhgTv { .. } => "pdhg-tv",
        }
    }

    /// What it runs, in one line (the report's `solver`).
    pub fn description(self) -> &'static str {
        match self {
            WallCubeSolver::Fista => {
                "fista (Beck-Teboulle momentum, no restart, step 1/||A||^2, x0 = 0)"
            }
            WallCubeSolver::PdhgTv { .. } => {
                "pdhg-tv (Chambolle-Pock on [A; s D], tau = sigma = 0.99 / (sqrt 2 ||A||), x0 = 0)"
            }
        }
    }

    /// The TV weight (`None` for FISTA).
    pub fn tv_weight(self) -> Option<f64> {
        match self {
            WallCubeSolver::Fista => None,
            WallCubeSolver::PdhgTv { tv_weight } => Some(tv_weight),
        }
    }

    /// The same solver with the TV weight `tv_weight` where it has one.
    pub fn with_tv_weight(self, tv_weight: f64) -> Self {
        match self {
            WallCubeSolver::Fista => WallCubeSolver::Fista,
            WallCubeSolver::PdhgTv { .. } => WallCubeSolver::PdhgTv { tv_weight },
        }
    }
}

impl std::fmt::Display for WallCubeSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The names front ends list and parse (the TV solver at [`WallCubeSolver::DEFAULT_TV_WEIGHT`];
/// [`WallCubeSolver::with_tv_weight`] sets another).
impl clip_operators::named_variants::NamedVariant for WallCubeSolver {
    const WHAT: &'static str = "wall-cube solver";

    fn variants() -> &'static [Self] {
        &WallCubeSolver::ALL
    }

    fn variant_name(self) -> &'static str {
        self.name()
    }

    fn variant_description(self) -> &'static str {
        match self {
            WallCubeSolver::Fista => "FISTA on LIFT's objective 1/2 ||A x - b||^2 + lambda ||x||_1, x >= 0",
            WallCubeSolver::PdhgTv { .. } => {
                "PDHG on LIFT's objective plus --tv-weight times the TV of every time bin's wall image"
            }
        }
    }
}

impl std::str::FromStr for WallCubeSolver {
    type Err = clip_operators::named_variants::UnknownName;

    /// `fista`, or `pdhg-tv` (at [`WallCubeSolver::DEFAULT_TV_WEIGHT`]).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        clip_operators::named_variants::parse_variant(s)
    }
}

/// Which time bins are reconstructed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BinSelection {
    /// The bins from the first to the last that hold any non-zero measurement. The model is
    /// independent per bin, so from `x_0 = 0` a bin whose measurement is zero stays exactly zero:
    /// gating them out changes nothing in the result and saves their share of the work.
    #[default]
    Auto,
    /// Every bin (what LIFT's code does).
    All,
    /// Bins `first..end` (0-based, end exclusive); the rest are left at zero.
    Range {
        /// First bin, 0-based.
        first: usize,
        /// One past the last bin.
        end: usize,
    },
}

/// LIFT's `lambda` of the NLOS script (`1/2 ||A x - b||^2 + 0.1 ||x||_1`).
pub const NLOS_LAMBDA: f64 = 0.1;

/// Settings of [`solve_wall_cube`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallCubeParams {
    /// FISTA iterations (LIFT: exactly 30, from `x_0 = 0`).
    pub iterations: usize,
    /// The weight `lambda` of `lambda ||x||_1`; `None`: the published value, which
    /// [`run_lift`](super::run_lift) takes by the snapshot's kind (0.1 for a relay wall,
    /// [`LIF_LAMBDA`](super::LIF_LAMBDA) for light in flight) and [`solve_wall_cube`], which sees
    /// only the measurement, takes as LIFT's NLOS [`NLOS_LAMBDA`].
    pub lambda: Option<f64>,
    /// Precision of the solve.
    pub precision: Precision,
    /// Which bins to solve.
    pub bins: BinSelection,
    /// The solver (LIFT's FISTA by default).
    pub solver: WallCubeSolver,
    /// The lenslets' discretisation ([`Projector::Footprint`] by default: within 0.5 % of exact
    /// line integrals at every angle; [`Projector::Linear`] is the faster splat, up to 6.6 % off
    /// near 45 degrees, where the measured camera's first lenslet sits).
    pub projector: Projector,
}

impl Default for WallCubeParams {
    /// LIFT's settings: 30 iterations, the published `lambda`, in `f32`, bins gated from the
    /// data, the footprint projector.
    fn default() -> Self {
        WallCubeParams {
            iterations: 30,
            lambda: None,
            precision: Precision::F32,
            bins: BinSelection::Auto,
            solver: WallCubeSolver::Fista,
            projector: Projector::Footprint,
        }
    }
}

/// What [`solve_wall_cube`] produced.
#[derive(Debug, Clone)]
pub struct WallCubeSolution {
    /// The solution `x[i, j, t]`, row-major `[n_img, n_img, nt]` (time innermost), all `nt` bins
    /// (zero outside [`bins_solved`](Self::bins_solved)).
    pub cube: Vec<f32>,
    /// `N_img`.
    pub n_img: usize,
    /// Time bins of the measurement.
    pub nt: usize,
    /// The bins that were solved, `first..end`.
    pub bins_solved: std::ops::Range<usize>,
    /// `L = ||A||^2`, the Lipschitz constant of the data term's gradient (step `1 / L`).
    pub lipschitz: f64,
    /// Power iterations spent on `L` (on one bin's operator: `||A (x) I|| = ||A||`).
    pub power_iterations: usize,
    /// Iterations run.
    pub iterations: usize,
    /// The objective `1/2 ||A x - b||^2 + lambda ||x||_1` at the end (for
    /// [`WallCubeSolver::PdhgTv`] without the TV term, so that the solvers compare).
    pub objective: f64,
    /// `sum_t TV(x_t)` at the end (isotropic, per time bin).
    pub total_variation: f64,
    /// Seconds spent on `L` and in the FISTA loop.
    pub seconds_norm: f64,
    /// Seconds of the FISTA loop.
    pub seconds_fista: f64,
}

/// The bins `first..end` that hold a non-zero sample of `b` (`[k, u, t]`, time innermost), or
/// `0..0` when `b` is all zero.
pub fn signal_bins(b: &[f64], nt: usize) -> std::ops::Range<usize> {
    let mut first = nt;
    let mut end = 0;
    for line in b.chunks(nt.max(1)) {
        if let Some(f) = line.iter().position(|&v| v != 0.0) {
            first = first.min(f);
        }
        if let Some(l) = line.iter().rposition(|&v| v != 0.0) {
            end = end.max(l + 1);
        }
    }
    if first >= end {
        0..0
    } else {
        first..end
    }
}

/// Solves LIFT's objective on `measurement`:
///
/// ```text
/// min_{x >= 0}  1/2 ||A x - b||^2 + lambda ||x||_1,     A = PerTimeBin(LensletArray(theta_k = Angle_k - 90))
/// ```
///
/// by FISTA (Beck-Teboulle momentum, no restart) with step `1 / ||A||^2`, from `x_0 = 0`, for
/// exactly `params.iterations` iterations, over the selected bins at once; or, with
/// [`WallCubeSolver::PdhgTv`], the same objective plus the TV of every time bin's image by PDHG.
/// `||A||` is computed by power iteration on one bin's `N_img^2`-pixel operator. `on_iteration`
/// is called after each iteration with its number (for progress displays).
///
/// LIFT's `Solver_PlugPlay_FISTA.m` differs in its momentum rule
/// (`t_k = (1/20 + sqrt(1/2 + 4 t^2)) / 2`, plus a term `(t_{k-1} / t_k)(z_k - x_k)` and a clip of
/// the extrapolated point), and estimates `||A||^2` on the whole cube to a relative change of
/// 1e-3. Both solve the same problem; the closing correlation with LIFT's cube measures the gap.
///
/// # Errors
/// A bad parameter (`lambda` negative or not finite, a TV weight not positive and finite, zero
/// iterations, a bin range outside the measurement or empty), or a solver failure.
pub fn solve_wall_cube(
    measurement: &LiftMeasurement,
    params: &WallCubeParams,
    on_iteration: &mut dyn FnMut(usize),
) -> Result<WallCubeSolution, LiftError> {
    solve_wall_cube_with_start(measurement, params, None, &WholeCube, on_iteration)
}

/// [`solve_wall_cube`] with the selected bins shared between processes as `sharing` says: each
/// process solves its bins with the same solver (its sums completed across processes by the
/// shared operator's spaces), and every process returns the whole cube and the objective and
/// total variation over all bins. Every process of the sharing must call it with the same
/// measurement and parameters. With [`WholeCube`] it is [`solve_wall_cube`].
///
/// # Errors
/// As [`solve_wall_cube`], and the sharing's (fewer bins than processes).
pub fn solve_wall_cube_shared<S: BinSharing + ?Sized>(
    measurement: &LiftMeasurement,
    params: &WallCubeParams,
    sharing: &S,
    on_iteration: &mut dyn FnMut(usize),
) -> Result<WallCubeSolution, LiftError> {
    solve_wall_cube_with_start(measurement, params, None, sharing, on_iteration)
}

/// [`solve_wall_cube`] warm-started: from `start`'s cube on the bins solved instead of from zero
/// (FISTA's momentum and PDHG's dual start afresh). A sweep over `lambda` or the TV weight, or
/// more iterations on a cube already solved, then starts near its answer: on LetterN, from the
/// `lambda = 0.1` cube, the `lambda = 0.05` solve reaches the objective of 30 cold iterations in
/// 10, the `lambda = 0.2` one in 20 (BENCHMARKS.md, "Warm starts";
/// `examples/lift_warm_start.rs` measures it). Bins outside `start.bins_solved` start at its
/// zeros.
///
/// # Errors
/// As [`solve_wall_cube`], and [`LiftError::Parameter`] when `start` is of another shape
/// (`N_img` or time bins) or holds a value that is not finite.
pub fn solve_wall_cube_from(
    measurement: &LiftMeasurement,
    params: &WallCubeParams,
    start: &WallCubeSolution,
    on_iteration: &mut dyn FnMut(usize),
) -> Result<WallCubeSolution, LiftError> {
    if start.n_img != measurement.n_img
        || start.nt != measurement.nt
        || start.cube.len() != measurement.n_img * measurement.n_img * measurement.nt
    {
        return Err(LiftError::parameter(
            "warm start",
            format!("{} x {} x {}", start.n_img, start.n_img, start.nt),
            format!(
                "must be the measurement's {n} x {n} x {nt} cube",
                n = measurement.n_img,
                nt = measurement.nt
            ),
        ));
    }
    if let Some(i) = start.cube.iter().position(|v| !v.is_finite()) {
        return Err(LiftError::parameter(
            "warm start",
            start.cube[i],
            format!("must be finite (element {i})"),
        ));
    }
    solve_wall_cube_with_start(
        measurement,
        params,
        Some(&start.cube),
        &WholeCube,
        on_iteration,
    )
}

/// [`solve_wall_cube`] from `start` (`[n_img, n_img, nt]`, checked by the caller) or from zero.
fn solve_wall_cube_with_start<S: BinSharing + ?Sized>(
    measurement: &LiftMeasurement,
    params: &WallCubeParams,
    start: Option<&[f32]>,
    sharing: &S,
    on_iteration: &mut dyn FnMut(usize),
) -> Result<WallCubeSolution, LiftError> {
    let lambda = params.lambda.unwrap_or(NLOS_LAMBDA);
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(LiftError::parameter(
            "lambda",
            lambda,
            "must be finite and non-negative",
        ));
    }
    if params.iterations == 0 || params.iterations > 100_000 {
        return Err(LiftError::parameter(
            "iterations",
            params.iterations,
            "must be 1 ... 100000",
        ));
    }
    let nt = measurement.nt;
    let bins = match params.bins {
        BinSelection::All => 0..nt,
        BinSelection::Auto => signal_bins(&measurement.b, nt),
        BinSelection::Range { first, end } => {
            if !(first < end && end <= nt) {
                return Err(LiftError::parameter(
                    "bins",
                    format!("{first}..{end}"),
                    format!("must be a non-empty range within 0..{nt}"),
                ));
            }
            first..end
        }
    };
    match params.precision {
        Precision::F32 => {
            solve_typed::<f32, S>(measurement, params, bins, start, sharing, on_iteration)
        }
        Precision::F64 => {
            solve_typed::<f64, S>(measurement, params, bins, start, sharing, on_iteration)
        }
    }
}

/// The solve over the selected `bins`, of which this process solves `sharing.local_bins(bins)`
/// (all of them for [`WholeCube`]).
fn solve_typed<T: RealScalar, S: BinSharing + ?Sized>(
    measurement: &LiftMeasurement,
    params: &WallCubeParams,
    selected: std::ops::Range<usize>,
    start: Option<&[f32]>,
    sharing: &S,
    on_iteration: &mut dyn FnMut(usize),
) -> Result<WallCubeSolution, LiftError> {
    let n = measurement.n_img;
    let nt = measurement.nt;
    let t0 = Instant::now();
    let frame: SharedOperator<T> = Arc::new(lift_frame_model::<T>(
        &measurement.angles_deg,
        n,
        params.projector,
    )?);
    let norm = opnorm(
        frame.as_ref(),
        &OpNormParams {
            tol: 1e-7,
            max_iter: 2000,
            ..Default::default()
        },
    );
    let lipschitz = norm.norm * norm.norm;
    let seconds_norm = t0.elapsed().as_secs_f64();
    let mut solution = WallCubeSolution {
        cube: vec![0.0f32; n * n * nt],
        n_img: n,
        nt,
        bins_solved: selected.clone(),
        lipschitz,
        power_iterations: norm.iterations,
        iterations: 0,
        objective: 0.0,
        total_variation: 0.0,
        seconds_norm,
        seconds_fista: 0.0,
    };
    if selected.is_empty() {
        return Ok(solution);
    }
    // This process's bins: all of them, or its share.
    let bins = sharing.local_bins(selected)?;
    let m = bins.len();
    let shared_op = sharing.share::<T>(Arc::new(PerTimeBin::new(frame, m)?))?;
    let op = shared_op.as_ref();
    // b restricted to the bins: [k, u, t] with t in bins.
    let lines = measurement.b.len() / nt;
    let mut b = Vec::with_capacity(lines * m);
    for line in measurement.b.chunks(nt) {
        b.extend(line[bins.clone()].iter().map(|&v| T::from_f64_lossy(v)));
    }
    let data = LeastSquares::new(op, &b)?.with_lipschitz(lipschitz)?;
    let prior = NonNegativeL1::new(params.lambda.unwrap_or(NLOS_LAMBDA))?;
    let mut x = vec![T::zero(); op.domain().len()];
    if let Some(start) = start {
        for (line, from) in x.chunks_mut(m).zip(start.chunks(nt)) {
            for (v, &s) in line.iter_mut().zip(&from[bins.clone()]) {
                *v = T::from_f64_lossy(f64::from(s));
            }
        }
    }
    let t1 = Instant::now();
    let mut monitor = Monitor::new()
        .objective_every(0)
        .with_observer(|r: &IterationRecord| {
            on_iteration(r.iteration);
            ControlFlow::Continue(())
        });
    // Iterations run, and LIFT's objective at the end (FISTA's summary holds exactly it).
    let (iterations, objective) = match params.solver {
        WallCubeSolver::Fista => {
            let fista_params = FistaParams {
                step: Some(1.0 / lipschitz),
                backtracking: false,
                restart: Restart::Never,
                tol: 0.0,
                max_iter: params.iterations,
            };
            let summary = fista(&data, &prior, &mut x, &fista_params, &mut monitor)?.summary;
            (summary.iterations, summary.objective)
        }
        WallCubeSolver::PdhgTv { tv_weight } => {
            if !(tv_weight.is_finite() && tv_weight > 0.0) {
                return Err(LiftError::parameter(
                    "TV weight",
                    tv_weight,
                    "must be positive and finite",
                ));
            }
            let norm_a = lipschitz.sqrt();
            let gradient = Gradient::with_axes([n, n, m], &[0, 1], Boundary::Neumann)?;
            // `s` scales D to `||A||`: `||[A; s D]|| <= sqrt(||A||^2 + s^2 ||D||^2) = sqrt 2 ||A||`.
            let gradient_bound = step_norm::<T, _>(&gradient, &OpNormParams::default());
            let s = norm_a / gradient_bound;
            let data_term = L2Data::new(b.clone(), 1.0)?;
            let tv_term = GroupL21::new(tv_weight / s, 2)?;
            let op: SharedOperator<T> = shared_op.clone();
            let scaled_gradient: SharedOperator<T> = sharing.share::<T>(Arc::new(Scaled::new(
                T::from_f64_lossy(s),
                Arc::new(gradient),
            )))?;
            let terms = SplitTerms::new(vec![
                (&data_term as &dyn Prox<T>, op),
                (&tv_term as &dyn Prox<T>, scaled_gradient),
            ])?;
            let pdhg_params = PdhgParams {
                operator_norm: Some(std::f64::consts::SQRT_2 * norm_a),
                ratio: 1.0,
                theta: 1.0,
                tol: 0.0,
                max_iter: params.iterations,
                ..Default::default()
            };
            let summary = pdhg(
                Some(&prior),
                &terms,
                &mut x,
                None,
                &pdhg_params,
                &mut monitor,
            )?
            .summary;
            // PDHG's objective includes the TV term: LIFT's alone, so that the solvers compare.
            let mut scratch = vec![T::zero(); data.scratch_len()];
            let lifts = data.value(&x, &mut scratch) + sharing.sum(prior.value(&x)?);
            (summary.iterations, lifts)
        }
    };
    drop(monitor);
    solution.seconds_fista = t1.elapsed().as_secs_f64();
    solution.iterations = iterations;
    solution.objective = objective;
    solution.total_variation = sharing.sum(total_variation(&x, n, m));
    for (pixel, line) in x.chunks(m).enumerate() {
        let out = &mut solution.cube[pixel * nt + bins.start..pixel * nt + bins.end];
        for (o, v) in out.iter_mut().zip(line) {
            *o = v.to_f64_lossy() as f32;
        }
    }
    sharing.assemble(&mut solution.cube);
    Ok(solution)
}

/// `sum_{i,j,t} sqrt((x[i+1,j,t] - x[i,j,t])^2 + (x[i,j+1,t] - x[i,j,t])^2)` on an `[n, n, m]`
/// cube (time innermost), differences zero across the last row and column: the isotropic TV of
/// every time bin's image ([`Gradient`] over axes 0 and 1, Neumann), without allocating `D x`.
fn total_variation<T: RealScalar>(x: &[T], n: usize, m: usize) -> f64 {
    let at = |i: usize, j: usize, t: usize| x[(i * n + j) * m + t].to_f64_lossy();
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            for t in 0..m {
                let v = at(i, j, t);
                let di = if i + 1 < n { at(i + 1, j, t) - v } else { 0.0 };
                let dj = if j + 1 < n { at(i, j + 1, t) - v } else { 0.0 };
                sum += di.hypot(dj);
            }
        }
    }
    sum
}

/// The centred `2 half + 1` square of an `[n, n, nt]` cube, LIFT's `imcrop_local` about
/// `round((n + 1) / 2)` (1-based), normalised like LIFT's `norm1` over the whole cropped cube:
/// `(x - min) / (max - min)`. For `n = 174`: rows and columns 26 ... 150 (1-based), 125 x 125.
///
/// # Errors
/// [`LiftError::Parameter`] when the crop does not fit, or the cube is constant.
pub fn crop_and_normalise(
    cube: &[f32],
    n: usize,
    nt: usize,
    half: usize,
) -> Result<(Vec<f32>, usize), LiftError> {
    let centre = (n + 1).div_ceil(2); // MATLAB round((n+1)/2), 1-based
    if half + 1 > centre || centre + half > n {
        return Err(LiftError::parameter(
            "crop half-size",
            half,
            format!("does not fit a {n} x {n} image"),
        ));
    }
    let side = 2 * half + 1;
    let first = centre - half - 1; // 0-based
    let mut out = Vec::with_capacity(side * side * nt);
    for i in first..first + side {
        for j in first..first + side {
            let p = (i * n + j) * nt;
            out.extend_from_slice(&cube[p..p + nt]);
        }
    }
    let (lo, hi) = out
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return Err(LiftError::parameter(
            "reconstruction",
            format!("min {lo}, max {hi}"),
            "is constant: the data hold no signal in the solved bins",
        ));
    }
    let s = 1.0 / (hi as f64 - lo as f64);
    for v in &mut out {
        *v = ((*v as f64 - lo as f64) * s) as f32;
    }
    Ok((out, side))
}

/// LIFT's `nlos_unwarp`: each wall pixel's time series is shifted circularly **earlier** by its
/// [`unwarp_shifts`] bin count (with `c` = [`ROUNDED_SPEED_OF_LIGHT`], as LIFT's code), so that
/// time is referenced to the wall. Pixels with a NaN position are not shifted. Returns the shifts
/// (bins, per pixel).
///
/// # Errors
/// [`LiftError::Parameter`] when the cube's side differs from the wall grid, or `dt` is not a
/// positive number.
pub fn unwarp_to_wall_time(
    cube: &mut [f32],
    side: usize,
    nt: usize,
    wall: &WallGeometry,
    dt_s: f64,
) -> Result<Vec<i64>, LiftError> {
    if wall.grid_shape != [side, side] {
        return Err(LiftError::parameter(
            "wall grid",
            format!("{:?}", wall.grid_shape),
            format!("the cube is {side} x {side}"),
        ));
    }
    let shifts = unwarp_shifts(wall, dt_s, ROUNDED_SPEED_OF_LIGHT)?;
    for (series, &s) in cube.chunks_mut(nt).zip(&shifts) {
        series.rotate_left(s.rem_euclid(nt as i64) as usize);
    }
    Ok(shifts)
}

/// The unwarp's shift of each wall pixel, `round(d / (c dt))` bins with
/// `d = |grid_pos - camera_pos| - |laser_pos - camera_pos|` (the extra camera-side path), for the
/// speed of light `c` given (0 for a pixel with a NaN position).
///
/// # Errors
/// [`LiftError::Parameter`] when `dt` or `c` is not a positive number.
pub fn unwarp_shifts(
    wall: &WallGeometry,
    dt_s: f64,
    speed_of_light: f64,
) -> Result<Vec<i64>, LiftError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(LiftError::parameter(
            "dt",
            dt_s,
            "must be a positive number of seconds",
        ));
    }
    if !(speed_of_light.is_finite() && speed_of_light > 0.0) {
        return Err(LiftError::parameter(
            "speed of light",
            speed_of_light,
            "must be a positive number of metres per second",
        ));
    }
    let delta = speed_of_light * dt_s;
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let laser_to_camera = dist(wall.laser_pos, wall.camera_pos);
    Ok(wall
        .grid_pos
        .iter()
        .map(|&p| {
            let shift = ((dist(p, wall.camera_pos) - laser_to_camera) / delta).round();
            if shift.is_finite() {
                shift as i64
            } else {
                0
            }
        })
        .collect())
}
