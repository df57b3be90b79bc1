//! `clip demo`: the end-to-end CLIP job on the built-in scene. Simulate the 7-lenslet camera
//! looking at three texture-less objects at 0.5, 1 and 2 m (photon and read noise), reconstruct
//! refocused images over a depth sweep (warm-started), measure each object's focus curve, solve
//! the layered all-in-focus image and its depth map, and write PNGs, `.npy` arrays and a JSON
//! report into a folder that appears whole or not at all.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use clip_imaging::clip_camera::ClipCamera;
use clip_imaging::focal_stack::{
    depth_map_accuracy, flatten_layers, nearest_depth_index, FocalStack,
};
use clip_imaging::io::{write_npy, write_png, ArrayData, ElementType, OutputFolder};
use clip_imaging::memory_budget::memory_shortfall;
use clip_imaging::metrics::{masked, psnr, relative_error};
use clip_imaging::noise::SensorNoise;
use clip_imaging::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use clip_imaging::scene::LayeredScene;
use serde::Serialize;

use crate::cli_values::{at_least_one, non_negative, positive, seed, show};

/// Options of `clip demo`. Every value is checked while the flags are parsed, before anything
/// is computed or written.
#[derive(Debug, Clone, Args)]
pub(crate) struct DemoArgs {
    /// Output folder (created if missing; appears only when the whole demo succeeded).
    #[arg(long, default_value = "clip-demo")]
    pub(crate) out: PathBuf,
    /// Image size n (n x n reference image, n detector bins per lenslet), at least 16.
    #[arg(long, default_value_t = 128, allow_negative_numbers = true, value_parser = at_least_one)]
    pub(crate) size: usize,
    /// TV weight lambda of the refocused images (strong enough that a defocused object's ghosts
    /// fade instead of streaking across the image).
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true, value_parser = positive)]
    pub(crate) weight: f64,
    /// Iteration cap per depth.
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true, value_parser = at_least_one)]
    pub(crate) iters: usize,
    /// Relative-change tolerance per depth (primal and dual; 0 runs every iteration).
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true, value_parser = non_negative)]
    pub(crate) tol: f64,
    /// Photons per unit radiance (brightness; noise falls as its square root).
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true, value_parser = positive)]
    pub(crate) photons: f64,
    /// Read noise, photons.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true, value_parser = non_negative)]
    pub(crate) read_noise: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 7, allow_negative_numbers = true, value_parser = seed)]
    pub(crate) seed: u64,
    /// TV weight of the layered all-in-focus solve.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true, value_parser = positive)]
    pub(crate) layer_weight: f64,
    /// Iterations of the layered all-in-focus solve.
    #[arg(long, default_value_t = 300, allow_negative_numbers = true, value_parser = at_least_one)]
    pub(crate) layer_iters: usize,
    /// Also run the sweep from cold starts, to measure what warm starts save.
    #[arg(long)]
    pub(crate) compare_cold: bool,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// The sweep, in dioptres `1/d` (the views' shears are linear in `1/d`): 0.25 to 2.25 in steps
/// of 0.25, i.e. 4 m to 0.44 m; the scene's objects sit at 0.5, 1 and 2 dioptres.
const SWEEP_DIOPTRES: [f64; 9] = [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25];

/// The refocus depth of the adjoint approximation's image (the near object's).
const ADJOINT_DEPTH_M: f64 = 0.5;

/// Names of the scene's objects, far to near (as [`LayeredScene::three_objects`]).
const OBJECT_NAMES: [&str; 3] = ["letter T", "square", "disc"];

/// Smallest image side of the demo scene.
const MIN_SIZE: usize = 16;

/// Bytes of memory per image pixel the demo is taken to need (an estimate from what it holds:
/// the focal stack, 9 images, 9 more with `--compare-cold`; the layered unknowns and PDHG's
/// vectors over 9 layers; the scene's layers and light field; the lenslet tables). It is only
/// the threshold of the up-front refusal: at n = 128 the whole process peaks at 45 MB resident,
/// binary and fixed costs included.
const DEMO_BYTES_PER_PIXEL: u64 = 2048;

