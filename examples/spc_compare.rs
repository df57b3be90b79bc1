//! Side-by-side check against PyProximal's PrimalDual (TV) and PyLops' FISTA (wavelet L1) on the
//! very same single-pixel problem (`spc-pd` and `spc-fista-wavelet` of `../shared/peers`).
//!
//! ```text
//! for w in spc-pd spc-fista-wavelet; do for t in 1 2; do
//!     $PY ../shared/peers/peers.py run $w --threads $t --save OUT/$w-t$t; done; done
//! cargo run --release --example spc_compare -- OUT
//! ```
//!
//! Ratios are fair: clip on 1 thread against the peer on 1 thread, and clip on 2 threads against
//! the peer's best run (the faster of its 1- and 2-thread runs, BLAS pinned by `--threads`; the
//! table names the winner). A plain `OUT/WORKLOAD` (the peer's defaults) is also read.
//!
//! The peers' `A.npy` (1024 x 4096 of +-1) becomes a bit-packed [`SinglePixel`] operator (exact:
//! the same matrix), and also a dense faer matrix for the like-for-like row. Both solvers run the
//! peers' steps and 200 iterations from zero; the example prints medians of 5 timed runs after a
//! warm-up, the PSNR against `clean.npy`, and the PSNR of the peer's own `output.npy`.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clip_imaging::io::read_npy;
use clip_operators::algebra::{Adjoint, Compose, Dense, Reshape, Scaled};
use clip_operators::embodiments::{CodeKind, SinglePixel};
use clip_operators::transforms::{Boundary, Gradient, Wavelet, WaveletTransform};
use clip_operators::{LinearOperator, RealScalar, Scalar, SharedOperator};
use clip_priors::{GroupL21, L1Norm, L2Data, LeastSquares, Prox};
use clip_solvers::{fista, pdhg, FistaParams, Monitor, PdhgParams, Restart, SplitTerms};

fn psnr(x: &[f64], truth: &[f64]) -> f64 {
    let mse = x
        .iter()
        .zip(truth)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / x.len() as f64;
    10.0 * (1.0 / mse).log10()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn json(dir: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("result.json"))
        .with_context(|| format!("{}: run the peer with --save first", dir.display()))?;
    Ok(serde_json::from_str(&text)?)
}

fn number(v: &serde_json::Value, path: &[&str]) -> Result<f64> {
    let mut cur = v;
    for p in path {
        cur = &cur[*p];
    }
    cur.as_f64()
        .with_context(|| format!("result.json has no number at {path:?}"))
}

/// Times `run` (5 runs after a warm-up) and returns (median seconds, last output).
fn timed<T: Scalar>(mut run: impl FnMut() -> Vec<T>) -> (f64, Vec<f64>) {
    let _ = run();
    let mut times = Vec::new();
    let mut out = Vec::new();
    for _ in 0..5 {
        let t = Instant::now();
        out = run();
        times.push(t.elapsed().as_secs_f64());
    }
    (
        median(times),
        out.iter().map(|v| v.re().to_f64_lossy()).collect(),
    )
}

struct Problem {
    bits: Vec<bool>,
    rows: usize,
    a: Vec<f64>,
    y: Vec<f64>,
    clean: Vec<f64>,
    peer_output: Vec<f64>,
    meta: serde_json::Value,
}

fn load(dir: &Path) -> Result<Problem> {
    let a = read_npy(&dir.join("A.npy"))?;
    let rows = a.shape.dims()[0];
    if a.data.iter().any(|&v| v != 1.0 && v != -1.0) {
        bail!("A.npy is not a +-1 matrix");
    }
    Ok(Problem {
        bits: a.data.iter().map(|&v| v > 0.0).collect(),
        rows,
        a: a.data,
        y: read_npy(&dir.join("input.npy"))?.data,
        clean: read_npy(&dir.join("clean.npy"))?.data,
        peer_output: read_npy(&dir.join("output.npy"))?.data,
        meta: json(dir)?,
    })
}

fn cast<T: Scalar>(v: &[f64]) -> Vec<T> {
    v.iter()
        .map(|&x| T::from_real(T::Real::from_f64_lossy(x)))
        .collect()
}

/// PDHG on `0.5 ||A x - y||^2 + lam ||G x||_{2,1}` exactly as the peer sets it up.
fn tv_pdhg<T: Scalar>(a: SharedOperator<T>, p: &Problem, n: usize) -> Result<Vec<T>> {
    let la = number(&p.meta, &["params", "norm_A_sq"])?;
    let lam = number(&p.meta, &["params", "lam"])?;
    let tau = number(&p.meta, &["params", "tau"])?;
    let mu = number(&p.meta, &["params", "mu"])?;
    let iters = number(&p.meta, &["params", "iters"])? as usize;
    let sc = (la / 8.0).sqrt();
    let grad: SharedOperator<T> = Arc::new(Gradient::new([n, n], Boundary::Neumann)?);
    let data: SharedOperator<T> = Arc::new(Scaled::new(
        T::from_real(T::Real::from_f64_lossy(1.0 / sc)),
        a,
    ));
    let y_sc: Vec<T> = cast(&p.y.iter().map(|v| v / sc).collect::<Vec<_>>());
    let l2 = L2Data::new(y_sc, sc * sc)?;
    let l21 = GroupL21::new(lam, 2)?;
    let terms = SplitTerms::new(vec![(&l2 as &dyn Prox<T>, data), (&l21, grad)])?;
    let mut x = vec![T::zero(); n * n];
    let params = PdhgParams {
        tau: Some(tau),
        sigma: Some(mu),
        theta: 1.0,
        tol: 0.0,
        max_iter: iters,
        ..Default::default()
    };
    pdhg(
        None,
        &terms,
        &mut x,
        None,
        &params,
        &mut Monitor::new().objective_every(0),
    )?;
    Ok(x)
}

