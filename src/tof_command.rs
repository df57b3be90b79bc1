//! `clip tof`: simulate a ToF-CLIP snapshot of a built-in scene (`simulate`), and reconstruct
//! a snapshot into refocused bins, all-in-focus, range and depth images and a point cloud
//! (`reconstruct`), each into a folder that appears whole or not at all.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};

use crate::cli_values::{at_least_one, non_negative, positive, seed, variant};
use crate::progress;
use clip::imaging::io::OutputFolder;
use clip::imaging::lift::Precision;
use clip::imaging::reconstruction::{check_method, PriorKind, ReconstructionParams, SolverKind};
use clip::imaging::tof_clip::{
    self, run_light_field_study, write_light_field_study, write_tof_reconstruct,
    write_tof_simulate, LightFieldModel, LightFieldParams, LightFieldStudy, Rendering, TofMethod,
    TofReconstructJob, TofReport, TofScene, TofSimulateJob,
};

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
    let mut bar = progress::StageBar::new(args.quiet, "scenes and sides");
    let report = run_light_field_study(&study, &mut bar);
    drop(bar);
    let report = report?;
    write_light_field_study(&report, &out)?;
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
    let job = TofSimulateJob {
        scene: args.scene,
        n: args.n,
        bins: args.bins,
        rendering: Rendering {
            photons_at_1m: args.light.photons,
            supersample: args.supersample,
        },
        read_noise: args.light.read_noise,
        seed: args.light.seed,
    };
    let mut bar = progress::StageBar::new(args.quiet, "steps");
    let run = tof_clip::run_tof_simulate(&job, &mut bar);
    drop(bar);
    let run = run?;
    let dir = write_tof_simulate(&run, &args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let camera = &run.sidecar.camera;
    Ok(format!(
        "{} scene: {} views x {} pixels x {} bins ({:.3e} photons, ranges {:.2}-{:.2} m) written to {}",
        args.scene.name(),
        camera.views(),
        camera.n,
        camera.time.bins,
        run.photons(),
        camera.time.range_of_bin(0),
        camera.time.range_of_bin(camera.time.bins - 1),
        dir.display()
    ))
}

/// Runs `clip tof reconstruct`.
pub(crate) fn run_tof_reconstruct(args: &TofReconstructArgs) -> Result<TofSummary> {
    let mut job = TofReconstructJob::new(&args.input);
    job.params.method = args.method;
    job.params.solve = ReconstructionParams {
        solver: args.solver,
        prior: args.prior,
        weight: args.weight,
        max_iter: args.iters,
        ..job.params.solve
    };
    job.precision = args.precision;
    job.model = args.model;
    let mut bar = progress::StageBar::new(args.quiet, "steps");
    let run = tof_clip::run_tof_reconstruct(&job, &mut bar)
        .with_context(|| format!("reconstructing {}", args.input.display()));
    let written = run.and_then(|run| {
        let dir = write_tof_reconstruct(&run, &args.out, &mut bar)
            .with_context(|| format!("writing {}", args.out.display()))?;
        Ok((run, dir))
    });
    drop(bar);
    let (run, out) = written?;
    Ok(TofSummary {
        report: run.report,
        out,
    })
}
