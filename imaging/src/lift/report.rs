//! [`LiftReport`]: `report.json` of a LIFT run, built from the job and the run by the library
//! (the command line only adds how many processes shared the solve).

use serde::Serialize;

use super::{LiftJob, LiftRun, SnapshotKind, StageTime};
use crate::run_header::RunHeader;

/// The objective every LIFT solve reports (`objective`), in words.
pub const LIFT_OBJECTIVE_DEFINITION: &str = "1/2 ||A x - b||^2 + lambda ||x||_1, x >= 0 (b: min/max-normalised bands; pdhg-tv also minimises tv_weight times total_variation, left out here)";

/// `report.json` of `clip lift`.
#[derive(Debug, Clone, Serialize)]
pub struct LiftReport {
    /// The tool, version, threads and command line.
    #[serde(flatten)]
    pub header: RunHeader,
    /// Processes that shared the solve (MPI ranks; 1 without `mpirun`).
    pub ranks: usize,
    /// The snapshot read.
    pub input: String,
    /// The calibration file used.
    pub calibration: String,
    /// The streak-distortion sidecar used.
    pub sidecar: String,
    /// NLOS wall cube or light-in-flight video.
    pub kind: SnapshotKind,
    /// The solver, described.
    pub solver: &'static str,
    /// Its TV weight (PDHG-TV only).
    pub tv_weight: Option<f64>,
    /// What `objective` measures ([`LIFT_OBJECTIVE_DEFINITION`]).
    pub objective_definition: &'static str,
    /// The L1 weight used.
    pub lambda: f64,
    /// Iterations run.
    pub iterations: usize,
    /// The solve's precision.
    pub precision: &'static str,
    /// The lenslets' discretisation.
    pub projector: &'static str,
    /// The band resampling filter.
    pub resample_filter: &'static str,
    /// `N_img`.
    pub n_img: usize,
    /// `[side, side, bins]`.
    pub cube_shape: [usize; 3],
    /// Bins of the cube.
    pub bins_total: usize,
    /// The bins solved, `[first, end)`.
    pub bins_solved: [usize; 2],
    /// How many.
    pub bins_solved_count: usize,
    /// `||A||^2`.
    pub lipschitz: f64,
    /// Power iterations of the norm estimate.
    pub power_iterations: usize,
    /// The objective at the end.
    pub objective: f64,
    /// `sum_t TV(x_t)` of the solution.
    pub total_variation: f64,
    /// The bin width, seconds (when known).
    pub dt_s: Option<f64>,
    /// Stage times.
    pub stages: Vec<StageTime>,
    /// Their sum, seconds.
    pub seconds_total: f64,
    /// The files written.
    pub files: Vec<&'static str>,
}

impl LiftReport {
    /// The report of `run`, made by `job` over `ranks` processes.
    pub fn new(job: &LiftJob, run: &LiftRun, ranks: usize) -> Self {
        let params = &job.params;
        LiftReport {
            header: RunHeader::new("clip lift"),
            ranks,
            input: job.input.display().to_string(),
            calibration: run.calibration_file.display().to_string(),
            sidecar: run.sidecar_file.display().to_string(),
            kind: run.kind,
            solver: params.solver.description(),
            tv_weight: params.solver.tv_weight(),
            objective_definition: LIFT_OBJECTIVE_DEFINITION,
            lambda: run.lambda,
            iterations: run.iterations,
            precision: params.precision.name(),
            projector: params.projector.name(),
            resample_filter: job.filter.name(),
            n_img: run.n_img,
            cube_shape: [run.side, run.side, run.nt],
            bins_total: run.nt,
            bins_solved: run.sidecar.bins_solved,
            bins_solved_count: run.sidecar.bins_solved[1] - run.sidecar.bins_solved[0],
            lipschitz: run.lipschitz,
            power_iterations: run.power_iterations,
            objective: run.objective,
            total_variation: run.total_variation,
            dt_s: run.sidecar.dt_s,
            stages: run.stages.clone(),
            seconds_total: run.stages.iter().map(|s| s.seconds).sum(),
            files: run.kind.output_files().to_vec(),
        }
    }
}
