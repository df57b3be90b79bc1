//! `clip tof`: simulate a ToF-CLIP snapshot of a built-in scene (`simulate`), and reconstruct
//! a snapshot into refocused bins, all-in-focus, range and depth images and a point cloud
//! (`reconstruct`), each into a folder that appears whole or not at all.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use serde::Serialize;

use crate::cli_values::{at_least_one, non_negative, positive, seed, variant};
use crate::progress;
use clip::imaging::io::OutputFolder;
use clip::imaging::lift::Precision;
use clip::imaging::noise::SensorNoise;
use clip::imaging::reconstruction::{check_method, PriorKind, ReconstructionParams, SolverKind};
use clip::imaging::run_header::RunHeader;
use clip::imaging::tof_clip::{
    hidden_returns, reconstruct_light_field, run_light_field_study, write_light_field_study,
    HiddenReturns, LightFieldModel, LightFieldParams, LightFieldStudy, HIDDEN_RETURN_FILES,
};
use clip::imaging::tof_clip::{
    read_snapshot, reconstruct_tof, simulate_snapshot, write_reconstruction, write_snapshot,
    DepthSweep, Gate, Rendering, SnapshotSidecar, TofClipCamera, TofMethod, TofReconstruction,
    TofReconstructionParams, TofScene, TofTimings, RECONSTRUCTION_FILES,
};
use clip::operators::RealScalar;

/// `clip tof` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub(crate) enum TofCommand {
    /// Simulate a snapshot of a built-in scene (ray and pulse geometry, Poisson and read noise):
    /// writes snapshot.npy [views, n, bins] and snapshot.json (the camera) into --out.
    Simulate(TofSimulateArgs),
    /// Reconstruct a snapshot (snapshot.json beside it): refocused.npy, all-in-focus, range and
    /// depth as .npy and PNG, points.ply and report.json into --out.
    Reconstruct(TofReconstructArgs),
    /// The light field's error against compression: simulate built-in scenes at each --n,
    /// reconstruct every view's transient image and compare with the views' rendered truth;
    /// report.json, curve.csv and curve.png into --out.
    Lightfield(TofLightfieldArgs),
}

/// The light and noise of a simulated snapshot: flags of `tof simulate` and `tof lightfield`.
#[derive(Debug, Clone, Args)]
pub(crate) struct TofLightArgs {
    /// Photons a pixel collects from a unit-albedo patch facing it at 1 m.
    #[arg(long, default_value_t = 1000.0, value_parser = positive)]
    pub(crate) photons: f64,
    /// Read noise, photons (standard deviation).
    #[arg(long, default_value_t = 0.5, value_parser = non_negative)]
    pub(crate) read_noise: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 1, value_parser = seed)]
    pub(crate) seed: u64,
}

