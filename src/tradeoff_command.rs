//! `clip bench tradeoff`: what each second of compute buys. On two fixed CLIP problems (the
//! 7-lenslet refocused image of the built-in scene at about 18x compression, and a single-pixel
//! camera at 25 % sampling) sweep solver x prior x iteration budget x precision, plus the adjoint
//! approximation; on a ToF-CLIP snapshot of the built-in boxes scene, the whole pipeline
//! (`reconstruct_tof`) with the adjoint and with PDHG (TV, non-negative TV), ADMM (non-negative
//! TV) and FISTA (non-negative L1) at each budget and precision, scored on the time-gain
//! compensated transient cube against the rendered truth. Writes `tradeoff.csv` and
//! `tradeoff.png` (PSNR against time, log time axis, Pareto front marked).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use clip_imaging::clip_camera::ClipCamera;
use clip_imaging::io::{write_atomically, OutputFolder};

use crate::cli_values::at_least_one;
use clip_imaging::metrics::{cast, masked, psnr, relative_error};
use clip_imaging::noise::SensorNoise;
use clip_imaging::plot::{pareto_front, scatter_figure, Point, ScatterPanel};
use clip_imaging::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use clip_imaging::scene::LayeredScene;
use clip_imaging::tof_clip::{
    expand_to_window, reconstruct_tof, simulate_reference_transient, simulate_snapshot, Rendering,
    TofClipCamera, TofMethod, TofReconstructionParams, TofScene,
};
use clip_operators::embodiments::{CodeKind, SinglePixel};
use clip_operators::random::SplitMix64;
use clip_operators::{LinearOperator, RealScalar, SharedOperator};
use clip_solvers::Monitor;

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
    #[arg(long, default_value_t = 3, allow_negative_numbers = true, value_parser = at_least_one)]
    pub(crate) repeats: usize,
}

/// One configuration's outcome (a row of `tradeoff.csv`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TradeoffRow {
    /// `clip-refocus` or `single-pixel`.
    pub(crate) problem: String,
    /// `FISTA`, `PDHG`, `ADMM` or `adjoint`.
    pub(crate) solver: String,
    /// `TV`, `wavelet` or `-` (adjoint).
    pub(crate) prior: String,
    /// `f32` or `f64`.
    pub(crate) precision: String,
    /// Iteration budget (0 for the adjoint).
    pub(crate) iterations: usize,
    /// Median seconds.
    pub(crate) seconds: f64,
    /// PSNR against the truth, dB (inside the field of view).
    pub(crate) psnr_db: f64,
    /// Relative error against the truth (same region).
    pub(crate) relative_error: f64,
    /// On the problem's Pareto front (no other row is both faster and better).
    pub(crate) pareto: bool,
}

/// A fixed inverse problem of the sweep.
struct Problem {
    name: &'static str,
    op64: SharedOperator<f64>,
    op32: SharedOperator<f32>,
    f: Vec<f64>,
    truth: Vec<f64>,
    image: [usize; 2],
    region: Vec<bool>,
    tv_weight: f64,
    wavelet_weight: f64,
}

fn refocus_problem(n: usize) -> Result<Problem> {
    let depth = 0.8;
    let scene = LayeredScene::two_depths(n)?.flattened(depth)?;
    let camera = ClipCamera::<f64>::demo_lenslets(n)?;
    let f = camera.simulate(&scene, &SensorNoise::new(50.0, 5.0)?, 11)?;
    let op64 = camera.model(depth)?;
    let cam32 = ClipCamera::<f32>::demo_lenslets(n)?;
    Ok(Problem {
        name: "clip-refocus",
        op64,
        op32: cam32.model(depth)?,
        f,
        truth: scene.reference_image(),
        image: [n, n],
        region: camera.field_of_view_mask(),
        tv_weight: 0.5,
        wavelet_weight: 1.0,
    })
}

