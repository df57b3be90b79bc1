//! [`run_tradeoff`]: the CLIP trade-off's sweep, from a [`TradeoffJob`] to a [`TradeoffRun`].

use super::problems::{refocus_problem, single_pixel_problem, tof_problem};
use super::sweep::{sweep, tof_sweep, TOF_METHODS};
use crate::plot::pareto_front;
use crate::progress::{Progress, Stage};
use crate::reconstruction::Reconstructor;
use crate::ImagingError;

/// The settings of the trade-off sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TradeoffJob {
    /// Small problems and two iteration budgets (seconds instead of minutes; what the tests run).
    pub quick: bool,
    /// Timed runs per configuration (the median is reported).
    pub repeats: usize,
}

impl Default for TradeoffJob {
    /// The full sweep, 3 timed runs per configuration.
    fn default() -> Self {
        TradeoffJob {
            quick: false,
            repeats: 3,
        }
    }
}

/// One configuration's outcome (a row of `tradeoff.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct TradeoffRow {
    /// `clip-refocus`, `single-pixel` or `tof-clip`.
    pub problem: String,
    /// `FISTA`, `PDHG`, `ADMM` or `adjoint`.
    pub solver: String,
    /// `TV`, `wavelet`, `TV+`, `L1+` or `-` (adjoint).
    pub prior: String,
    /// `f32` or `f64`.
    pub precision: String,
    /// Iteration budget (0 for the adjoint).
    pub iterations: usize,
    /// Median seconds.
    pub seconds: f64,
    /// PSNR against the truth, dB (inside the field of view).
    pub psnr_db: f64,
    /// Relative error against the truth (same region).
    pub relative_error: f64,
    /// On the problem's Pareto front (no other row is both faster and better).
    pub pareto: bool,
}

/// The sweep's rows and the problems' titles (for the figure).
#[derive(Debug, Clone)]
pub struct TradeoffRun {
    /// Every configuration, problem by problem.
    pub rows: Vec<TradeoffRow>,
    /// Per problem, its name in `rows` and its title with its size.
    pub problems: Vec<(String, String)>,
}

/// Runs every configuration of the sweep (progress: [`Stage::TradeoffSweep`], one unit per
/// configuration) and marks each problem's Pareto front. Nothing is written.
///
/// # Errors
/// A repeat count of 0, or a problem or solve that fails.
pub fn run_tradeoff(
    job: &TradeoffJob,
    progress: &mut dyn Progress,
) -> Result<TradeoffRun, ImagingError> {
    if job.repeats == 0 {
        return Err(ImagingError::invalid(
            "repeats",
            0,
            "needs at least one timed run",
        ));
    }
    let (n_refocus, n_spc, budgets): (usize, usize, Vec<usize>) = if job.quick {
        (32, 32, vec![5, 20])
    } else {
        (128, 64, vec![10, 30, 100, 300])
    };
    let problems = [refocus_problem(n_refocus)?, single_pixel_problem(n_spc)?];
    let (n_tof, tof_bins) = if job.quick { (32, 256) } else { (64, 1016) };
    let tof = tof_problem(n_tof, tof_bins)?;
    let per_precision = 1 + 6 * budgets.len();
    let per_tof = 1 + TOF_METHODS.len() * budgets.len();
    let total = problems.len() * 2 * per_precision + 2 * per_tof;
    let mut done = 0;
    progress.update(Stage::TradeoffSweep, 0, total);
    let mut tick = || {
        done += 1;
        progress.update(Stage::TradeoffSweep, done, total);
    };
    let mut rows = Vec::new();
    for p in &problems {
        let norm = Reconstructor::new(p.op64.clone(), p.image, None)?.operator_norm();
        sweep::<f64>(
            p,
            p.op64.clone(),
            norm,
            &budgets,
            job.repeats,
            &mut rows,
            &mut tick,
        )?;
        sweep::<f32>(
            p,
            p.op32.clone(),
            norm,
            &budgets,
            job.repeats,
            &mut rows,
            &mut tick,
        )?;
    }
    tof_sweep::<f64>(&tof, &budgets, job.repeats, &mut rows, &mut tick)?;
    tof_sweep::<f32>(&tof, &budgets, job.repeats, &mut rows, &mut tick)?;
    let titles: Vec<(String, String)> = problems
        .iter()
        .map(|p| {
            (
                p.name.to_string(),
                format!("{} {} x {}", p.name, p.image[0], p.image[1]),
            )
        })
        .chain([(
            "tof-clip".to_string(),
            format!("tof-clip {n_tof} x {n_tof} x {tof_bins} (cube)"),
        )])
        .collect();
    for (name, _) in &titles {
        let idx: Vec<usize> = (0..rows.len())
            .filter(|&i| rows[i].problem == *name)
            .collect();
        let pts: Vec<(f64, f64)> = idx
            .iter()
            .map(|&i| (rows[i].seconds, rows[i].psnr_db))
            .collect();
        for k in pareto_front(&pts) {
            rows[idx[k]].pareto = true;
        }
    }
    Ok(TradeoffRun {
        rows,
        problems: titles,
    })
}