/// The options of `clip tof lightfield`.
#[derive(Debug, Clone, Args)]
pub(crate) struct TofLightfieldArgs {
    /// The built-in scenes, comma-separated.
    #[arg(long, default_value = "boxes", value_delimiter = ',', value_parser = variant::<TofScene>())]
    pub(crate) scene: Vec<TofScene>,
    /// Image sides, comma-separated: the compression (light-field samples per measurement) is
    /// n (the prototype: 125).
    #[arg(long, default_value = "125", value_delimiter = ',', value_parser = at_least_one)]
    pub(crate) n: Vec<usize>,
    /// The light-field model.
    #[arg(long, default_value_t = LightFieldModel::Occlusion, value_parser = variant::<LightFieldModel>())]
    pub(crate) model: LightFieldModel,
    /// The first pass: iterative (PDHG, non-negative TV), red (BM3D) or adjoint.
    #[arg(long, default_value_t = TofMethod::Iterative, value_parser = variant::<TofMethod>())]
    pub(crate) method: TofMethod,
    /// Iterations of each solve, per group of bins.
    #[arg(long, default_value_t = LightFieldParams::default().solve.max_iter, value_parser = at_least_one)]
    pub(crate) iters: usize,
    /// Light and noise.
    #[command(flatten)]
    pub(crate) light: TofLightArgs,
    /// Output folder.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// No progress display.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// The header of `clip tof lightfield`'s report.json.
#[derive(Debug, Clone, Serialize)]
struct LightfieldHeader {
    #[serde(flatten)]
    header: RunHeader,
    photons_at_1m: f64,
    read_noise: f64,
}

/// Runs `clip tof lightfield`; returns the rows as a Markdown table and the folder written.
pub(crate) fn run_tof_lightfield(args: &TofLightfieldArgs) -> Result<String> {
    let mut params = LightFieldParams {
        model: args.model,
        ..LightFieldParams::default()
    };
    params.first_pass.method = args.method;
    params.first_pass.solve.max_iter = args.iters;
    params.solve.max_iter = args.iters;
    let study = LightFieldStudy {
        scenes: args.scene.clone(),
        sides: args.n.clone(),
        rendering: Rendering {
            photons_at_1m: args.light.photons,
            ..Rendering::default()
        },
        read_noise: args.light.read_noise,
        seed: args.light.seed,
        params,
    };
    let out = OutputFolder::new(&args.out)?;
    let spinner = progress::spinner(args.quiet, "simulating and reconstructing".into());
    let report = run_light_field_study(&study, &mut |row| {
        spinner.set_message(row.to_string());
    });
    spinner.finish_and_clear();
    let report = report?;
    let header = LightfieldHeader {
        header: RunHeader::new("clip tof lightfield").with_seed(args.light.seed),
        photons_at_1m: args.light.photons,
        read_noise: args.light.read_noise,
    };
    write_light_field_study(&report, &header, &out)?;
    let dir = out
        .commit()
        .with_context(|| format!("writing {}", args.out.display()))?;
    let mut table = format!(
        "| scene | compression | {} | first pass | adjoint | seconds |\n|---|---:|---:|---:|---:|---:|\n",
        report.model
    );
    for r in &report.rows {
        table.push_str(&format!(
            "| {} | {:.0}x | {:.3} | {:.3} | {:.3} | {:.2} |\n",
            r.scene,
            r.compression,
            r.light_field_relative_error,
            r.refocused_relative_error,
            r.adjoint_relative_error,
            r.seconds
        ));
    }
    table.push_str(&format!(
        "wrote report.json, curve.csv and curve.png into {}",
        dir.display()
    ));
    Ok(table)
}

/// The options of `clip tof simulate`.
#[derive(Debug, Clone, Args)]
pub(crate) struct TofSimulateArgs {
    /// The built-in scene.
    #[arg(long, default_value_t = TofScene::Boxes, value_parser = variant::<TofScene>())]
    pub(crate) scene: TofScene,
    /// Image side of each view and slit pixels per lenslet (the prototype: 125).
    #[arg(long, default_value_t = 125, value_parser = at_least_one)]
    pub(crate) n: usize,
    /// Time bins (the prototype's streak camera: 1016).
    #[arg(long, default_value_t = 1016, value_parser = at_least_one)]
    pub(crate) bins: usize,
    /// Sub-rays per pixel along each axis.
    #[arg(long, default_value_t = 3, value_parser = at_least_one)]
    pub(crate) supersample: usize,
    /// Light and noise.
    #[command(flatten)]
    pub(crate) light: TofLightArgs,
    /// Output folder.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// No progress display.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// The options of `clip tof reconstruct`.
#[derive(Debug, Clone, Args)]
pub(crate) struct TofReconstructArgs {
    /// The snapshot (.npy, with NAME.json beside it), or the folder `clip tof simulate` wrote.
    #[arg(long)]
    pub(crate) input: PathBuf,
    /// Output folder.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Iterative (--solver, --prior), red (BM3D, the paper's method) or the adjoint fast path.
    #[arg(long, default_value_t = TofMethod::Iterative, value_parser = variant::<TofMethod>())]
    pub(crate) method: TofMethod,
    /// The solver.
    #[arg(long, default_value_t = SolverKind::Pdhg, value_parser = variant::<SolverKind>())]
    pub(crate) solver: SolverKind,
    /// The prior (a cube takes tv-nonneg, tv or l1-nonneg).
    #[arg(long, default_value_t = PriorKind::TvNonNegative, value_parser = variant::<PriorKind>())]
    pub(crate) prior: PriorKind,
    /// Prior weight, relative to the adjoint estimate's brightest pixel.
    #[arg(long, default_value_t = 0.3, value_parser = positive)]
    pub(crate) weight: f64,
    /// Iterations per group of bins.
    #[arg(long, default_value_t = 40, value_parser = at_least_one)]
    pub(crate) iters: usize,
    /// Precision of the solve (the occlusion model always solves in f64).
    #[arg(long, default_value_t = Precision::F32, value_parser = variant::<Precision>())]
    pub(crate) precision: Precision,
    /// occlusion (default): after the first pass, the layers are solved again with each view's
    /// visibility, so surfaces the reference view cannot see (behind a nearer one) come back:
    /// range_behind.npy/png and their points in points.ply; refocused: the first pass alone
    /// (faster). The adjoint method is always the first pass alone.
    #[arg(long, default_value_t = LightFieldModel::Occlusion, value_parser = variant::<LightFieldModel>())]
    pub(crate) model: LightFieldModel,
    /// No progress display.
    #[arg(long)]
    pub(crate) quiet: bool,
}

impl TofReconstructArgs {
    /// Why these flags do not go together, if they do not: a solver and prior the cube's
    /// iterative solve does not take ([`check_method`]).
    pub(crate) fn usage_error(&self) -> Option<String> {
        if self.method != TofMethod::Iterative {
            return None;
        }
        check_method(self.solver, self.prior, true).err().map(|e| {
            format!(
                "--solver {} --prior {}: {}",
                self.solver, self.prior, e.reason
            )
        })
    }
}

/// `report.json` of `clip tof reconstruct`.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct TofReport {
    #[serde(flatten)]
    header: RunHeader,
    input: String,
    camera: TofClipCamera,
    method: &'static str,
    solver: &'static str,
    prior: &'static str,
    weight_relative: f64,
    iterations_per_group: usize,
    precision: &'static str,
    /// The decisions that model only what the snapshot needs, with their savings.
    decisions: Vec<String>,
    gate: Gate,
    window: [usize; 2],
    sweep: DepthSweep,
    iterations_total: usize,
    returns: usize,
    points: usize,
    timings: TofTimings,
    seconds_total: f64,
    /// `occlusion` (the layers solved again with each view's visibility) or `refocused`.
    model: String,
    /// Points behind the first returns (in points.ply after the first returns).
    hidden_returns: Option<usize>,
    files: Vec<&'static str>,
}

/// What `clip tof reconstruct` prints.
pub(crate) struct TofSummary {
    pub(crate) report: TofReport,
    pub(crate) out: PathBuf,
}

impl std::fmt::Display for TofSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.report;
        writeln!(
            f,
            "{} of {} bins solved at {} depths in {:.3} s ({} iterations), {} returns{}",
            r.gate.bins.len(),
            r.gate.total_bins,
            r.sweep.depths.len(),
            r.seconds_total,
            r.iterations_total,
            r.returns,
            r.hidden_returns
                .map(|h| format!(" and {h} behind them"))
                .unwrap_or_default()
        )?;
        write!(
            f,
            "wrote {} files into {}",
            r.files.len(),
            self.out.display()
        )
    }
}