/// FISTA on `||A W^H c - y||^2 + eps ||c||_1` in PyLops' convention (threshold `eps alpha / 2`).
fn wavelet_fista<T: Scalar>(a: SharedOperator<T>, p: &Problem, n: usize) -> Result<Vec<T>> {
    let la = number(&p.meta, &["params", "norm_A_sq"])?;
    let eps = number(&p.meta, &["params", "eps"])?;
    let iters = number(&p.meta, &["params", "iters"])? as usize;
    let w: SharedOperator<T> = Arc::new(WaveletTransform::new([n, n], Wavelet::Db4, 3)?);
    let synth: SharedOperator<T> = Arc::new(Adjoint::new(w.clone()));
    let op = Compose::new(a, synth.clone())?;
    let y: Vec<T> = cast(&p.y);
    let f = LeastSquares::new(&op, &y)?.with_lipschitz(la)?;
    let l1 = L1Norm::new(eps / 2.0)?;
    let mut c = vec![T::zero(); n * n];
    let params = FistaParams {
        step: Some(1.0 / la),
        backtracking: false,
        restart: Restart::Never,
        tol: 0.0,
        max_iter: iters,
    };
    fista(
        &f,
        &l1,
        &mut c,
        &params,
        &mut Monitor::new().objective_every(0),
    )?;
    Ok(synth.apply_alloc(&c))
}

fn operator<T: Scalar + faer::traits::ComplexField>(
    p: &Problem,
    n: usize,
    dense: bool,
) -> Result<SharedOperator<T>> {
    Ok(if dense {
        let dense: SharedOperator<T> =
            Arc::new(Dense::from_row_major(p.rows, n * n, &cast::<T>(&p.a))?);
        Arc::new(Compose::new(
            dense,
            Arc::new(Reshape::new([n, n], [n * n])?),
        )?)
    } else {
        Arc::new(SinglePixel::<T>::from_codes(
            [n, n],
            &p.bits,
            CodeKind::PlusMinusOne,
        )?)
    })
}

/// Times the workload's solver (`tv`: PDHG-TV, else FISTA-wavelet) in precision `T`.
fn run<T: Scalar + faer::traits::ComplexField>(
    p: &Problem,
    n: usize,
    dense: bool,
    tv: bool,
) -> Result<(f64, Vec<f64>)> {
    let a = operator::<T>(p, n, dense)?;
    Ok(timed(|| {
        if tv {
            tv_pdhg(a.clone(), p, n)
        } else {
            wavelet_fista(a.clone(), p, n)
        }
        .expect("solve")
    }))
}

/// The peer's runs of `workload` under `root`: `WORKLOAD-t1` and `WORKLOAD-t2` (the peer run with
/// `--threads 1` and `--threads 2`, its BLAS pinned), or a plain `WORKLOAD` (its defaults), each
/// as (median seconds, threads it reported, problem).
fn peer_runs(root: &Path, workload: &str) -> Result<Vec<(f64, f64, Problem)>> {
    let mut runs = Vec::new();
    for dir in [
        format!("{workload}-t1"),
        format!("{workload}-t2"),
        workload.to_string(),
    ] {
        let dir = root.join(dir);
        if dir.join("result.json").exists() {
            let p = load(&dir)?;
            let s = number(&p.meta, &["median_s"])?;
            let threads = number(&p.meta, &["threads"]).unwrap_or(f64::NAN);
            runs.push((s, threads, p));
        }
    }
    if runs.is_empty() {
        bail!(
            "{}: no peer run of {workload}; run the peer with --save first",
            root.display()
        );
    }
    Ok(runs)
}

fn main() -> Result<()> {
    let root = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/peers".into()),
    );
    let pools = [1, 2].map(|t| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .expect("a rayon pool")
    });
    println!(
        "Peer: best of its runs (threads in brackets); 1 vs 1 = clip 1 thread / peer 1 thread."
    );
    println!();
    println!("| workload | operator | precision | peer 1 thr s | peer best s | clip 1 thr s | clip 2 thr s | 1 vs 1 | 2 vs best | peer dB | clip dB | clip - peer |");
    println!("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (workload, tv) in [("spc-pd", true), ("spc-fista-wavelet", false)] {
        let runs = peer_runs(&root, workload)?;
        let one = runs.iter().find(|r| r.1 == 1.0).map(|r| r.0);
        let (best_s, best_threads, p) = runs
            .iter()
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("at least one run");
        let (best_s, best_threads) = (*best_s, *best_threads);
        let n = (p.clean.len() as f64).sqrt().round() as usize;
        let peer_db = psnr(&p.peer_output, &p.clean);
        let one_text = one.map_or("-".to_string(), |s| format!("{s:.3}"));
        for (label, dense) in [("bit-packed codes", false), ("dense faer", true)] {
            for prec in ["f64", "f32"] {
                let mut clip = Vec::new();
                for pool in &pools {
                    clip.push(pool.install(|| match prec {
                        "f64" => run::<f64>(p, n, dense, tv),
                        _ => run::<f32>(p, n, dense, tv),
                    })?);
                }
                let (s1, s2) = (clip[0].0, clip[1].0);
                let db = psnr(&clip[1].1, &p.clean);
                let one_ratio = one.map_or("-".to_string(), |o| format!("{:.1}x", o / s1));
                println!(
                    "| {workload} | {label} | {prec} | {one_text} | {best_s:.3} ({best_threads}) | {s1:.4} | {s2:.4} | {one_ratio} | {:.1}x | {peer_db:.3} | {db:.3} | {:+.3} |",
                    best_s / s2,
                    db - peer_db
                );
            }
        }
    }
    Ok(())
}
