//! [`DemoReport`]: `report.json` of the main job, what reproduces the run and what it measured.

use serde::Serialize;

use super::DemoJob;
use crate::run_header::RunHeader;

/// The schema id of [`DemoReport`] (its `schema` field); bumped when a field changes meaning.
pub const DEMO_REPORT_SCHEMA: &str = "clip.demo.report/2";

/// One depth of the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct DepthRecord {
    /// Depth, metres.
    pub depth_m: f64,
    /// `1 / depth`.
    pub dioptres: f64,
    /// Iterations of the warm-started per-depth solve (0 for the layered method: nothing is
    /// solved per depth).
    pub iterations: usize,
    /// Iterations of the cold per-depth solve (with `compare_cold`).
    pub iterations_cold: Option<usize>,
    /// Seconds spent on this depth (its solve, or its rendering from the layers).
    pub seconds: f64,
}

/// One object of the scene.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectRecord {
    /// What it is.
    pub name: String,
    /// Its true depth, metres.
    pub depth_m: f64,
    /// Pixels it covers in the reference view.
    pub pixels: usize,
    /// The focus measure at each sweep depth: the gradient energy of the refocused image in the
    /// object's bounding box grown by n/16 pixels.
    pub focus_curve: Vec<f64>,
    /// The mean of the refocused image over the object's pixels at each sweep depth.
    pub support_mean_curve: Vec<f64>,
    /// The sweep depth where the focus curve peaks, metres.
    pub focus_peak_m: f64,
    /// The peak of the focus curve over its largest value more than one sweep step (0.25 D)
    /// from the peak: how much sharper the object is in focus than blurred.
    pub focus_contrast: f64,
    /// The sweep depth nearest the true depth (in dioptres), metres.
    pub nearest_sweep_depth_m: f64,
    /// PSNR of the refocused image at `nearest_sweep_depth_m` against the truth, in the object's
    /// grown bounding box, dB.
    pub psnr_refocused_db: f64,
    /// PSNR of the all-in-focus image in the same box, dB.
    pub psnr_all_in_focus_db: f64,
    /// Fraction of its pixels the depth map puts at `nearest_sweep_depth_m`.
    pub depth_map_exact: f64,
    /// Fraction within one sweep step of it.
    pub depth_map_within_one_step: f64,
}

/// A solve's settings.
#[derive(Debug, Clone, Serialize)]
pub struct SolverRecord {
    /// The method (the CLI's spelling: `pdhg`; PDHG with isotropic TV).
    pub solver: String,
    /// The prior (the CLI's spelling: `tv-nonneg`, isotropic TV and `h >= 0`).
    pub prior: String,
    /// Its weight lambda.
    pub weight: f64,
    /// Iteration cap.
    pub max_iter: usize,
    /// Relative-change tolerance (0: every iteration runs).
    pub tol: f64,
    /// Started from the previous depth's solution.
    pub warm_start: bool,
}

/// `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct DemoReport {
    /// [`DEMO_REPORT_SCHEMA`].
    pub schema: String,
    /// Tool, version, threads, command line and the job's seed.
    #[serde(flatten)]
    pub header: RunHeader,
    /// The job, every setting.
    pub job: DemoJob,
    /// Views (lenslets).
    pub views: usize,
    /// Measurements M.
    pub measurements: usize,
    /// Pixels per measurement `N / M`.
    pub compression: f64,
    /// How the focal stack was made ([`RefocusMethod::name`](super::RefocusMethod::name)).
    pub refocus_method: String,
    /// The per-depth solves (`None` for the layered method).
    pub refocus: Option<SolverRecord>,
    /// The layered solve (one layer per sweep depth): the all-in-focus image, the depth map and,
    /// with the layered method, the focal stack.
    pub all_in_focus: SolverRecord,
    /// Iterations the layered solve ran.
    pub layered_iterations: usize,
    /// The focus measure of `objects[].focus_curve`.
    pub focus_measure: String,
    /// The sweep.
    pub sweep: Vec<DepthRecord>,
    /// The scene's objects.
    pub objects: Vec<ObjectRecord>,
    /// The smallest value of the focal stack (the scene has no negative radiance; shifts and
    /// averages of non-negative layers, or non-negative per-depth solutions, have none either).
    pub stack_min: f64,
    /// The smallest value of the layered solution (PDHG applies `h >= 0` as its primal prox, so
    /// every iterate holds it exactly: 0 unless the scene is lit everywhere).
    pub layers_min: f64,
    /// The largest value of the focal stack where the scene is black at every sweep depth:
    /// inside the field of view and farther than the sweep's largest parallax from every
    /// object's bounding box (a ghost shows here).
    pub background_max: f64,
    /// PSNR of the all-in-focus image (the sum of the layers) against the reference view, inside
    /// the lenslets' field of view, dB.
    pub psnr_db: f64,
    /// `||h - h_true|| / ||h_true||` of the all-in-focus image, inside the field of view.
    pub relative_error: f64,
    /// PSNR of the adjoint approximation at 0.5 m (same region), dB.
    pub adjoint_psnr_db: f64,
    /// Total iterations of the warm-started per-depth sweep (0 for the layered method).
    pub iterations_warm: usize,
    /// Total iterations of the cold per-depth sweep (with `compare_cold`).
    pub iterations_cold: Option<usize>,
    /// Wall-clock seconds of the computation (simulation, solves, rendering, metrics; not the
    /// files).
    pub seconds: f64,
    /// The files [`write_demo`](super::write_demo) writes.
    pub files: Vec<String>,
}
