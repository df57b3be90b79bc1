//! Warm starts on LetterN's wall cube: a `lambda` sweep started from the `lambda = 0.1` cube
//! against cold starts, with the objective each reaches after `k` iterations and the converged
//! objective (300 cold iterations) as the yardstick:
//!
//! ```text
//! cargo run --release --example lift_warm_start -- ../shared/data
//! ```
//!
//! Prints one line per `(lambda, start, k)`: the objective, its gap to the converged objective
//! relative to the cold 30-iteration gap, and the seconds of the solve.

use std::path::PathBuf;

use clip::imaging::lift::{
    measure, solve_wall_cube, solve_wall_cube_from, LiftSnapshot, StreakSidecar, WallCubeParams,
};
use clip::imaging::polyphase_resample::FilterDesign;

fn main() -> anyhow::Result<()> {
    let data = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "../shared/data".into()),
    );
    let nlos = data.join("lift/nlos");
    let snap = LiftSnapshot::read(&nlos.join("raw_data_LetterN.mat"), None)?;
    let sidecar = StreakSidecar::read(&nlos.join("raw_data_LetterN.streak_tform.json"))?;
    let (m, _) = measure(
        &snap,
        sidecar.transform("streak_tform")?,
        None,
        None,
        FilterDesign::Matlab,
    )?;
    let with = |lambda: f64, iterations: usize| WallCubeParams {
        lambda: Some(lambda),
        iterations,
        ..WallCubeParams::default()
    };
    let base = solve_wall_cube(&m, &with(0.1, 30), &mut |_| {})?;
    println!(
        "start: lambda 0.1, 30 cold iterations, objective {:.4}, {:.2} s",
        base.objective, base.seconds_fista
    );
    for lambda in [0.05, 0.2, 0.1] {
        let converged = solve_wall_cube(&m, &with(lambda, 300), &mut |_| {})?.objective;
        let cold30 = solve_wall_cube(&m, &with(lambda, 30), &mut |_| {})?;
        let gap30 = cold30.objective - converged;
        println!(
            "lambda {lambda}: converged (300 cold) {converged:.4}; cold 30: {:.4}",
            cold30.objective
        );
        for k in [5, 10, 15, 20, 30] {
            let cold = solve_wall_cube(&m, &with(lambda, k), &mut |_| {})?;
            let warm = solve_wall_cube_from(&m, &with(lambda, k), &base, &mut |_| {})?;
            println!(
                "  k {k:2}: cold {:.4} (gap {:.3} of cold-30's) {:.2} s | warm {:.4} (gap {:.3}) {:.2} s",
                cold.objective,
                (cold.objective - converged) / gap30,
                cold.seconds_fista,
                warm.objective,
                (warm.objective - converged) / gap30,
                warm.seconds_fista
            );
        }
    }
    Ok(())
}