fn single_pixel_problem(n: usize) -> Result<Problem> {
    let truth = LayeredScene::two_depths(n)?.reference_image();
    let m = n * n / 4;
    let op64: SharedOperator<f64> = Arc::new(SinglePixel::<f64>::new(
        [n, n],
        m,
        CodeKind::PlusMinusOne,
        2026,
        0,
    )?);
    let op32: SharedOperator<f32> = Arc::new(SinglePixel::<f32>::new(
        [n, n],
        m,
        CodeKind::PlusMinusOne,
        2026,
        0,
    )?);
    let mut f = op64.apply_alloc(&truth);
    let rms = (f.iter().map(|v| v * v).sum::<f64>() / m as f64).sqrt();
    let mut rng = SplitMix64::new(3);
    for v in f.iter_mut() {
        *v += 0.01 * rms * rng.normal();
    }
    Ok(Problem {
        name: "single-pixel",
        op64,
        op32,
        f,
        truth,
        image: [n, n],
        region: vec![true; n * n],
        tv_weight: 1.0,
        wavelet_weight: 50.0,
    })
}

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
fn sweep<T: RealScalar>(
    problem: &Problem,
    op: SharedOperator<T>,
    norm: f64,
    budgets: &[usize],
    repeats: usize,
    rows: &mut Vec<TradeoffRow>,
    mut tick: impl FnMut(),
) -> Result<()> {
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

/// The ToF-CLIP problem: a noisy snapshot of the boxes scene and the truth of the reference
/// view over the whole time axis.
struct TofProblem {
    camera: TofClipCamera,
    snapshot: Vec<f64>,
    truth: Vec<f64>,
}

fn tof_problem(n: usize, bins: usize) -> Result<TofProblem> {
    let mut camera = TofClipCamera::prototype(n)?;
    camera.time.bins = bins;
    let setup = TofScene::Boxes.build(&camera)?;
    let rendering = Rendering::default();
    let mut snapshot = simulate_snapshot(&setup.camera, &setup.scene, &rendering)?;
    SensorNoise::new(1.0, 0.5)?.apply(&mut snapshot, 13);
    let truth = simulate_reference_transient(&setup.camera, &setup.scene, &rendering, 0..bins)?;
    Ok(TofProblem {
        camera: setup.camera,
        snapshot,
        truth,
    })
}

/// The ToF-CLIP rows of one precision: the adjoint and every solver x prior x budget, each
/// scored on the reconstructed window of the compensated cube against the truth's.
fn tof_sweep<T: RealScalar>(
    problem: &TofProblem,
    budgets: &[usize],
    repeats: usize,
    rows: &mut Vec<TradeoffRow>,
    mut tick: impl FnMut(),
) -> Result<()> {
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
const TOF_METHODS: [(SolverKind, PriorKind); 4] = [
    (SolverKind::Pdhg, PriorKind::TvNonNegative),
    (SolverKind::Pdhg, PriorKind::Tv),
    (SolverKind::Admm, PriorKind::TvNonNegative),
    (SolverKind::Fista, PriorKind::NonNegativeL1),
];

/// Runs the sweep and writes `tradeoff.csv` and `tradeoff.png` into `args.out`.
pub(crate) fn run_tradeoff(args: &TradeoffArgs) -> Result<Vec<TradeoffRow>> {
    let out = OutputFolder::new(&args.out)?;
    let (n_refocus, n_spc, budgets): (usize, usize, Vec<usize>) = if args.quick {
        (32, 32, vec![5, 20])
    } else {
        (128, 64, vec![10, 30, 100, 300])
    };
    let problems = [refocus_problem(n_refocus)?, single_pixel_problem(n_spc)?];
    let (n_tof, tof_bins) = if args.quick { (32, 256) } else { (64, 1016) };
    let tof = tof_problem(n_tof, tof_bins)?;
    let per_precision = 1 + 6 * budgets.len();
    let per_tof = 1 + TOF_METHODS.len() * budgets.len();
    let bar = crate::progress::bar(
        false,
        problems.len() * 2 * per_precision + 2 * per_tof,
        "configurations",
    );
    let mut rows = Vec::new();
    for p in &problems {
        let norm = Reconstructor::new(p.op64.clone(), p.image, None)?.operator_norm();
        bar.set_message(format!("{} f64", p.name));
        sweep::<f64>(
            p,
            p.op64.clone(),
            norm,
            &budgets,
            args.repeats,
            &mut rows,
            || bar.inc(1),
        )?;
        bar.set_message(format!("{} f32", p.name));
        sweep::<f32>(
            p,
            p.op32.clone(),
            norm,
            &budgets,
            args.repeats,
            &mut rows,
            || bar.inc(1),
        )?;
    }
    bar.set_message("tof-clip f64");
    tof_sweep::<f64>(&tof, &budgets, args.repeats, &mut rows, || bar.inc(1))?;
    bar.set_message("tof-clip f32");
    tof_sweep::<f32>(&tof, &budgets, args.repeats, &mut rows, || bar.inc(1))?;
    bar.finish_and_clear();
    let names: Vec<&str> = problems
        .iter()
        .map(|p| p.name)
        .chain(["tof-clip"])
        .collect();
    for name in &names {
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
    let mut csv = String::from(
        "problem,solver,prior,precision,iterations,seconds,psnr_db,relative_error,pareto\n",
    );
    for r in &rows {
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
    let titles: Vec<(&str, String)> = problems
        .iter()
        .map(|p| {
            (
                p.name,
                format!("{} {} x {}", p.name, p.image[0], p.image[1]),
            )
        })
        .chain([(
            "tof-clip",
            format!("tof-clip {n_tof} x {n_tof} x {tof_bins} (cube)"),
        )])
        .collect();
    let panels: Vec<ScatterPanel> = titles
        .iter()
        .map(|(name, title)| ScatterPanel {
            title: title.clone(),
            x_label: "time per solve (s, log scale)".to_string(),
            y_label: "PSNR against the truth (dB)".to_string(),
            points: rows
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
    out.commit()?;
    Ok(rows)
}
