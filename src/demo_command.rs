//! `clip demo`: the end-to-end CLIP job on the built-in scene. Simulate the 7-lenslet camera
//! looking at objects at two depths (photon and read noise), reconstruct refocused images over a
//! depth sweep (warm-started) and an all-in-focus image, and write PNGs and a JSON report.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use clip::imaging;
use imaging::clip_camera::ClipCamera;
use imaging::focal_stack::{flatten_layers, FocalStack};
use imaging::io::{write_png, ArrayData, ElementType};
use imaging::metrics::{masked, psnr, relative_error};
use imaging::noise::SensorNoise;
use imaging::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use imaging::scene::LayeredScene;
use serde::Serialize;

/// Options of `clip demo`.
#[derive(Debug, Clone, Args)]
pub(crate) struct DemoArgs {
    /// Output folder (created if missing).
    #[arg(long, default_value = "clip-demo")]
    pub(crate) out: PathBuf,
    /// Image size n (n x n reference image, n detector bins per lenslet).
    #[arg(long, default_value_t = 128)]
    pub(crate) size: usize,
    /// TV weight lambda of the refocused images.
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    pub(crate) weight: f64,
    /// Iteration cap per depth.
    #[arg(long, default_value_t = 1000)]
    pub(crate) iters: usize,
    /// Relative-change tolerance per depth (primal and dual).
    #[arg(long, default_value_t = 1e-3)]
    pub(crate) tol: f64,
    /// Photons per unit radiance (brightness; noise falls as its square root).
    #[arg(long, default_value_t = 50.0, allow_hyphen_values = true)]
    pub(crate) photons: f64,
    /// Read noise, photons.
    #[arg(long, default_value_t = 5.0)]
    pub(crate) read_noise: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 7)]
    pub(crate) seed: u64,
    /// TV weight of the layered all-in-focus solve.
    #[arg(long, default_value_t = 0.2, allow_hyphen_values = true)]
    pub(crate) layer_weight: f64,
    /// Iterations of the layered all-in-focus solve.
    #[arg(long, default_value_t = 300)]
    pub(crate) layer_iters: usize,
    /// Also run the sweep from cold starts, to measure what warm starts save.
    #[arg(long)]
    pub(crate) compare_cold: bool,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// One depth of the sweep in the report.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct DepthRecord {
    /// Depth, metres.
    pub(crate) depth_m: f64,
    /// Iterations of the warm-started solve.
    pub(crate) iterations: usize,
    /// Iterations of the cold solve (with `--compare-cold`).
    pub(crate) iterations_cold: Option<usize>,
    /// Seconds of the warm-started solve.
    pub(crate) seconds: f64,
    /// PSNR of `h(d)` against the truth inside the near objects (at the near depth they are in focus).
    pub(crate) psnr_near_objects_db: f64,
    /// PSNR of `h(d)` against the truth on the background.
    pub(crate) psnr_background_db: f64,
}

/// `report.json`.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct DemoReport {
    /// PSNR of the all-in-focus image (the sum of the layered reconstruction) against the
    /// reference view, inside the lenslets' field of view, dB.
    pub(crate) psnr_db: f64,
    /// `||h - h_true|| / ||h_true||` of the all-in-focus image, inside the field of view.
    pub(crate) relative_error: f64,
    /// PSNR of the adjoint approximation at the near depth (same region), dB.
    pub(crate) adjoint_psnr_db: f64,
    /// Wall-clock seconds of the whole demo (simulation, sweep, fusion, files).
    pub(crate) seconds: f64,
    /// Pixels per measurement `N / M`.
    pub(crate) compression: f64,
    /// Image side n.
    pub(crate) size: usize,
    /// Views (lenslets).
    pub(crate) views: usize,
    /// Measurements M.
    pub(crate) measurements: usize,
    /// The solver, prior and weight.
    pub(crate) method: String,
    /// True depths of the scene's layers, metres.
    pub(crate) scene_depths_m: Vec<f64>,
    /// The sweep.
    pub(crate) sweep: Vec<DepthRecord>,
    /// Total iterations warm / cold (cold only with `--compare-cold`).
    pub(crate) iterations_warm: usize,
    /// Total iterations of the cold sweep.
    pub(crate) iterations_cold: Option<usize>,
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