/// Runs `clip tof simulate`; returns a one-line summary.
pub(crate) fn run_tof_simulate(args: &TofSimulateArgs) -> Result<String> {
    let mut camera = TofClipCamera::prototype(args.n)?;
    camera.time.bins = args.bins;
    let scene = args.scene;
    let setup = scene.build(&camera)?;
    let rendering = Rendering {
        photons_at_1m: args.light.photons,
        supersample: args.supersample,
    };
    let spinner = progress::spinner(args.quiet, format!("tracing the {} scene", scene.name()));
    let clean = simulate_snapshot(&setup.camera, &setup.scene, &rendering);
    spinner.finish_and_clear();
    let mut snapshot = clean?;
    SensorNoise::new(1.0, args.light.read_noise)?.apply(&mut snapshot, args.light.seed);
    let sidecar = SnapshotSidecar::simulated(
        &setup.camera,
        scene.name(),
        &rendering,
        args.light.read_noise,
        args.light.seed,
    );
    let dir = write_snapshot(&args.out, &snapshot, &sidecar, |_| Ok(()))
        .with_context(|| format!("writing {}", args.out.display()))?;
    let photons: f64 = snapshot.iter().sum();
    Ok(format!(
        "{} scene: {} views x {} pixels x {} bins ({:.3e} photons, ranges {:.2}-{:.2} m) written to {}",
        scene.name(),
        setup.camera.views(),
        setup.camera.n,
        setup.camera.time.bins,
        photons,
        setup.camera.time.range_of_bin(0),
        setup.camera.time.range_of_bin(setup.camera.time.bins - 1),
        dir.display()
    ))
}