/// One depth of the sweep in the report.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct DepthRecord {
    /// Depth, metres.
    pub(crate) depth_m: f64,
    /// `1 / depth`.
    pub(crate) dioptres: f64,
    /// Iterations of the warm-started solve.
    pub(crate) iterations: usize,
    /// Iterations of the cold solve (with `--compare-cold`).
    pub(crate) iterations_cold: Option<usize>,
    /// Seconds of the warm-started solve.
    pub(crate) seconds: f64,
}

/// One object of the scene in the report.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct ObjectRecord {
    /// What it is.
    pub(crate) name: String,
    /// Its true depth, metres.
    pub(crate) depth_m: f64,
    /// Pixels it covers in the reference view.
    pub(crate) pixels: usize,
    /// The focus measure at each sweep depth: the mean of `h(d)` over the object's pixels.
    pub(crate) focus_curve: Vec<f64>,
    /// The sweep depth where the focus curve peaks, metres.
    pub(crate) focus_peak_m: f64,
    /// The sweep depth nearest the true depth (in dioptres), metres.
    pub(crate) nearest_sweep_depth_m: f64,
    /// PSNR of the refocused image at `nearest_sweep_depth_m` against the truth, in the object's
    /// bounding box grown by n/16 pixels, dB.
    pub(crate) psnr_refocused_db: f64,
    /// PSNR of the all-in-focus image in the same box, dB.
    pub(crate) psnr_all_in_focus_db: f64,
    /// Fraction of its pixels the depth map puts at `nearest_sweep_depth_m`.
    pub(crate) depth_map_exact: f64,
    /// Fraction within one sweep step of it.
    pub(crate) depth_map_within_one_step: f64,
}

/// A solver's settings in the report.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct SolverRecord {
    /// The method.
    pub(crate) solver: String,
    /// The prior.
    pub(crate) prior: String,
    /// Its weight lambda.
    pub(crate) weight: f64,
    /// Iteration cap.
    pub(crate) max_iter: usize,
    /// Relative-change tolerance (0: every iteration runs).
    pub(crate) tol: f64,
    /// Started from the previous depth's solution.
    pub(crate) warm_start: bool,
}

/// `report.json`: what reproduces the run, and what it measured.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct DemoReport {
    /// `clip` and its version.
    pub(crate) tool: String,
    /// Worker threads (rayon).
    pub(crate) threads: usize,
    /// Noise seed.
    pub(crate) seed: u64,
    /// Photons per unit radiance.
    pub(crate) photons: f64,
    /// Read noise, photons.
    pub(crate) read_noise: f64,
    /// Image side n.
    pub(crate) size: usize,
    /// Views (lenslets).
    pub(crate) views: usize,
    /// Measurements M.
    pub(crate) measurements: usize,
    /// Pixels per measurement `N / M`.
    pub(crate) compression: f64,
    /// The refocusing solves.
    pub(crate) refocus: SolverRecord,
    /// The layered all-in-focus solve (one layer per sweep depth).
    pub(crate) all_in_focus: SolverRecord,
    /// The focus measure of `objects[].focus_curve`.
    pub(crate) focus_measure: String,
    /// The sweep.
    pub(crate) sweep: Vec<DepthRecord>,
    /// The scene's objects.
    pub(crate) objects: Vec<ObjectRecord>,
    /// PSNR of the all-in-focus image (the sum of the layered reconstruction) against the
    /// reference view, inside the lenslets' field of view, dB.
    pub(crate) psnr_db: f64,
    /// `||h - h_true|| / ||h_true||` of the all-in-focus image, inside the field of view.
    pub(crate) relative_error: f64,
    /// PSNR of the adjoint approximation at 0.5 m (same region), dB.
    pub(crate) adjoint_psnr_db: f64,
    /// Total iterations of the warm-started sweep.
    pub(crate) iterations_warm: usize,
    /// Total iterations of the cold sweep (with `--compare-cold`).
    pub(crate) iterations_cold: Option<usize>,
    /// Wall-clock seconds of the whole demo (simulation, sweep, fusion, files).
    pub(crate) seconds: f64,
    /// Files written.
    pub(crate) files: Vec<String>,
}

