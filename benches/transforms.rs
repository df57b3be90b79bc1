//! Criterion benchmarks of the transforms (forward + adjoint per iteration), the figures compared
//! with the peers. The FFT operators beside the bare rustfft transforms they contain, at 1 and 2
//! threads, are in `benches/fft.rs`.
//!
//! `cargo bench --bench transforms`; ids are `family/precision/size[/variant]`. Run with
//! `RAYON_NUM_THREADS=1` for single-thread figures.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::transforms::*;
use clip_operators::{LinearOperator, Scalar};
use criterion::{criterion_group, criterion_main, Criterion};
use num_complex::Complex;

fn fwd_adj<T: Scalar>(op: &dyn LinearOperator<T>) -> impl FnMut() + '_ {
    let x: Vec<T> = random_vector(op.domain().len(), &mut seeded_rng(1));
    let mut y = vec![T::zero(); op.range().len()];
    let mut back = vec![T::zero(); op.domain().len()];
    let mut scratch = vec![T::zero(); op.scratch_len()];
    move || {
        op.apply(&mut y, black_box(&x), &mut scratch);
        op.apply_adjoint(&mut back, &y, &mut scratch);
        black_box(&back);
    }
}

fn bench_fft(c: &mut Criterion) {
    let mut g = c.benchmark_group("fft2d");
    let n = 512;
    let f32op = Fft::<f32>::all_axes([n, n], FftNorm::Unitary).unwrap();
    let f64op = Fft::<f64>::all_axes([n, n], FftNorm::Unitary).unwrap();
    g.bench_function("c32/512x512", |b| b.iter(fwd_adj::<Complex<f32>>(&f32op)));
    g.bench_function("c64/512x512", |b| b.iter(fwd_adj::<Complex<f64>>(&f64op)));
    g.finish();
    let mut g = c.benchmark_group("fft3d");
    let cube = [128, 128, 512];
    let op = Fft::<f32>::all_axes(cube, FftNorm::Unnormalised).unwrap();
    let x: Vec<Complex<f32>> = random_vector(op.domain().len(), &mut seeded_rng(1));
    let mut y = vec![Complex::new(0.0, 0.0); op.range().len()];
    let mut scratch = vec![Complex::new(0.0, 0.0); op.scratch_len()];
    g.bench_function("c32/128x128x512/forward", |b| {
        b.iter(|| op.apply(&mut y, black_box(&x), &mut scratch))
    });
    g.finish();
}

fn bench_conv(c: &mut Criterion) {
    let mut g = c.benchmark_group("conv2d_same_15x15");
    let n = 512;
    let k64: Vec<f64> = gauss(15, 3.0);
    let k32: Vec<f32> = k64.iter().map(|&v| v as f32).collect();
    let op32 = Convolution::new([n, n], &k32, [15, 15], ConvMode::Same).unwrap();
    let op64 = Convolution::new([n, n], &k64, [15, 15], ConvMode::Same).unwrap();
    g.bench_function("f32/512x512", |b| b.iter(fwd_adj::<f32>(&op32)));
    g.bench_function("f64/512x512", |b| b.iter(fwd_adj::<f64>(&op64)));
    g.finish();
}

fn gauss(n: usize, s: f64) -> Vec<f64> {
    let c = (n / 2) as f64;
    let mut k: Vec<f64> = (0..n * n)
        .map(|i| {
            let (y, x) = ((i / n) as f64 - c, (i % n) as f64 - c);
            (-(x * x + y * y) / (2.0 * s * s)).exp()
        })
        .collect();
    let sum: f64 = k.iter().sum();
    k.iter_mut().for_each(|v| *v /= sum);
    k
}

fn bench_gradient(c: &mut Criterion) {
    let mut g = c.benchmark_group("gradient");
    let op = Gradient::new([512, 512], Boundary::Neumann).unwrap();
    g.bench_function("f32/512x512", |b| b.iter(fwd_adj::<f32>(&op)));
    g.bench_function("f64/512x512", |b| b.iter(fwd_adj::<f64>(&op)));
    g.finish();
}

fn bench_wavelet(c: &mut Criterion) {
    let mut g = c.benchmark_group("wavelet_db4_l4");
    let w32 = Arc::new(WaveletTransform::<f32>::new([512, 512], Wavelet::Db4, 4).unwrap());
    let w64 = Arc::new(WaveletTransform::<f64>::new([512, 512], Wavelet::Db4, 4).unwrap());
    g.bench_function("f32/512x512", |b| b.iter(fwd_adj::<f32>(&*w32)));
    g.bench_function("f64/512x512", |b| b.iter(fwd_adj::<f64>(&*w64)));
    g.finish();
}

fn criterion() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = bench_fft, bench_conv, bench_gradient, bench_wavelet
}
criterion_main!(benches);