/// Runs `clip tof reconstruct`.
pub(crate) fn run_tof_reconstruct(args: &TofReconstructArgs) -> Result<TofSummary> {
    let (snapshot, sidecar) =
        read_snapshot(&args.input).with_context(|| format!("reading {}", args.input.display()))?;
    let camera = sidecar.camera;
    let (solver, prior) = (args.solver, args.prior);
    let params = TofReconstructionParams {
        method: args.method,
        solve: ReconstructionParams {
            solver,
            prior,
            weight: args.weight,
            max_iter: args.iters,
            tol: TofReconstructionParams::default().solve.tol,
        },
        ..TofReconstructionParams::default()
    };
    if args.model == LightFieldModel::Occlusion && args.method != TofMethod::Adjoint {
        let lf_params = LightFieldParams {
            first_pass: params,
            model: LightFieldModel::Occlusion,
            solve: params.solve,
            ..LightFieldParams::default()
        };
        let spinner = progress::spinner(args.quiet, "reconstructing".into());
        let clock = std::time::Instant::now();
        let result = reconstruct_light_field(&snapshot, &camera, &lf_params).and_then(|lf| {
            let hidden = hidden_returns(&lf, &camera, &lf_params)?;
            Ok((lf, hidden))
        });
        let seconds = clock.elapsed().as_secs_f64();
        spinner.finish_and_clear();
        let (lf, hidden) =
            result.with_context(|| format!("reconstructing {}", args.input.display()))?;
        let mut rec = lf.first_pass;
        rec.cube = lf.layers;
        rec.iterations += lf.iterations;
        return finish((rec, seconds), Some(&hidden), &camera, &params, args);
    }
    if args.precision == Precision::F64 {
        finish(
            reconstruct_timed::<f64>(&snapshot, &camera, &params, args)?,
            None,
            &camera,
            &params,
            args,
        )
    } else {
        finish(
            reconstruct_timed::<f32>(&snapshot, &camera, &params, args)?,
            None,
            &camera,
            &params,
            args,
        )
    }
}

/// The reconstruction and its wall-clock seconds, behind a spinner.
fn reconstruct_timed<T: RealScalar>(
    snapshot: &[f64],
    camera: &TofClipCamera,
    params: &TofReconstructionParams,
    args: &TofReconstructArgs,
) -> Result<(TofReconstruction<T>, f64)> {
    let spinner = progress::spinner(args.quiet, "reconstructing".into());
    let clock = std::time::Instant::now();
    let rec = reconstruct_tof::<T>(snapshot, camera, params);
    let seconds = clock.elapsed().as_secs_f64();
    spinner.finish_and_clear();
    let rec = rec.with_context(|| format!("reconstructing {}", args.input.display()))?;
    Ok((rec, seconds))
}

/// The report of `rec`, and its files written into `--out`.
fn finish<T: RealScalar>(
    (rec, seconds): (TofReconstruction<T>, f64),
    hidden: Option<&HiddenReturns>,
    camera: &TofClipCamera,
    params: &TofReconstructionParams,
    args: &TofReconstructArgs,
) -> Result<TofSummary> {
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
    let report = TofReport {
        header: RunHeader::new("clip tof reconstruct"),
        input: args.input.display().to_string(),
        camera: camera.clone(),
        method: params.method.name(),
        solver: params.solve.solver.name(),
        prior: params.solve.prior.name(),
        weight_relative: params.solve.weight,
        iterations_per_group: params.solve.max_iter,
        precision: if hidden.is_some() {
            Precision::F64.name()
        } else {
            args.precision.name()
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
    };
    let spinner = progress::spinner(args.quiet, "writing".into());
    let written = write_reconstruction(&rec, camera, &args.out, &report, hidden);
    spinner.finish_and_clear();
    let dir = written.with_context(|| format!("writing {}", args.out.display()))?;
    Ok(TofSummary { report, out: dir })
}