/// Runs the demo into `args.out`; returns the report (also written as `report.json`).
pub(crate) fn run_demo(args: &DemoArgs) -> Result<DemoReport> {
    let start = Instant::now();
    let n = args.size;
    anyhow::ensure!(
        n >= 16,
        "--size {n}: the demo scene needs at least 16 pixels"
    );
    anyhow::ensure!(args.iters >= 1, "--iters must be at least 1");
    anyhow::ensure!(args.layer_iters >= 1, "--layer-iters must be at least 1");
    for (name, v) in [
        ("--weight", args.weight),
        ("--layer-weight", args.layer_weight),
    ] {
        anyhow::ensure!(
            v.is_finite() && v > 0.0,
            "{name} {v}: the TV weight must be positive and finite"
        );
    }
    anyhow::ensure!(
        args.tol.is_finite() && args.tol >= 0.0,
        "--tol {}: must be non-negative",
        args.tol
    );
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let scene = LayeredScene::two_depths(n)?;
    let camera = ClipCamera::<f64>::demo_lenslets(n)?;
    let noise = SensorNoise::new(args.photons, args.read_noise)?;
    let f = camera.simulate(&scene, &noise, args.seed)?;
    let truth = scene.reference_image();
    let fov = camera.field_of_view_mask();
    let near: Vec<bool> = scene
        .nearest_alpha()
        .iter()
        .zip(&fov)
        .map(|(&a, &m)| m && a > 0.99)
        .collect();
    let back: Vec<bool> = scene
        .nearest_alpha()
        .iter()
        .zip(&fov)
        .map(|(&a, &m)| m && a < 0.01)
        .collect();
    let region_psnr = |x: &[f64], mask: &[bool]| psnr(&masked(x, mask), &masked(&truth, mask), 1.0);

    let depths = vec![5.0, 3.0, 2.0, 4.0 / 3.0, 1.0, 0.8, 2.0 / 3.0];
    let params = ReconstructionParams {
        solver: SolverKind::Pdhg,
        prior: PriorKind::Tv,
        weight: args.weight,
        max_iter: args.iters,
        tol: args.tol,
    };
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(depths.len() as u64 * if args.compare_cold { 2 } else { 1 } + 1)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>12} [{bar:30}] {pos}/{len} depths ({elapsed})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message("refocusing");
    let stack: FocalStack<f64> = camera.focal_stack(&f, &depths, &params, true, |_| bar.inc(1))?;
    let cold = if args.compare_cold {
        bar.set_message("cold starts");
        Some(camera.focal_stack(&f, &depths, &params, false, |_| bar.inc(1))?)
    } else {
        None
    };

    // All in focus: the scene as fronto-parallel layers at the sweep depths, solved jointly
    // (f = sum_j F(d_j) h_j, TV within each layer); the sum of the layers is the all-in-focus image.
    bar.set_message("all in focus");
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
    let adjoint = Reconstructor::new(camera.model(0.8)?, [n, n], None)?.adjoint_estimate(&f);

    bar.finish_and_clear();
    let mut files = Vec::new();
    let dir = &args.out;
    png(dir, "ground_truth.png", &truth, [n, n], &mut files)?;
    png(dir, "adjoint_near.png", &adjoint, [n, n], &mut files)?;
    png(dir, "all_in_focus.png", &fused, [n, n], &mut files)?;
    let dmax = (depths.len() - 1).max(1) as f64;
    let depth_map: Vec<f64> = depth_index.iter().map(|&i| 1.0 - i as f64 / dmax).collect();
    png(dir, "depth_index.png", &depth_map, [n, n], &mut files)?;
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

    let sweep = (0..depths.len())
        .map(|i| DepthRecord {
            depth_m: depths[i],
            iterations: stack.iterations[i],
            iterations_cold: cold.as_ref().map(|c| c.iterations[i]),
            seconds: stack.seconds[i],
            psnr_near_objects_db: region_psnr(&stack.images[i], &near),
            psnr_background_db: region_psnr(&stack.images[i], &back),
        })
        .collect();
    let measurements = f.len();
    files.push("report.json".into());
    let report = DemoReport {
        psnr_db: region_psnr(&fused, &fov),
        relative_error: relative_error(&masked(&fused, &fov), &masked(&truth, &fov)),
        adjoint_psnr_db: region_psnr(&adjoint, &fov),
        seconds: start.elapsed().as_secs_f64(),
        compression: (n * n) as f64 / measurements as f64,
        size: n,
        views: camera.views.len(),
        measurements,
        method: format!(
            "refocus: PDHG + isotropic TV, lambda {}, at most {} iterations, tol {:e}, warm-started across depths; all in focus: {} layers at the sweep depths, lambda {}, {} iterations",
            args.weight, args.iters, args.tol, depths.len(), args.layer_weight, args.layer_iters
        ),
        scene_depths_m: scene.layers().iter().map(|l| l.depth).collect(),
        sweep,
        iterations_warm: stack.iterations.iter().sum(),
        iterations_cold: cold.as_ref().map(|c| c.iterations.iter().sum()),
        files,
    };
    let json = serde_json::to_string_pretty(&report)?;
    imaging::io::write_atomically(&dir.join("report.json"), |w| {
        std::io::Write::write_all(w, json.as_bytes())
    })?;
    Ok(report)
}
