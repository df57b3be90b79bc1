//! `clip bench nlos`: the NLOS methods' speed-accuracy trade on the built-in scenes, as a table
//! (stdout and nlos_tradeoff.csv) and a figure (nlos_tradeoff.png).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use crate::cli_values::{at_least_one, non_negative, positive, variant};
use crate::progress;
use clip::imaging::io::OutputFolder;
use clip::imaging::nlos::{
    run_nlos_tradeoff, write_nlos_tradeoff, NlosSimulator, NlosTradeRow, ScenarioSize, VirtualWave,
    SCENARIO_WALL_HALF_WIDTH,
};

/// The options of `clip bench nlos`.
#[derive(Debug, Clone, Args)]
pub(crate) struct NlosBenchArgs {
    /// Output folder (created; files of the same name replaced).
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Wall points (and truth voxels) per side.
    #[arg(long, default_value_t = 24, value_parser = at_least_one)]
    pub(crate) wall_points: usize,
    /// Photons per unit of the brightest clean sample (0: noise-free).
    #[arg(long, default_value_t = 1000.0, value_parser = non_negative)]
    pub(crate) photons: f64,
    /// The phasor methods' wavelength, metres (at least twice the wall spacing; default: what
    /// `clip nlos` picks for the wall, LIFT's 48 mm raised to the wall's sampling).
    #[arg(long, value_parser = positive)]
    pub(crate) wavelength: Option<f64>,
    /// How the scenes' transients are made: `rendered` from their geometry (independent of
    /// every reconstruction) or `model-matched` through the iterative method's own model.
    #[arg(long, default_value_t = NlosSimulator::Rendered, value_parser = variant::<NlosSimulator>())]
    pub(crate) simulator: NlosSimulator,
    /// FISTA iteration counts, comma-separated.
    #[arg(long, default_value = "10,50", value_delimiter = ',', value_parser = at_least_one)]
    pub(crate) iters: Vec<usize>,
    /// No progress display.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// The environment variable that makes glibc map every buffer above 64 KiB afresh (and unmap
/// it when freed), so that each method's peak memory is its own and not hidden by heap pages an
/// earlier method freed (measured as 0.0 MB without it).
const MMAP_THRESHOLD_VAR: &str = "MALLOC_MMAP_THRESHOLD_";

/// On Linux, when [`MMAP_THRESHOLD_VAR`] is not set, runs this same command line again in a
/// child process that has it (glibc reads it only at start) and returns the child's exit
/// status; `None` where it is set already, on other systems, or when the child cannot be
/// started (the bench then runs here, its memory figures depending on the order).
pub(crate) fn rerun_with_fresh_buffers() -> Option<i32> {
    if !cfg!(target_os = "linux") || std::env::var_os(MMAP_THRESHOLD_VAR).is_some() {
        return None;
    }
    let exe = std::env::current_exe().ok()?;
    let status = std::process::Command::new(exe)
        .args(std::env::args_os().skip(1))
        .env(MMAP_THRESHOLD_VAR, "65536")
        .status()
        .ok()?;
    // Killed by a signal: the shell's convention, 128 + 2 for an interrupt.
    Some(status.code().unwrap_or(130))
}

/// Bytes as megabytes with one decimal (`< 0.1` below it: the resident high-water mark moves
/// in pages, and a rise of a few pages is not a figure), or `n/a`.
fn megabytes(bytes: Option<u64>) -> String {
    bytes.map_or("n/a".into(), |b| {
        if b < 100_000 {
            "< 0.1".into()
        } else {
            format!("{:.1}", b as f64 / 1e6)
        }
    })
}

/// The table as Markdown.
pub(crate) fn table(rows: &[NlosTradeRow]) -> String {
    let mut s = String::from(
        "| scene | wall | method | seconds | peak memory (MB) | depth RMSE (m) | front PSNR (dB) | voxels |\n|---|---|---|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} | {} | {:.4} | {:.2} | {} |",
            r.scene,
            r.wall,
            r.method,
            r.seconds,
            megabytes(r.peak_memory_bytes),
            r.depth_rmse_m,
            r.front_psnr_db,
            r.voxels
        );
    }
    s
}

/// Runs `clip bench nlos`; returns the table and where it wrote.
pub(crate) fn run_nlos_bench(args: &NlosBenchArgs) -> Result<String> {
    let size = ScenarioSize {
        wall_side: args.wall_points,
        voxels: args.wall_points,
        ..ScenarioSize::default()
    };
    let iters: Vec<usize> = args.iters.iter().copied().filter(|&i| i > 0).collect();
    let mut bar = progress::StageBar::new(args.quiet, "reconstructions");
    let rows = run_nlos_tradeoff(
        size,
        args.simulator,
        (args.photons > 0.0).then_some(args.photons),
        VirtualWave::new(
            args.wavelength.unwrap_or_else(|| {
                VirtualWave::default_wavelength_for(Some(
                    2.0 * SCENARIO_WALL_HALF_WIDTH / (args.wall_points.max(2) - 1) as f64,
                ))
            }),
            3.0,
        )?,
        &iters,
        &mut bar,
    );
    drop(bar);
    let rows = rows?;
    let folder = OutputFolder::new(&args.out)?;
    write_nlos_tradeoff(&rows, &folder)?;
    let out = folder.commit().context("writing the trade folder")?;
    Ok(format!(
        "data: {} ({})\n{}wrote {} and {}",
        args.simulator.name(),
        args.simulator.description(),
        table(&rows),
        out.join("nlos_tradeoff.csv").display(),
        out.join("nlos_tradeoff.png").display()
    ))
}
