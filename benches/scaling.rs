//! How cost grows with size: the ToF-CLIP lenslet kernels from 32^2 x 254 to 174^2 x 1016, and one
//! PDHG-TV iteration of the refocusing reconstruction from 64^2 to 1024^2 (the FFT operators'
//! scaling is `cargo bench --bench fft -- fft_scaling`). BENCHMARKS.md fits the exponent `p` of
//! `time ~ size^p` to these medians.
//!
//! `cargo bench --bench scaling`; ids are `family/precision/size/variant`. Run with
//! `RAYON_NUM_THREADS=1` for single-thread figures.
//!
//! One PDHG iteration is not timed alone (a solve also pays its setup and its final copies): the
//! group times solves of 10 and 40 iterations, and the per-iteration cost is their difference over
//! 30.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use clip::imaging::clip_camera::ClipCamera;
use clip::imaging::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use clip::imaging::scene::LayeredScene;
use clip::operators::embodiments::{LensletArray, PerTimeBin};
use clip::operators::testing::{random_vector, seeded_rng};
use clip::operators::LinearOperator;
use clip::solvers::Monitor;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

/// `(image side, time bins)`: the small test size, doublings, the prototype, and LIFT's size.
const LENSLET_SIZES: [(usize, usize); 5] =
    [(32, 254), (64, 508), (96, 762), (125, 1016), (174, 1016)];

/// The 7 measured lenslets on every bin of an `n x n x nt` cube (f32, time innermost).
fn lenslets(c: &mut Criterion) {
    for (n, nt) in LENSLET_SIZES {
        let op = PerTimeBin::new(Arc::new(LensletArray::<f32>::measured(n).unwrap()), nt).unwrap();
        let x: Vec<f32> = random_vector(op.domain().len(), &mut seeded_rng(1));
        let mut y = vec![0.0; op.range().len()];
        let mut back = vec![0.0; op.domain().len()];
        let mut scratch = vec![0.0; op.scratch_len()];
        let mut g = c.benchmark_group(format!("scaling/lenslet/f32/{n}x{n}x{nt}"));
        g.throughput(Throughput::Elements((n * n * nt) as u64));
        g.sample_size(20).measurement_time(Duration::from_secs(3));
        g.bench_function("forward", |b| {
            b.iter(|| op.apply(&mut y, black_box(&x), &mut scratch))
        });
        g.bench_function("adjoint", |b| {
            b.iter(|| op.apply_adjoint(&mut back, black_box(&y), &mut scratch))
        });
        g.finish();
    }
}

/// PDHG-TV on the `clip demo` camera refocused at 0.8 m, from its noiseless measurements of the
/// two-depth scene, for 10 and 40 iterations (no stopping test, no objective).
fn pdhg_tv(c: &mut Criterion) {
    for n in [64, 128, 256, 512, 1024] {
        let camera = ClipCamera::<f64>::demo_lenslets(n).unwrap();
        let model = camera.model(0.8).unwrap();
        let truth = LayeredScene::two_depths(n).unwrap().reference_image();
        let f = model.apply_alloc(&truth);
        let rec = Reconstructor::new(model, [n, n], None).unwrap();
        let mut g = c.benchmark_group(format!("scaling/pdhg_tv/f64/{n}x{n}"));
        g.sample_size(10)
            .measurement_time(Duration::from_secs(if n >= 512 { 8 } else { 3 }));
        for iters in [10, 40] {
            let p = ReconstructionParams {
                solver: SolverKind::Pdhg,
                prior: PriorKind::Tv,
                weight: 0.5,
                max_iter: iters,
                tol: 0.0,
            };
            g.bench_function(format!("iter{iters}"), |b| {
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
}

criterion_group!(benches, lenslets, pdhg_tv);
criterion_main!(benches);
