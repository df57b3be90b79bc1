//! Criterion benchmarks of the solvers on the trade-off problems (the peers' side is
//! `peers.py run spc-pd` / `spc-fista-wavelet` and `examples/spc_compare.rs`).
//!
//! `cargo bench --bench solvers`; ids are `family/precision/size/variant`.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use clip::imaging::clip_camera::ClipCamera;
use clip::imaging::noise::SensorNoise;
use clip::imaging::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use clip::imaging::scene::LayeredScene;
use clip::operators::embodiments::{CodeKind, SinglePixel};
use clip::operators::{LinearOperator, SharedOperator};
use clip::solvers::Monitor;
use criterion::{criterion_group, criterion_main, Criterion};

fn refocus(c: &mut Criterion) {
    let n = 128;
    let scene = LayeredScene::two_depths(n).unwrap().flattened(0.8).unwrap();
    let camera = ClipCamera::<f64>::demo_lenslets(n).unwrap();
    let f = camera
        .simulate(&scene, &SensorNoise::new(50.0, 5.0).unwrap(), 11)
        .unwrap();
    let rec = Reconstructor::new(camera.model(0.8).unwrap(), [n, n], None).unwrap();
    let mut g = c.benchmark_group(format!("refocus/f64/{n}x{n}"));
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("adjoint", |b| {
        b.iter(|| black_box(rec.adjoint_estimate(&f)))
    });
    for (name, solver, prior, iters) in [
        ("pdhg_tv_100", SolverKind::Pdhg, PriorKind::Tv, 100),
        ("fista_tv_100", SolverKind::Fista, PriorKind::Tv, 100),
        (
            "fista_wavelet_100",
            SolverKind::Fista,
            PriorKind::Wavelet,
            100,
        ),
        ("admm_tv_30", SolverKind::Admm, PriorKind::Tv, 30),
    ] {
        let p = ReconstructionParams {
            solver,
            prior,
            weight: 0.5,
            max_iter: iters,
            tol: 0.0,
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    rec.solve(&f, &p, None, &mut Monitor::new().objective_every(0))
                        .unwrap(),
                )
            })
        });
    }
    g.finish();
}

fn single_pixel(c: &mut Criterion) {
    let n = 64;
    let truth = LayeredScene::two_depths(n).unwrap().reference_image();
    let op64: SharedOperator<f64> =
        Arc::new(SinglePixel::<f64>::new([n, n], n * n / 4, CodeKind::PlusMinusOne, 1, 0).unwrap());
    let f = op64.apply_alloc(&truth);
    let mut g = c.benchmark_group(format!("single_pixel/f64/{n}x{n}"));
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    let mut out = vec![0.0; n * n / 4];
    let mut back = vec![0.0; n * n];
    g.bench_function("apply", |b| {
        b.iter(|| op64.apply(black_box(&mut out), &truth, &mut []))
    });
    g.bench_function("apply_adjoint", |b| {
        b.iter(|| op64.apply_adjoint(black_box(&mut back), &f, &mut []))
    });
    let rec = Reconstructor::new(op64.clone(), [n, n], None).unwrap();
    for (name, solver, prior, weight) in [
        ("pdhg_tv_200", SolverKind::Pdhg, PriorKind::Tv, 1.0),
        (
            "fista_wavelet_200",
            SolverKind::Fista,
            PriorKind::Wavelet,
            50.0,
        ),
    ] {
        let p = ReconstructionParams {
            solver,
            prior,
            weight,
            max_iter: 200,
            tol: 0.0,
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    rec.solve(&f, &p, None, &mut Monitor::new().objective_every(0))
                        .unwrap(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, refocus, single_pixel);
criterion_main!(benches);
