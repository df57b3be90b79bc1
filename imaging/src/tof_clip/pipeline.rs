//! The ToF-CLIP pipelines in the shape of every modality: a job, `run` into a run that holds
//! the library-built report, and `write`. [`TofSimulateJob`] -> [`run_tof_simulate`] ->
//! [`write_tof_simulate`] (`clip tof simulate`); [`TofReconstructJob`] ->
//! [`run_tof_reconstruct`] -> [`write_tof_reconstruct`] (`clip tof reconstruct`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clip_operators::RealScalar;
use serde::Serialize;

use super::{
    hidden_returns, read_snapshot, reconstruct_light_field, reconstruct_tof, simulate_snapshot,
    write_reconstruction, write_snapshot, DepthSweep, Gate, HiddenReturns, LightFieldModel,
    LightFieldParams, Rendering, SnapshotSidecar, TofClipCamera, TofMethod, TofReconstruction,
    TofReconstructionParams, TofScene, TofTimings, HIDDEN_RETURN_FILES, PROTOTYPE_BINS,
    PROTOTYPE_IMAGE_SIDE, RECONSTRUCTION_FILES,
};
use crate::lift::Precision;
use crate::noise::SensorNoise;
use crate::progress::{Progress, Stage};
use crate::run_header::RunHeader;
use crate::ImagingError;

/// What `clip tof simulate` simulates. The default is the README's run: the boxes scene on
/// the prototype camera (125 pixels, 1016 bins), 1000 photons at 1 m, 3 x 3 sub-rays, read
/// noise 0.5 photons, seed 1.
#[derive(Debug, Clone, PartialEq)]
pub struct TofSimulateJob {
    /// The built-in scene.
    pub scene: TofScene,
    /// Image side of each view and slit pixels per lenslet.
    pub n: usize,
    /// Time bins.
    pub bins: usize,
    /// Photons and sub-rays.
    pub rendering: Rendering,
    /// Read noise, photons (standard deviation); Poisson noise is always applied.
    pub read_noise: f64,
    /// Noise seed.
    pub seed: u64,
}

impl Default for TofSimulateJob {
    fn default() -> Self {
        TofSimulateJob {
            scene: TofScene::Boxes,
            n: PROTOTYPE_IMAGE_SIDE,
            bins: PROTOTYPE_BINS,
            rendering: Rendering::default(),
            read_noise: 0.5,
            seed: 1,
        }
    }
}

/// A simulated snapshot and its sidecar (the camera, the scene, the noise).
#[derive(Debug, Clone)]
pub struct TofSimulateRun {
    /// `[views, n, bins]`, photons, time innermost.
    pub snapshot: Vec<f64>,
    /// `snapshot.json`.
    pub sidecar: SnapshotSidecar,
}

impl TofSimulateRun {
    /// The photons the snapshot holds.
    pub fn photons(&self) -> f64 {
        self.snapshot.iter().sum()
    }
}

/// Simulates the job's scene (ray and pulse geometry, then Poisson and read noise).
/// `progress` hears [`Stage::Simulate`].
///
/// # Errors
/// A camera, scene or rendering out of range, or one too large for memory.
pub fn run_tof_simulate(
    job: &TofSimulateJob,
    progress: &mut dyn Progress,
) -> Result<TofSimulateRun, ImagingError> {
    let mut camera = TofClipCamera::prototype(job.n)?;
    camera.time.bins = job.bins;
    let setup = job.scene.build(&camera)?;
    progress.update(Stage::Simulate, 0, 1);
    let mut snapshot = simulate_snapshot(&setup.camera, &setup.scene, &job.rendering)?;
    SensorNoise::new(1.0, job.read_noise)?.apply(&mut snapshot, job.seed);
    progress.update(Stage::Simulate, 1, 1);
    let sidecar = SnapshotSidecar::simulated(
        &setup.camera,
        job.scene.name(),
        &job.rendering,
        job.read_noise,
        job.seed,
    );
    Ok(TofSimulateRun { snapshot, sidecar })
}

/// Writes `snapshot.npy` and `snapshot.json` into `out` (whole or not at all); returns the
/// folder.
///
/// # Errors
/// A file that cannot be written.
pub fn write_tof_simulate(run: &TofSimulateRun, out: &Path) -> Result<PathBuf, ImagingError> {
    write_snapshot(out, &run.snapshot, &run.sidecar, |_| Ok(()))
}

