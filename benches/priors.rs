//! Criterion benchmarks of the priors beside their Python peers (`peers.py run tv200`, `run tv`,
//! `run wavelet-visushrink`, `run bm3d256`, `run bm3d512`).
//!
//! `cargo bench --bench priors`; ids are `family/precision/size/variant`.

use std::hint::black_box;
use std::time::Duration;

use clip::operators::transforms::Wavelet;
use clip::priors::{
    Bm3d, Denoiser, ThresholdKind, TotalVariation, TvNorm, TvParams, TvSolver, WaveletShrinkage,
};
use clip_operators::testing::{random_vector, seeded_rng};
use criterion::{criterion_group, criterion_main, Criterion};

fn tv(c: &mut Criterion) {
    let n = 512;
    // A piecewise-constant image plus 0.1 Gaussian-like noise (the peer uses camera + 0.1 N(0,1)).
    let noise: Vec<f64> = random_vector(n * n, &mut seeded_rng(1));
    let f: Vec<f64> = (0..n * n)
        .map(|p| {
            let (i, j) = (p / n, p % n);
            let base = if (i / 64 + j / 64) % 2 == 0 { 0.8 } else { 0.2 };
            base + 0.17 * noise[p]
        })
        .collect();
    let op = TotalVariation::new([n, n], 1.0, TvNorm::Isotropic).unwrap();
    let mut out = vec![0.0; n * n];
    let mut g = c.benchmark_group(format!("tv/f64/{n}x{n}"));
    g.sample_size(10).measurement_time(Duration::from_secs(6));
    for (name, params) in [
        (
            "chambolle_200_iterations",
            TvParams {
                solver: TvSolver::Chambolle { eps: 0.0 },
                max_iter: 200,
            },
        ),
        ("chambolle_default_stop", TvParams::default()),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| op.solve(&mut out, black_box(&f), 0.1, &params).unwrap())
        });
    }
    g.finish();
}

fn visushrink(c: &mut Criterion) {
    let n = 512;
    let f: Vec<f64> = random_vector(n * n, &mut seeded_rng(2));
    let op = WaveletShrinkage::new([n, n], Wavelet::Db4, 4, ThresholdKind::Soft, 1.0).unwrap();
    let mut out = vec![0.0; n * n];
    let mut g = c.benchmark_group(format!("wavelet_shrinkage/f64/{n}x{n}"));
    g.sample_size(20);
    g.bench_function("visushrink_db4_level4", |b| {
        b.iter(|| op.denoise(&mut out, black_box(&f), 0.1).unwrap())
    });
    g.finish();
}

fn bm3d(c: &mut Criterion) {
    // Both stages, 'np' defaults, sigma 25/255 on a piecewise-constant image plus noise (the
    // peer, `peers.py run bm3d256`, uses the camera crop; the cost depends on the content only
    // through the early exits of block matching).
    for n in [256, 512] {
        let noise: Vec<f64> = random_vector(n * n, &mut seeded_rng(3));
        let f: Vec<f64> = (0..n * n)
            .map(|p| {
                let (i, j) = (p / n, p % n);
                let base = if (i / 32 + j / 48) % 2 == 0 { 0.7 } else { 0.3 };
                base + 0.17 * noise[p]
            })
            .collect();
        let op = Bm3d::new([n, n]).unwrap();
        let mut out = vec![0.0; n * n];
        let mut g = c.benchmark_group(format!("bm3d/f64/{n}x{n}"));
        g.sample_size(10).measurement_time(Duration::from_secs(10));
        g.bench_function("both_stages_sigma25", |b| {
            b.iter(|| op.denoise(&mut out, black_box(&f), 25.0 / 255.0).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, tv, visushrink, bm3d);
criterion_main!(benches);
