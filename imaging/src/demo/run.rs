//! [`run_demo`]: the main job's computation, from a [`DemoJob`] to a [`DemoRun`].

use std::time::Instant;

use clip_operators::ParameterError;
use clip_solvers::Monitor;

use super::report::{DemoReport, DepthRecord, ObjectRecord, SolverRecord, DEMO_REPORT_SCHEMA};
use super::{write, DemoJob, RefocusMethod};
use crate::clip_camera::ClipCamera;
use crate::focal_stack::{
    depth_map_accuracy, flatten_layers, grown_bounding_box, nearest_depth_index, FocalStack,
};
use crate::memory_budget::memory_shortfall;
use crate::metrics::{masked, psnr, relative_error};
use crate::noise::SensorNoise;
use crate::progress::{Progress, Stage};
use crate::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use crate::run_header::RunHeader;
use crate::scene::LayeredScene;
use crate::ImagingError;

/// The sweep, in dioptres `1/d` (the views' shears are linear in `1/d`): 0.25 to 2.25 in steps
/// of 0.25, i.e. 4 m to 0.44 m; the scene's objects sit at 0.5, 1 and 2 dioptres.
pub const SWEEP_DIOPTRES: [f64; 9] = [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25];

/// Names of the scene's objects, far to near (as [`LayeredScene::three_objects`]).
pub const OBJECT_NAMES: [&str; 3] = ["letter T", "square", "disc"];

/// The refocus depth of the adjoint approximation's image (the near object's).
const ADJOINT_DEPTH_M: f64 = 0.5;

/// Smallest image side of the demo scene.
pub const MIN_DEMO_SIZE: usize = 16;

/// Bytes of memory per image pixel the demo is taken to need (an estimate from what it holds:
/// the focal stack, 9 images, 9 more with `compare_cold`; the layered unknowns and PDHG's
/// vectors over 9 layers; the scene's layers and light field; the lenslet tables). It is only
/// the threshold of the up-front refusal.
const DEMO_BYTES_PER_PIXEL: u64 = 2048;

/// Everything the main job computed: the report and the arrays [`write_demo`](super::write_demo)
/// writes.
#[derive(Debug, Clone)]
pub struct DemoRun {
    /// The scene's reference view, `[n, n]` row-major.
    pub truth: Vec<f64>,
    /// The measurements, `[views, bins]`.
    pub measurements: Vec<f64>,
    /// The focal stack over [`SWEEP_DIOPTRES`].
    pub stack: FocalStack<f64>,
    /// The all-in-focus image (the sum of the layers), `[n, n]`.
    pub all_in_focus: Vec<f64>,
    /// Per pixel, the sweep index of the layer holding most of it.
    pub depth_index: Vec<usize>,
    /// The adjoint approximation at 0.5 m, `[n, n]`.
    pub adjoint: Vec<f64>,
    /// `report.json`.
    pub report: DemoReport,
}

/// The memory the demo needs at side `n`, bytes; `None` when it does not fit in a `u64`.
pub fn demo_memory_bytes(n: usize) -> Option<u64> {
    (n as u64)
        .checked_mul(n as u64)?
        .checked_mul(DEMO_BYTES_PER_PIXEL)
}

/// Refuses settings that cannot run, naming the setting, before anything is computed.
fn check_job(job: &DemoJob) -> Result<(), ImagingError> {
    let n = job.size;
    if n < MIN_DEMO_SIZE {
        return Err(ImagingError::invalid(
            "size",
            n,
            format!("the demo scene needs at least {MIN_DEMO_SIZE} pixels"),
        ));
    }
    if let Some(why) = memory_shortfall(demo_memory_bytes(n)) {
        return Err(ImagingError::invalid("size", n, format!("the demo {why}")));
    }
    if job.compare_cold && job.refocus != RefocusMethod::PerDepth {
        return Err(ImagingError::invalid(
            "compare_cold",
            true,
            "measures the per-depth sweep's warm starts; choose the per-depth refocus method",
        ));
    }
    ParameterError::positive("layer_weight", job.layer_weight)?;
    ParameterError::positive("weight", job.weight)?;
    ParameterError::positive("photons", job.photons)?;
    ParameterError::non_negative("layer_tol", job.layer_tol)?;
    ParameterError::non_negative("tol", job.tol)?;
    ParameterError::non_negative("read_noise", job.read_noise)?;
    if job.layer_iters == 0 || job.iters == 0 {
        return Err(ImagingError::invalid(
            "iterations",
            0,
            "every solve needs at least one iteration",
        ));
    }
    Ok(())
}

