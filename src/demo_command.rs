//! `clip demo`: the main job on the built-in scene ([`clip::imaging::demo`]): the flags become a
//! [`DemoJob`], the library runs it, and its files go into a folder that appears whole or not at
//! all.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use clip::imaging::demo::{
    run_demo, write_demo, DemoJob, DemoReport, RefocusMethod, MIN_DEMO_SIZE,
};
use clip::imaging::io::OutputFolder;

use crate::cli_values::{at_least, at_least_one, non_negative, positive, seed, show, variant};

/// Options of `clip demo` (defaults: [`DemoJob::default`]). Every value is checked while the
/// flags are parsed, before anything is computed or written.
#[derive(Debug, Clone, Args)]
pub(crate) struct DemoArgs {
    /// Output folder (created if missing; appears only when the whole demo succeeded).
    #[arg(long, default_value = "clip-demo")]
    pub(crate) out: PathBuf,
    /// Image size n (n x n reference image, n detector bins per lenslet), at least 16.
    #[arg(long, default_value_t = DemoJob::default().size, value_parser = demo_size)]
    pub(crate) size: usize,
    /// How the focal stack is made: `layered` (one solve of the scene as layers at the sweep
    /// depths, then each depth's photograph by shift and add over the views) or `per-depth` (one
    /// solve of the refocused-image model per depth, warm-started).
    #[arg(long, default_value_t = DemoJob::default().refocus, value_parser = variant::<RefocusMethod>())]
    pub(crate) refocus: RefocusMethod,
    /// TV weight of the layered solve.
    #[arg(long, default_value_t = DemoJob::default().layer_weight, value_parser = positive)]
    pub(crate) layer_weight: f64,
    /// Iteration cap of the layered solve.
    #[arg(long, default_value_t = DemoJob::default().layer_iters, value_parser = at_least_one)]
    pub(crate) layer_iters: usize,
    /// Relative-change tolerance of the layered solve (0 runs every iteration).
    #[arg(long, default_value_t = DemoJob::default().layer_tol, value_parser = non_negative)]
    pub(crate) layer_tol: f64,
    /// TV weight of the per-depth solves (`--refocus per-depth`).
    #[arg(long, default_value_t = DemoJob::default().weight, value_parser = positive)]
    pub(crate) weight: f64,
    /// Iteration cap per depth (`--refocus per-depth`).
    #[arg(long, default_value_t = DemoJob::default().iters, value_parser = at_least_one)]
    pub(crate) iters: usize,
    /// Relative-change tolerance per depth (`--refocus per-depth`; 0 runs every iteration).
    #[arg(long, default_value_t = DemoJob::default().tol, value_parser = non_negative)]
    pub(crate) tol: f64,
    /// Photons per unit radiance (brightness; noise falls as its square root).
    #[arg(long, default_value_t = DemoJob::default().photons, value_parser = positive)]
    pub(crate) photons: f64,
    /// Read noise, photons.
    #[arg(long, default_value_t = DemoJob::default().read_noise, value_parser = non_negative)]
    pub(crate) read_noise: f64,
    /// Noise seed.
    #[arg(long, default_value_t = DemoJob::default().seed, value_parser = seed)]
    pub(crate) seed: u64,
    /// Also run the per-depth sweep from cold starts, to measure what warm starts save (needs
    /// `--refocus per-depth`).
    #[arg(long)]
    pub(crate) compare_cold: bool,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// `--size`: at least [`MIN_DEMO_SIZE`] (a usage error below it, exit status 2).
fn demo_size(s: &str) -> Result<usize, String> {
    at_least(s, MIN_DEMO_SIZE, "the demo scene's smallest side")
}

impl DemoArgs {
    /// A combination of flags the demo cannot run, as a usage error's message.
    pub(crate) fn conflict(&self) -> Option<String> {
        (self.compare_cold && self.refocus != RefocusMethod::PerDepth).then(|| {
            format!(
                "--compare-cold measures the per-depth sweep's warm starts: it needs --refocus {}",
                RefocusMethod::PerDepth
            )
        })
    }

    /// The job these flags ask for.
    fn job(&self) -> DemoJob {
        DemoJob {
            size: self.size,
            photons: self.photons,
            read_noise: self.read_noise,
            seed: self.seed,
            refocus: self.refocus,
            layer_weight: self.layer_weight,
            layer_iters: self.layer_iters,
            layer_tol: self.layer_tol,
            weight: self.weight,
            iters: self.iters,
            tol: self.tol,
            compare_cold: self.compare_cold,
        }
    }
}

/// Runs the demo into `args.out`; returns the report (also written as `report.json`).
pub(crate) fn run_demo_command(args: &DemoArgs) -> Result<DemoReport> {
    let job = args.job();
    let out = OutputFolder::new(&args.out)?;
    let run = {
        let mut bar = crate::progress::StageBar::new(args.quiet, "steps");
        run_demo(&job, &mut bar)?
    };
    write_demo(&run, &out)?;
    out.commit()?;
    Ok(run.report)
}

/// The one-line summary of a demo run.
pub(crate) fn summary(r: &DemoReport, out: &Path) -> String {
    let iterations = match (r.refocus.is_some(), r.iterations_cold) {
        (true, Some(c)) => format!(
            "{} iterations warm-started ({c} from cold starts) over {} depths",
            r.iterations_warm,
            r.sweep.len()
        ),
        (true, None) => format!(
            "{} iterations (warm-started) over {} depths",
            r.iterations_warm,
            r.sweep.len()
        ),
        (false, _) => format!(
            "{} depths rendered from {} layers ({} iterations)",
            r.sweep.len(),
            r.sweep.len(),
            r.layered_iterations
        ),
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
        "{}; all-in-focus PSNR {:.2} dB (relative error {:.4}), adjoint {:.2} dB, compression {:.1}x, {iterations}, {:.1} s; wrote {}",
        peaks.join(", "),
        r.psnr_db,
        r.relative_error,
        r.adjoint_psnr_db,
        r.compression,
        r.seconds,
        out.join("report.json").display()
    )
}
