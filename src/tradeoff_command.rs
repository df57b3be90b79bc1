//! `clip bench tradeoff`: the CLIP speed-accuracy trade-off ([`clip::imaging::clip_tradeoff`]):
//! the flags become a [`TradeoffJob`], the library runs it, and `tradeoff.csv` and
//! `tradeoff.png` go into a folder that appears whole or not at all.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use clip::imaging::clip_tradeoff::{run_tradeoff, write_tradeoff, TradeoffJob, TradeoffRow};
use clip::imaging::io::OutputFolder;

use crate::cli_values::at_least_one;

/// Options of `clip bench tradeoff`.
#[derive(Debug, Clone, Args)]
pub(crate) struct TradeoffArgs {
    /// Output folder (created if missing; appears only when the whole sweep succeeded).
    #[arg(long, default_value = "clip-tradeoff")]
    pub(crate) out: PathBuf,
    /// Small problems and two iteration budgets (seconds instead of minutes; what the tests run).
    #[arg(long)]
    pub(crate) quick: bool,
    /// Timed runs per configuration (the median is reported).
    #[arg(long, default_value_t = TradeoffJob::default().repeats, value_parser = at_least_one)]
    pub(crate) repeats: usize,
}

/// Runs the sweep and writes `tradeoff.csv` and `tradeoff.png` into `args.out`; returns the
/// summary: the table in Markdown and the files written.
pub(crate) fn run_tradeoff_command(args: &TradeoffArgs) -> Result<String> {
    let job = TradeoffJob {
        quick: args.quick,
        repeats: args.repeats,
    };
    let out = OutputFolder::new(&args.out)?;
    let run = {
        let mut bar = crate::progress::StageBar::new(false, "configurations");
        run_tradeoff(&job, &mut bar)?
    };
    write_tradeoff(&run, &out)?;
    out.commit()?;
    Ok(table(&run.rows, &args.out))
}

/// The rows as a Markdown table, then the files written.
fn table(rows: &[TradeoffRow], out: &std::path::Path) -> String {
    let mut s = String::from(
        "| problem | solver | prior | precision | iterations | seconds | PSNR dB | rel. error | Pareto |\n|---|---|---|---|---:|---:|---:|---:|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.4} | {:.2} | {:.4} | {} |",
            r.problem,
            r.solver,
            r.prior,
            r.precision,
            r.iterations,
            r.seconds,
            r.psnr_db,
            r.relative_error,
            if r.pareto { "yes" } else { "" }
        );
    }
    let _ = write!(
        s,
        "wrote {} and {}",
        out.join("tradeoff.csv").display(),
        out.join("tradeoff.png").display()
    );
    s
}