/// What `clip tof reconstruct` reconstructs, and how. [`TofReconstructJob::new`] is the
/// README's run: PDHG with non-negative TV (weight 0.3, 40 iterations per group of bins) in
/// f32, then the occlusion model.
#[derive(Debug, Clone, PartialEq)]
pub struct TofReconstructJob {
    /// The snapshot (`.npy` with its `.json` beside it), or the folder `tof simulate` wrote.
    pub input: PathBuf,
    /// The first pass: method, solver, prior, weight, iterations, gating and sweep.
    pub params: TofReconstructionParams,
    /// The first pass's precision (the occlusion model always solves in f64).
    pub precision: Precision,
    /// [`LightFieldModel::Occlusion`]: the layers solved again with each view's visibility
    /// (not for the adjoint method, which is always the first pass alone).
    pub model: LightFieldModel,
}

impl TofReconstructJob {
    /// The default reconstruction of `input`.
    pub fn new(input: impl Into<PathBuf>) -> Self {
        TofReconstructJob {
            input: input.into(),
            params: TofReconstructionParams::default(),
            precision: Precision::F32,
            model: LightFieldModel::Occlusion,
        }
    }

    /// Whether the occlusion model runs (it does not for the adjoint method).
    pub fn solves_occlusion(&self) -> bool {
        self.model == LightFieldModel::Occlusion && self.params.method != TofMethod::Adjoint
    }
}

/// `report.json` of `clip tof reconstruct`.
#[derive(Debug, Clone, Serialize)]
pub struct TofReport {
    /// The tool, version, threads and command line.
    #[serde(flatten)]
    pub header: RunHeader,
    /// The snapshot read.
    pub input: String,
    /// Its camera.
    pub camera: TofClipCamera,
    /// The first pass's method.
    pub method: &'static str,
    /// Its solver.
    pub solver: &'static str,
    /// Its prior.
    pub prior: &'static str,
    /// The prior weight, relative to the adjoint estimate's brightest pixel.
    pub weight_relative: f64,
    /// Iterations per group of bins.
    pub iterations_per_group: usize,
    /// The precision solved in.
    pub precision: &'static str,
    /// The decisions that model only what the snapshot needs, with their savings.
    pub decisions: Vec<String>,
    /// The bins solved.
    pub gate: Gate,
    /// The span of the gated bins, `[first, end)`.
    pub window: [usize; 2],
    /// The refocus depths.
    pub sweep: DepthSweep,
    /// Iterations over every group (and the occlusion model's).
    pub iterations_total: usize,
    /// Pixels with a return.
    pub returns: usize,
    /// Points in `points.ply` (first returns).
    pub points: usize,
    /// Seconds per step.
    pub timings: TofTimings,
    /// Wall-clock seconds of the reconstruction.
    pub seconds_total: f64,
    /// `occlusion` (the layers solved again with each view's visibility) or `refocused`.
    pub model: String,
    /// Points behind the first returns (in points.ply after the first returns).
    pub hidden_returns: Option<usize>,
    /// The files written.
    pub files: Vec<&'static str>,
}

/// A reconstruction in the precision it was solved in.
#[derive(Debug, Clone)]
pub enum TofCube {
    /// Solved in f32.
    F32(TofReconstruction<f32>),
    /// Solved in f64 (and every occlusion-model run).
    F64(TofReconstruction<f64>),
}

/// What [`run_tof_reconstruct`] produced.
#[derive(Debug, Clone)]
pub struct TofReconstructRun {
    /// The reconstruction (with the occlusion model, its cube holds the layers solved again).
    pub reconstruction: TofCube,
    /// The returns behind the first ones (occlusion model only).
    pub hidden: Option<HiddenReturns>,
    /// The snapshot's camera.
    pub camera: TofClipCamera,
    /// `report.json`.
    pub report: TofReport,
}

