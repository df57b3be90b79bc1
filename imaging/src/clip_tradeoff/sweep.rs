//! One precision's sweep of the CLIP trade-off over solvers, priors and iteration budgets.

use std::time::Instant;

use clip_operators::{RealScalar, SharedOperator};
use clip_solvers::Monitor;

use super::problems::{Problem, TofProblem};
use super::TradeoffRow;
use crate::metrics::{cast, masked, psnr, relative_error};
use crate::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use crate::tof_clip::{expand_to_window, reconstruct_tof, TofMethod, TofReconstructionParams};
use crate::ImagingError;

/// `f32` or `f64`.
fn precision_name<T: RealScalar>() -> &'static str {
    if std::mem::size_of::<T>() == 4 {
        "f32"
    } else {
        "f64"
    }
}

/// A solver's name in the table.
fn solver_name(solver: SolverKind) -> &'static str {
    match solver {
        SolverKind::Fista => "FISTA",
        SolverKind::Pdhg => "PDHG",
        SolverKind::Admm => "ADMM",
    }
}

/// A prior's name in the table.
fn prior_name(prior: PriorKind) -> &'static str {
    match prior {
        PriorKind::Tv => "TV",
        PriorKind::Wavelet => "wavelet",
        PriorKind::TvNonNegative => "TV+",
        PriorKind::NonNegativeL1 => "L1+",
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Runs every configuration of one precision on `problem`.
pub(crate) fn sweep<T: RealScalar>(
    problem: &Problem,
    op: SharedOperator<T>,
    norm: f64,
    budgets: &[usize],
    repeats: usize,
    rows: &mut Vec<TradeoffRow>,
    mut tick: impl FnMut(),
) -> Result<(), ImagingError> {
    let precision = precision_name::<T>();
    let f: Vec<T> = cast(&problem.f);
    let rec = Reconstructor::new(op, problem.image, Some(norm))?;
    let truth = masked(&problem.truth, &problem.region);
    let mut push = |solver: &str, prior: &str, iterations: usize, seconds: f64, x: &[T]| {
        let x = masked(&cast::<T, f64>(x), &problem.region);
        rows.push(TradeoffRow {
            problem: problem.name.into(),
            solver: solver.into(),
            prior: prior.into(),
            precision: precision.into(),
            iterations,
            seconds,
            psnr_db: psnr(&x, &truth, 1.0),
            relative_error: relative_error(&x, &truth),
            pareto: false,
        });
    };
    let mut times = Vec::new();
    let mut x = Vec::new();
    for _ in 0..repeats {
        let t = Instant::now();
        x = rec.adjoint_estimate(&f);
        times.push(t.elapsed().as_secs_f64());
    }
    push("adjoint", "-", 0, median(times), &x);
    tick();
    for solver in [SolverKind::Fista, SolverKind::Pdhg, SolverKind::Admm] {
        for prior in [PriorKind::Tv, PriorKind::Wavelet] {
            let weight = match prior {
                PriorKind::Tv | PriorKind::TvNonNegative | PriorKind::NonNegativeL1 => {
                    problem.tv_weight
                }
                PriorKind::Wavelet => problem.wavelet_weight,
            };
            for &max_iter in budgets {
                let params = ReconstructionParams {
                    solver,
                    prior,
                    weight,
                    max_iter,
                    tol: 0.0,
                };
                let mut times = Vec::new();
                let mut image = Vec::new();
                for _ in 0..repeats {
                    let t = Instant::now();
                    let r = rec.solve(&f, &params, None, &mut Monitor::new().objective_every(0))?;
                    times.push(t.elapsed().as_secs_f64());
                    image = r.image;
                }
                push(
                    solver_name(solver),
                    prior_name(prior),
                    max_iter,
                    median(times),
                    &image,
                );
                tick();
            }
        }
    }
    Ok(())
}

/// The ToF-CLIP rows of one precision: the adjoint and every solver x prior x budget, each
/// scored on the reconstructed window of the compensated cube against the truth's.
pub(crate) fn tof_sweep<T: RealScalar>(
    problem: &TofProblem,
    budgets: &[usize],
    repeats: usize,
    rows: &mut Vec<TradeoffRow>,
    mut tick: impl FnMut(),
) -> Result<(), ImagingError> {
    let precision = precision_name::<T>();
    let bins = problem.camera.time.bins;
    let mut configs: Vec<(TofMethod, SolverKind, PriorKind, usize)> =
        vec![(TofMethod::Adjoint, SolverKind::Pdhg, PriorKind::Tv, 0)];
    for &(solver, prior) in &TOF_METHODS {
        for &b in budgets {
            configs.push((TofMethod::Iterative, solver, prior, b));
        }
    }
    for (method, solver, prior, iterations) in configs {
        let params = TofReconstructionParams {
            method,
            solve: ReconstructionParams {
                solver,
                prior,
                max_iter: iterations.max(1),
                tol: 0.0,
                ..TofReconstructionParams::default().solve
            },
            ..TofReconstructionParams::default()
        };
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..repeats {
            let t = Instant::now();
            let rec = reconstruct_tof::<T>(&problem.snapshot, &problem.camera, &params)?;
            times.push(t.elapsed().as_secs_f64());
            last = Some(rec);
        }
        let Some(rec) = last else { continue };
        // Scored over the whole window (the bins the gate dropped count as zeros), with the
        // truth compensated by the same gains.
        let x: Vec<f64> = expand_to_window(&rec)
            .iter()
            .map(|v| v.to_f64_lossy())
            .collect();
        let gains: Vec<f64> = rec
            .window
            .clone()
            .map(|t| params.bin_gain(&problem.camera, t))
            .collect();
        let truth: Vec<f64> = problem
            .truth
            .chunks_exact(bins)
            .flat_map(|line| {
                line[rec.window.clone()]
                    .iter()
                    .zip(&gains)
                    .map(|(v, g)| v * g)
            })
            .collect();
        let peak = truth.iter().fold(0.0f64, |m, &v| m.max(v));
        let (solver_name, prior_name) = match method {
            TofMethod::Adjoint => ("adjoint", "-"),
            TofMethod::Iterative => (solver_name(solver), prior_name(prior)),
            TofMethod::Red => ("red", "bm3d"),
        };
        rows.push(TradeoffRow {
            problem: "tof-clip".into(),
            solver: solver_name.into(),
            prior: prior_name.into(),
            precision: precision.into(),
            iterations,
            seconds: median(times),
            psnr_db: psnr(&x, &truth, peak),
            relative_error: relative_error(&x, &truth),
            pareto: false,
        });
        tick();
    }
    Ok(())
}

/// The solver x prior pairs of the ToF-CLIP sweep.
pub(crate) const TOF_METHODS: [(SolverKind, PriorKind); 4] = [
    (SolverKind::Pdhg, PriorKind::TvNonNegative),
    (SolverKind::Pdhg, PriorKind::Tv),
    (SolverKind::Admm, PriorKind::TvNonNegative),
    (SolverKind::Fista, PriorKind::NonNegativeL1),
];