/// The sweep's largest parallax between two of its depths, pixels (the widest defocus blur).
fn largest_parallax(camera: &ClipCamera<f64>, depths: &[f64]) -> Result<f64, ImagingError> {
    let (near, far) = (depths[depths.len() - 1], depths[0]);
    let mut widest = 0.0f64;
    for k in 0..camera.geometry.views() {
        let (a, b) = (
            camera.geometry.shear(k, near)?,
            camera.geometry.shear(k, far)?,
        );
        widest = widest.max((a[0] - b[0]).hypot(a[1] - b[1]));
    }
    Ok(widest)
}

/// The peak of `curve` over its largest value more than `step` indices from the peak (infinite
/// when no such value is positive).
fn contrast(curve: &[f64], peak: usize, step: usize) -> f64 {
    let rest = curve
        .iter()
        .enumerate()
        .filter(|(i, _)| i.abs_diff(peak) > step)
        .map(|(_, &v)| v)
        .fold(0.0f64, f64::max);
    curve[peak] / rest
}

/// Runs the main job: simulates the camera's measurements of [`LayeredScene::three_objects`],
/// solves the layered reconstruction (non-negative TV layers at the sweep depths, PDHG), makes
/// the focal stack by `job.refocus`, finds each object's depth from its focus curve (gradient
/// energy in its grown bounding box), and measures everything [`DemoReport`] holds. Nothing is
/// written.
///
/// # Errors
/// A setting out of range (before anything is computed), a size whose memory cannot be had, or
/// a solver failure.
pub fn run_demo(job: &DemoJob, progress: &mut dyn Progress) -> Result<DemoRun, ImagingError> {
    let start = Instant::now();
    check_job(job)?;
    let n = job.size;
    progress.update(Stage::Simulate, 0, 1);
    let noise = SensorNoise::new(job.photons, job.read_noise)?;
    let scene = LayeredScene::three_objects(n)?;
    let camera = ClipCamera::<f64>::demo_lenslets(n)?;
    let f = camera.simulate(&scene, &noise, job.seed)?;
    let truth = scene.reference_image();
    let fov = camera.field_of_view_mask();
    progress.update(Stage::Simulate, 1, 1);

    // All in focus: the scene as fronto-parallel layers at the sweep depths, solved jointly
    // (f = sum_j F(d_j) h_j, non-negative TV within each layer); the sum of the layers is the
    // all-in-focus image, and the layer holding most of a pixel is its depth.
    let depths: Vec<f64> = SWEEP_DIOPTRES.iter().map(|d| 1.0 / d).collect();
    progress.update(Stage::LayeredSolve, 0, 1);
    let layered = Reconstructor::new(camera.layered_model(&depths)?, [depths.len(), n, n], None)?;
    let layer_params = ReconstructionParams {
        solver: SolverKind::Pdhg,
        prior: PriorKind::TvNonNegative,
        weight: job.layer_weight,
        max_iter: job.layer_iters,
        tol: job.layer_tol,
    };
    let solved = layered.solve(
        &f,
        &layer_params,
        None,
        &mut Monitor::new().objective_every(0),
    )?;
    let iterations = solved.summary.iterations;
    let layers = solved.image;
    let layers_min = layers.iter().copied().fold(f64::INFINITY, f64::min);
    let (fused, depth_index) = flatten_layers(&layers, n * n)?;
    progress.update(Stage::LayeredSolve, 1, 1);

    let per_depth = ReconstructionParams {
        solver: SolverKind::Pdhg,
        prior: PriorKind::TvNonNegative,
        weight: job.weight,
        max_iter: job.iters,
        tol: job.tol,
    };
    let total = depths.len() * if job.compare_cold { 2 } else { 1 };
    progress.update(Stage::Refocus, 0, total);
    let (stack, cold) = match job.refocus {
        RefocusMethod::Layered => {
            let stack = camera.refocus_layers(&layers, &depths, &depths)?;
            progress.update(Stage::Refocus, total, total);
            (stack, None)
        }
        RefocusMethod::PerDepth => {
            let stack = camera.focal_stack(&f, &depths, &per_depth, true, |i| {
                progress.update(Stage::Refocus, i + 1, total)
            })?;
            let cold = if job.compare_cold {
                Some(camera.focal_stack(&f, &depths, &per_depth, false, |i| {
                    progress.update(Stage::Refocus, depths.len() + i + 1, total)
                })?)
            } else {
                None
            };
            (stack, cold)
        }
    };

    progress.update(Stage::Adjoint, 0, 1);
    let adjoint =
        Reconstructor::new(camera.model(ADJOINT_DEPTH_M)?, [n, n], None)?.adjoint_estimate(&f);
    progress.update(Stage::Adjoint, 1, 1);

    let region_psnr = |x: &[f64], mask: &[bool]| psnr(&masked(x, mask), &masked(&truth, mask), 1.0);
    let masks = scene.visible_masks();
    let margin = (n / 16).max(1);
    let objects = scene
        .layers()
        .iter()
        .zip(&masks)
        .zip(OBJECT_NAMES)
        .map(
            |((layer, mask), name)| -> Result<ObjectRecord, ImagingError> {
                let window = grown_bounding_box(mask, [n, n], margin);
                let curve = stack.gradient_energy_curve([n, n], &window)?;
                let peak = (0..curve.len())
                    .max_by(|&a, &b| curve[a].total_cmp(&curve[b]))
                    .unwrap_or(0);
                let near = nearest_depth_index(&depths, layer.depth)?;
                Ok(ObjectRecord {
                    name: name.to_string(),
                    depth_m: layer.depth,
                    pixels: mask.iter().filter(|&&m| m).count(),
                    focus_contrast: contrast(&curve, peak, 1),
                    focus_curve: curve,
                    support_mean_curve: stack.support_mean_curve(mask),
                    focus_peak_m: depths[peak],
                    nearest_sweep_depth_m: depths[near],
                    psnr_refocused_db: region_psnr(&stack.images[near], &window),
                    psnr_all_in_focus_db: region_psnr(&fused, &window),
                    depth_map_exact: depth_map_accuracy(&depth_index, mask, near, 0),
                    depth_map_within_one_step: depth_map_accuracy(&depth_index, mask, near, 1),
                })
            },
        )
        .collect::<Result<Vec<_>, _>>()?;

    // Where the scene is black at every depth: in the field of view, beyond the widest blur of
    // every object's box.
    let reach = largest_parallax(&camera, &depths)?.ceil() as usize + margin;
    let near_objects: Vec<Vec<bool>> = masks
        .iter()
        .map(|m| grown_bounding_box(m, [n, n], reach))
        .collect();
    let background: Vec<bool> = (0..n * n)
        .map(|p| fov[p] && near_objects.iter().all(|m| !m[p]))
        .collect();
    let background_max = stack
        .images
        .iter()
        .flat_map(|im| im.iter().zip(&background).filter(|(_, &b)| b))
        .map(|(&v, _)| v)
        .fold(0.0f64, f64::max);
    let stack_min = stack
        .images
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);

    let sweep = (0..depths.len())
        .map(|i| DepthRecord {
            depth_m: depths[i],
            dioptres: SWEEP_DIOPTRES[i],
            iterations: stack.iterations[i],
            iterations_cold: cold.as_ref().map(|c| c.iterations[i]),
            seconds: stack.seconds[i],
        })
        .collect();
    let record = |weight, max_iter, tol, warm_start| SolverRecord {
        solver: SolverKind::Pdhg.name().into(),
        prior: PriorKind::TvNonNegative.name().into(),
        weight,
        max_iter,
        tol,
        warm_start,
    };
    let views = camera.views.len();
    let report = DemoReport {
        schema: DEMO_REPORT_SCHEMA.into(),
        header: RunHeader::new("clip demo").with_seed(job.seed),
        job: job.clone(),
        views,
        measurements: f.len(),
        compression: (n * n) as f64 / f.len() as f64,
        refocus_method: job.refocus.name().into(),
        refocus: (job.refocus == RefocusMethod::PerDepth)
            .then(|| record(job.weight, job.iters, job.tol, true)),
        all_in_focus: record(job.layer_weight, job.layer_iters, job.layer_tol, false),
        layered_iterations: iterations,
        focus_measure: "gradient energy of h(d) in the object's bounding box grown by n/16 pixels"
            .into(),
        sweep,
        objects,
        stack_min,
        layers_min,
        background_max,
        psnr_db: region_psnr(&fused, &fov),
        relative_error: relative_error(&masked(&fused, &fov), &masked(&truth, &fov)),
        adjoint_psnr_db: region_psnr(&adjoint, &fov),
        iterations_warm: stack.iterations.iter().sum(),
        iterations_cold: cold.as_ref().map(|c| c.iterations.iter().sum()),
        seconds: start.elapsed().as_secs_f64(),
        files: write::file_names(&depths),
    };
    Ok(DemoRun {
        truth,
        measurements: f,
        stack,
        all_in_focus: fused,
        depth_index,
        adjoint,
        report,
    })
}