fn png(
    dir: &Path,
    name: &str,
    image: &[f64],
    shape: [usize; 2],
    files: &mut Vec<String>,
) -> Result<()> {
    let a = ArrayData::new(shape, image.to_vec(), ElementType::U8).context("image size")?;
    write_png(&dir.join(name), &a)?;
    files.push(name.to_string());
    Ok(())
}

fn npy(
    dir: &Path,
    name: &str,
    data: Vec<f64>,
    shape: Vec<usize>,
    files: &mut Vec<String>,
) -> Result<()> {
    let a = ArrayData::new(shape, data, ElementType::F64).context("array size")?;
    write_npy(&dir.join(name), &a)?;
    files.push(name.to_string());
    Ok(())
}

/// The memory the demo needs at side `n`, bytes; `None` when it does not fit in a `u64`.
pub(crate) fn demo_memory_bytes(n: usize) -> Option<u64> {
    (n as u64)
        .checked_mul(n as u64)?
        .checked_mul(DEMO_BYTES_PER_PIXEL)
}

/// Refuses a size whose memory cannot be had, naming what it needs.
fn check_size(n: usize) -> Result<()> {
    anyhow::ensure!(
        n >= MIN_SIZE,
        "--size {n}: the demo scene needs at least {MIN_SIZE} pixels"
    );
    if let Some(why) = memory_shortfall(demo_memory_bytes(n)) {
        anyhow::bail!("--size {n}: the demo {why}");
    }
    Ok(())
}

/// The bounding box of `mask` on an `n x n` image grown by `pad` pixels, as a mask.
fn padded_box(mask: &[bool], n: usize, pad: usize) -> Vec<bool> {
    let (mut r0, mut r1, mut c0, mut c1) = (n, 0, n, 0);
    for (p, _) in mask.iter().enumerate().filter(|(_, &m)| m) {
        let (i, j) = (p / n, p % n);
        r0 = r0.min(i);
        r1 = r1.max(i);
        c0 = c0.min(j);
        c1 = c1.max(j);
    }
    let (r0, c0) = (r0.saturating_sub(pad), c0.saturating_sub(pad));
    let (r1, c1) = ((r1 + pad).min(n - 1), (c1 + pad).min(n - 1));
    (0..n * n)
        .map(|p| (r0..=r1).contains(&(p / n)) && (c0..=c1).contains(&(p % n)))
        .collect()
}

