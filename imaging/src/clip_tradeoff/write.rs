//! [`write_tradeoff`]: `tradeoff.csv` and `tradeoff.png`.

use std::fmt::Write as _;

use super::TradeoffRun;
use crate::io::{write_atomically, OutputFolder};
use crate::plot::{scatter_figure, Point, ScatterPanel};
use crate::ImagingError;

/// The header of `tradeoff.csv`.
const CSV_HEADER: &str =
    "problem,solver,prior,precision,iterations,seconds,psnr_db,relative_error,pareto\n";

/// Writes `tradeoff.csv` (one row per configuration) and `tradeoff.png` (one panel per problem:
/// PSNR against log time, colour by solver, marker by prior and precision, the Pareto front
/// ringed) into `out`. The caller commits the folder.
///
/// # Errors
/// A file that cannot be written, or a figure that cannot be drawn.
pub fn write_tradeoff(run: &TradeoffRun, out: &OutputFolder) -> Result<(), ImagingError> {
    let mut csv = String::from(CSV_HEADER);
    for r in &run.rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{:.6e},{:.4},{:.6},{}",
            r.problem,
            r.solver,
            r.prior,
            r.precision,
            r.iterations,
            r.seconds,
            r.psnr_db,
            r.relative_error,
            r.pareto
        );
    }
    write_atomically(&out.path().join("tradeoff.csv"), |w| {
        w.write_all(csv.as_bytes())
    })?;
    let colour = |s: &str| match s {
        "FISTA" => [31, 119, 180],
        "PDHG" => [255, 127, 14],
        "ADMM" => [44, 160, 44],
        _ => [214, 39, 40],
    };
    let panels: Vec<ScatterPanel> = run
        .problems
        .iter()
        .map(|(name, title)| ScatterPanel {
            title: title.clone(),
            x_label: "time per solve (s, log scale)".to_string(),
            y_label: "PSNR against the truth (dB)".to_string(),
            points: run
                .rows
                .iter()
                .filter(|r| r.problem == *name)
                .map(|r| Point {
                    seconds: r.seconds,
                    value: r.psnr_db,
                    colour: colour(&r.solver),
                    square: !r.prior.starts_with("TV"),
                    filled: r.precision == "f64",
                    pareto: r.pareto,
                })
                .collect(),
        })
        .collect();
    let legend: Vec<(String, [u8; 3])> = ["FISTA", "PDHG", "ADMM", "adjoint"]
        .iter()
        .map(|s| (s.to_string(), colour(s)))
        .collect();
    let fig = scatter_figure(
        &panels,
        &legend,
        "markers: disc TV (tof-clip: TV or TV+), square wavelet, L1+ or adjoint; filled f64, outline f32; ringed: the Pareto front",
    )?;
    fig.write_png(&out.path().join("tradeoff.png"))?;
    Ok(())
}