/// Reads the job's snapshot and reconstructs it: the first pass (gating, depth sweep,
/// time-gain compensation, one refocused image per bin), then with the occlusion model the
/// layers again with each view's visibility and the returns behind the first ones.
/// `progress` hears [`Stage::Read`] and [`Stage::Solve`].
///
/// # Errors
/// An unreadable or inconsistent snapshot, parameters out of range, or a solver failure.
pub fn run_tof_reconstruct(
    job: &TofReconstructJob,
    progress: &mut dyn Progress,
) -> Result<TofReconstructRun, ImagingError> {
    progress.update(Stage::Read, 0, 1);
    let (snapshot, sidecar) = read_snapshot(&job.input)?;
    let camera = sidecar.camera;
    progress.update(Stage::Read, 1, 1);
    progress.update(Stage::Solve, 0, 1);
    let clock = Instant::now();
    let (reconstruction, hidden) = if job.solves_occlusion() {
        let lf_params = LightFieldParams {
            first_pass: job.params,
            model: LightFieldModel::Occlusion,
            solve: job.params.solve,
            ..LightFieldParams::default()
        };
        let lf = reconstruct_light_field(&snapshot, &camera, &lf_params)?;
        let hidden = hidden_returns(&lf, &camera, &lf_params)?;
        let mut rec = lf.first_pass;
        rec.cube = lf.layers;
        rec.iterations += lf.iterations;
        (TofCube::F64(rec), Some(hidden))
    } else if job.precision == Precision::F64 {
        let rec = reconstruct_tof::<f64>(&snapshot, &camera, &job.params)?;
        (TofCube::F64(rec), None)
    } else {
        let rec = reconstruct_tof::<f32>(&snapshot, &camera, &job.params)?;
        (TofCube::F32(rec), None)
    };
    let seconds = clock.elapsed().as_secs_f64();
    progress.update(Stage::Solve, 1, 1);
    let report = match &reconstruction {
        TofCube::F32(rec) => report(rec, seconds, hidden.as_ref(), &camera, job),
        TofCube::F64(rec) => report(rec, seconds, hidden.as_ref(), &camera, job),
    };
    Ok(TofReconstructRun {
        reconstruction,
        hidden,
        camera,
        report,
    })
}

/// Writes the reconstruction's files and `report.json` into `out` (whole or not at all);
/// returns the folder. `progress` hears [`Stage::Write`].
///
/// # Errors
/// A file that cannot be written (nothing is left behind).
pub fn write_tof_reconstruct(
    run: &TofReconstructRun,
    out: &Path,
    progress: &mut dyn Progress,
) -> Result<PathBuf, ImagingError> {
    progress.update(Stage::Write, 0, 1);
    let hidden = run.hidden.as_ref();
    let dir = match &run.reconstruction {
        TofCube::F32(rec) => write_reconstruction(rec, &run.camera, out, &run.report, hidden),
        TofCube::F64(rec) => write_reconstruction(rec, &run.camera, out, &run.report, hidden),
    }?;
    progress.update(Stage::Write, 1, 1);
    Ok(dir)
}

/// The report of `rec`: the job's settings, the decisions that modelled only what the snapshot
/// needs, and what the reconstruction found.
fn report<T: RealScalar>(
    rec: &TofReconstruction<T>,
    seconds: f64,
    hidden: Option<&HiddenReturns>,
    camera: &TofClipCamera,
    job: &TofReconstructJob,
) -> TofReport {
    let params = &job.params;
    let solved = rec.gate.bins.len();
    let n2 = camera.n * camera.n;
    let mut decisions = vec![
        format!(
            "gating: {solved} of {} bins hold signal and are solved ({:.1}x less work)",
            rec.gate.total_bins,
            rec.gate.total_bins as f64 / solved.max(1) as f64
        ),
        format!(
            "one refocused image per bin ({n2} unknowns), not a light field ({} unknowns): {}x fewer",
            camera.views() * n2,
            camera.views()
        ),
        format!(
            "{} refocus depths for {solved} bins ({} px parallax steps): one model per depth",
            rec.sweep.depths.len(),
            params.max_shear_step_px
        ),
        format!(
            "time-gain compensation: bin t times (r_t / {} m)^2 before the solve",
            params.reference_range_m
        ),
    ];
    if let Some(h) = hidden {
        decisions.push(format!(
            "occlusion model: each view's visibility of each layer from the first pass's range image; the layers solved again hold {} returns the reference view cannot see",
            h.points.len()
        ));
    }
    TofReport {
        header: RunHeader::new("clip tof reconstruct"),
        input: job.input.display().to_string(),
        camera: camera.clone(),
        method: params.method.name(),
        solver: params.solve.solver.name(),
        prior: params.solve.prior.name(),
        weight_relative: params.solve.weight,
        iterations_per_group: params.solve.max_iter,
        precision: if hidden.is_some() {
            Precision::F64.name()
        } else {
            job.precision.name()
        },
        decisions,
        gate: rec.gate.clone(),
        window: [rec.window.start, rec.window.end],
        sweep: rec.sweep.clone(),
        iterations_total: rec.iterations,
        returns: rec.range.returns,
        points: rec.points.len(),
        timings: rec.timings,
        seconds_total: seconds,
        model: if hidden.is_some() {
            LightFieldModel::Occlusion
        } else {
            LightFieldModel::Refocused
        }
        .to_string(),
        hidden_returns: hidden.map(|h| h.points.len()),
        files: RECONSTRUCTION_FILES
            .iter()
            .chain(if hidden.is_some() {
                &HIDDEN_RETURN_FILES[..]
            } else {
                &[]
            })
            .copied()
            .collect(),
    }
}