/// Runs the demo into `args.out`; returns the report (also written as `report.json`).
pub(crate) fn run_demo(args: &DemoArgs) -> Result<DemoReport> {
    let start = Instant::now();
    let n = args.size;
    check_size(n)?;
    let noise = SensorNoise::new(args.photons, args.read_noise)?;
    let scene = LayeredScene::three_objects(n)?;
    let camera = ClipCamera::<f64>::demo_lenslets(n)?;
    let out = OutputFolder::new(&args.out)?;
    let f = camera.simulate(&scene, &noise, args.seed)?;
    let truth = scene.reference_image();
    let fov = camera.field_of_view_mask();
    let region_psnr = |x: &[f64], mask: &[bool]| psnr(&masked(x, mask), &masked(&truth, mask), 1.0);

    let depths: Vec<f64> = SWEEP_DIOPTRES.iter().map(|d| 1.0 / d).collect();
    let params = ReconstructionParams {
        solver: SolverKind::Pdhg,
        prior: PriorKind::Tv,
        weight: args.weight,
        max_iter: args.iters,
        tol: args.tol,
    };
    let bar = crate::progress::bar(
        args.quiet,
        depths.len() * if args.compare_cold { 2 } else { 1 } + 1,
        "solves",
    );
    let label = |what: &str, i: usize| format!("{what} {:.2} m", depths[i.min(depths.len() - 1)]);
    bar.set_message(label("refocusing", 0));
    let stack: FocalStack<f64> = camera.focal_stack(&f, &depths, &params, true, |i| {
        bar.inc(1);
        bar.set_message(label("refocusing", i + 1));
    })?;
    let cold = if args.compare_cold {
        bar.set_message(label("cold start", 0));
        Some(camera.focal_stack(&f, &depths, &params, false, |i| {
            bar.inc(1);
            bar.set_message(label("cold start", i + 1));
        })?)
    } else {
        None
    };

    // All in focus: the scene as fronto-parallel layers at the sweep depths, solved jointly
    // (f = sum_j F(d_j) h_j, TV within each layer); the sum of the layers is the all-in-focus
    // image, and the layer holding most of a pixel is its depth.
    bar.set_message(format!("all in focus, {} layers", depths.len()));
    let layered = Reconstructor::new(camera.layered_model(&depths)?, [depths.len(), n, n], None)?;
    let layer_params = ReconstructionParams {
        weight: args.layer_weight,
        max_iter: args.layer_iters,
        tol: 0.0,
        ..params
    };
    let layers = layered.solve(
        &f,
        &layer_params,
        None,
        &mut clip::solvers::Monitor::new().objective_every(0),
    )?;
    bar.inc(1);
    let (fused, depth_index) = flatten_layers(&layers.image, n * n)?;
    let adjoint =
        Reconstructor::new(camera.model(ADJOINT_DEPTH_M)?, [n, n], None)?.adjoint_estimate(&f);
    bar.finish_and_clear();

    let masks = scene.visible_masks();
    let objects = scene
        .layers()
        .iter()
        .zip(&masks)
        .zip(OBJECT_NAMES)
        .map(|((layer, mask), name)| -> Result<ObjectRecord> {
            let curve = stack.focus_curve(mask);
            let peak = (0..curve.len())
                .max_by(|&a, &b| curve[a].total_cmp(&curve[b]))
                .unwrap_or(0);
            let near = nearest_depth_index(&depths, layer.depth)?;
            let window = padded_box(mask, n, (n / 16).max(1));
            Ok(ObjectRecord {
                name: name.to_string(),
                depth_m: layer.depth,
                pixels: mask.iter().filter(|&&m| m).count(),
                focus_curve: curve,
                focus_peak_m: depths[peak],
                nearest_sweep_depth_m: depths[near],
                psnr_refocused_db: region_psnr(&stack.images[near], &window),
                psnr_all_in_focus_db: region_psnr(&fused, &window),
                depth_map_exact: depth_map_accuracy(&depth_index, mask, near, 0),
                depth_map_within_one_step: depth_map_accuracy(&depth_index, mask, near, 1),
            })
        })
        .collect::<Result<Vec<_>>>()?;

    let mut files = Vec::new();
    let dir = out.path();
    png(dir, "ground_truth.png", &truth, [n, n], &mut files)?;
    png(dir, "adjoint_near.png", &adjoint, [n, n], &mut files)?;
    png(dir, "all_in_focus.png", &fused, [n, n], &mut files)?;
    let dmax = (depths.len() - 1).max(1) as f64;
    let depth_shade: Vec<f64> = depth_index.iter().map(|&i| i as f64 / dmax).collect();
    png(dir, "depth_index.png", &depth_shade, [n, n], &mut files)?;
    let mut strip = vec![0.0; n * n * depths.len()];
    for (i, im) in stack.images.iter().enumerate() {
        png(
            dir,
            &format!("refocus_{i}_{:.2}m.png", depths[i]),
            im,
            [n, n],
            &mut files,
        )?;
        for r in 0..n {
            strip[r * n * depths.len() + i * n..r * n * depths.len() + (i + 1) * n]
                .copy_from_slice(&im[r * n..(r + 1) * n]);
        }
    }
    png(
        dir,
        "focal_stack.png",
        &strip,
        [n, n * depths.len()],
        &mut files,
    )?;
    let views = camera.views.len();
    npy(
        dir,
        "measurements.npy",
        f.clone(),
        vec![views, f.len() / views],
        &mut files,
    )?;
    npy(
        dir,
        "refocus_stack.npy",
        stack.images.concat(),
        vec![depths.len(), n, n],
        &mut files,
    )?;
    npy(
        dir,
        "all_in_focus.npy",
        fused.clone(),
        vec![n, n],
        &mut files,
    )?;
    let depth_map: Vec<f64> = depth_index.iter().map(|&i| depths[i]).collect();
    npy(dir, "depth_map_m.npy", depth_map, vec![n, n], &mut files)?;

    let sweep = (0..depths.len())
        .map(|i| DepthRecord {
            depth_m: depths[i],
            dioptres: SWEEP_DIOPTRES[i],
            iterations: stack.iterations[i],
            iterations_cold: cold.as_ref().map(|c| c.iterations[i]),
            seconds: stack.seconds[i],
        })
        .collect();
    let measurements = f.len();
    files.push("report.json".into());
    let solver = |weight, max_iter, tol, warm_start| SolverRecord {
        solver: "PDHG".into(),
        prior: "isotropic TV".into(),
        weight,
        max_iter,
        tol,
        warm_start,
    };
    let report = DemoReport {
        tool: format!("clip {}", env!("CARGO_PKG_VERSION")),
        threads: rayon::current_num_threads(),
        seed: args.seed,
        photons: args.photons,
        read_noise: args.read_noise,
        size: n,
        views,
        measurements,
        compression: (n * n) as f64 / measurements as f64,
        refocus: solver(args.weight, args.iters, args.tol, true),
        all_in_focus: solver(args.layer_weight, args.layer_iters, 0.0, false),
        focus_measure: "mean of h(d) over the object's pixels in the reference view".into(),
        sweep,
        objects,
        psnr_db: region_psnr(&fused, &fov),
        relative_error: relative_error(&masked(&fused, &fov), &masked(&truth, &fov)),
        adjoint_psnr_db: region_psnr(&adjoint, &fov),
        iterations_warm: stack.iterations.iter().sum(),
        iterations_cold: cold.as_ref().map(|c| c.iterations.iter().sum()),
        seconds: start.elapsed().as_secs_f64(),
        files,
    };
    let json = serde_json::to_string_pretty(&report)?;
    clip_imaging::io::write_atomically(&dir.join("report.json"), |w| {
        std::io::Write::write_all(w, json.as_bytes())
    })?;
    out.commit()?;
    Ok(report)
}

/// The one-line summary of a demo run.
pub(crate) fn summary(r: &DemoReport, out: &Path) -> String {
    let iterations = match r.iterations_cold {
        Some(c) => format!(
            "{} iterations warm-started ({c} from cold starts)",
            r.iterations_warm
        ),
        None => format!("{} iterations (warm-started)", r.iterations_warm),
    };
    let peaks: Vec<String> = r
        .objects
        .iter()
        .map(|o| {
            format!(
                "{} at {} m: in focus at {:.2} m",
                o.name,
                show(o.depth_m),
                o.focus_peak_m
            )
        })
        .collect();
    format!(
        "{}; all-in-focus PSNR {:.2} dB (relative error {:.4}), adjoint {:.2} dB, compression {:.1}x, {iterations} over {} depths, {:.1} s; wrote {}",
        peaks.join(", "),
        r.psnr_db,
        r.relative_error,
        r.adjoint_psnr_db,
        r.compression,
        r.sweep.len(),
        r.seconds,
        out.join("report.json").display()
    )
}
