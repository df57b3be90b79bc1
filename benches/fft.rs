//! The FFT operators beside the bare rustfft transforms they contain, at 1 and 2 threads, in one
//! run: `cargo bench --bench fft`. Ids are `family/threads/precision/size/{operator,bare}`.
//!
//! "bare" is rustfft alone on contiguous lines (through `FftPlan`, the plain planned transform),
//! the floor an operator could reach: for every transformed axis, one `process_with_scratch`
//! over a whole array of lines of that axis's length (no gathers, no copy, no scale), split over
//! the same number of threads as the operator. The
//! `real` family times the real-input operator [`RealFft`] beside the complex [`Fft`] of the same
//! real data. `scaling` times the operators alone from 64^2 to 1024^2 and 64^3 to 256^3.

use std::hint::black_box;
use std::time::{Duration, Instant};

use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::transforms::*;
use clip_operators::{LinearOperator, RealScalar, Scalar};
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use num_complex::Complex;
use rayon::prelude::*;

type Group<'a> = BenchmarkGroup<'a, criterion::measurement::WallTime>;

/// Times `iters` calls of `f` inside `pool` (one `install` per sample, not per call).
fn timed_in<'a>(
    pool: &'a rayon::ThreadPool,
    mut f: impl FnMut() + Send + 'a,
) -> impl FnMut(u64) -> Duration + 'a {
    move |iters| {
        pool.install(|| {
            let start = Instant::now();
            for _ in 0..iters {
                f();
            }
            start.elapsed()
        })
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
}

/// One forward and one adjoint, or the forward alone.
fn apply<T: Scalar>(op: &dyn LinearOperator<T>, adjoint: bool) -> impl FnMut() + Send + '_ {
    let x: Vec<T> = random_vector(op.domain().len(), &mut seeded_rng(1));
    let mut y = vec![T::zero(); op.range().len()];
    let mut back = vec![T::zero(); op.domain().len()];
    let mut scratch = vec![T::zero(); op.scratch_len()];
    move || {
        op.apply(&mut y, black_box(&x), &mut scratch);
        if adjoint {
            op.apply_adjoint(&mut back, &y, &mut scratch);
        }
        black_box((&y, &back));
    }
}

/// The bare transforms of a DFT over every axis of `dims`: per axis, rustfft over a contiguous
/// array of lines of that length (forward, and the inverse too when `adjoint`), split into
/// `threads` chunks.
fn bare<R: RealScalar>(dims: &[usize], adjoint: bool, threads: usize) -> impl FnMut() + Send {
    let mut planner = FftPlanner::<R>::new();
    let mut plans = Vec::new();
    for &n in dims {
        plans.push(planner.forward(n));
        if adjoint {
            plans.push(planner.inverse(n));
        }
    }
    let total: usize = dims.iter().product();
    let mut a = vec![Complex::new(R::one(), R::zero()); total];
    let scratch_len = plans.iter().map(|p| p.scratch_len()).max().unwrap_or(0);
    let mut scratch = vec![Complex::new(R::zero(), R::zero()); threads * scratch_len.max(1)];
    move || {
        for p in &plans {
            let len = p.len();
            let chunk = (total / len).div_ceil(threads) * len;
            a.par_chunks_mut(chunk)
                .zip(scratch.par_chunks_mut(scratch_len.max(1)))
                .for_each(|(c, s)| p.process_with_scratch(c, s));
        }
        black_box(&a);
    }
}

fn pair<R: RealScalar>(g: &mut Group, pool: &rayon::ThreadPool, id: &str, dims: &[usize], adj: bool)
where
    Complex<R>: Scalar<Real = R>,
{
    let threads = pool.current_num_threads();
    let norm = if adj {
        FftNorm::Unitary
    } else {
        FftNorm::Unnormalised
    };
    // built inside the pool, so that its tasks are sized for that pool
    let op = pool
        .install(|| Fft::<R>::all_axes(dims.to_vec(), norm))
        .expect("an FFT");
    g.bench_function(format!("{id}/operator"), |b| {
        b.iter_custom(timed_in(pool, apply::<Complex<R>>(&op, adj)))
    });
    g.bench_function(format!("{id}/bare"), |b| {
        b.iter_custom(timed_in(pool, bare::<R>(dims, adj, threads)))
    });
}

fn dims_name(dims: &[usize]) -> String {
    dims.iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join("x")
}

fn bench_fft2d(c: &mut Criterion) {
    let mut g = c.benchmark_group("fft2d");
    for threads in [1, 2] {
        let p = pool(threads);
        let dims = [512, 512];
        let n = dims_name(&dims);
        pair::<f32>(
            &mut g,
            &p,
            &format!("{threads}thr/c32/{n}/fwd+adj"),
            &dims,
            true,
        );
        pair::<f64>(
            &mut g,
            &p,
            &format!("{threads}thr/c64/{n}/fwd+adj"),
            &dims,
            true,
        );
    }
    g.finish();
}

fn bench_fft3d(c: &mut Criterion) {
    let mut g = c.benchmark_group("fft3d");
    g.sample_size(10);
    for threads in [1, 2] {
        let p = pool(threads);
        for dims in [[128, 128, 512], [256, 256, 512]] {
            let n = dims_name(&dims);
            pair::<f32>(
                &mut g,
                &p,
                &format!("{threads}thr/c32/{n}/forward"),
                &dims,
                false,
            );
            pair::<f64>(
                &mut g,
                &p,
                &format!("{threads}thr/c64/{n}/forward"),
                &dims,
                false,
            );
        }
    }
    g.finish();
}

/// Two forward and two inverse 2-D FFTs of the padded grid: what a convolution's forward plus
/// adjoint contain.
fn bare_twice<R: RealScalar>(dims: &[usize], threads: usize) -> impl FnMut() + Send {
    let mut f = bare::<R>(dims, true, threads);
    move || {
        f();
        f();
    }
}

fn bench_conv(c: &mut Criterion) {
    let mut g = c.benchmark_group("conv2d_same_15x15");
    let k64: Vec<f64> = (0..225).map(|i| 1.0 / (1.0 + i as f64)).collect();
    let k32: Vec<f32> = k64.iter().map(|&v| v as f32).collect();
    for threads in [1, 2] {
        let p = pool(threads);
        let op32 = p
            .install(|| Convolution::new([512, 512], &k32, [15, 15], ConvMode::Same))
            .expect("a convolution");
        let op64 = p
            .install(|| Convolution::new([512, 512], &k64, [15, 15], ConvMode::Same))
            .expect("a convolution");
        let grid = op64.grid().dims().to_vec();
        let n = dims_name(&grid);
        g.bench_function(format!("{threads}thr/f32/512x512/operator"), |b| {
            b.iter_custom(timed_in(&p, apply::<f32>(&op32, true)))
        });
        g.bench_function(format!("{threads}thr/f32/512x512/bare-complex-{n}"), |b| {
            b.iter_custom(timed_in(&p, bare_twice::<f32>(&grid, threads)))
        });
        g.bench_function(format!("{threads}thr/f64/512x512/operator"), |b| {
            b.iter_custom(timed_in(&p, apply::<f64>(&op64, true)))
        });
        g.bench_function(format!("{threads}thr/f64/512x512/bare-complex-{n}"), |b| {
            b.iter_custom(timed_in(&p, bare_twice::<f64>(&grid, threads)))
        });
    }
    g.finish();
}

/// The real-input transform beside the complex one on the same (real) data: what a real volume
/// or a real convolution saves.
fn bench_real(c: &mut Criterion) {
    fn both<R: RealScalar>(
        g: &mut Group,
        p: &rayon::ThreadPool,
        id: &str,
        dims: &[usize],
        adj: bool,
    ) where
        Complex<R>: Scalar<Real = R>,
    {
        let norm = if adj {
            FftNorm::Unitary
        } else {
            FftNorm::Unnormalised
        };
        let real = p
            .install(|| RealFft::<R>::new(dims.to_vec(), norm))
            .expect("a real FFT");
        let complex = p
            .install(|| Fft::<R>::all_axes(dims.to_vec(), norm))
            .expect("an FFT");
        g.bench_function(format!("{id}/real"), |b| {
            b.iter_custom(timed_in(p, apply::<R>(&real, adj)))
        });
        g.bench_function(format!("{id}/complex"), |b| {
            b.iter_custom(timed_in(p, apply::<Complex<R>>(&complex, adj)))
        });
    }
    let mut g = c.benchmark_group("real");
    g.sample_size(10);
    for threads in [1, 2] {
        let p = pool(threads);
        both::<f32>(
            &mut g,
            &p,
            &format!("{threads}thr/f32/512x512/fwd+adj"),
            &[512, 512],
            true,
        );
        both::<f64>(
            &mut g,
            &p,
            &format!("{threads}thr/f64/512x512/fwd+adj"),
            &[512, 512],
            true,
        );
        let cube = [128, 128, 512];
        both::<f32>(
            &mut g,
            &p,
            &format!("{threads}thr/f32/128x128x512/forward"),
            &cube,
            false,
        );
        both::<f64>(
            &mut g,
            &p,
            &format!("{threads}thr/f64/128x128x512/forward"),
            &cube,
            false,
        );
    }
    g.finish();
}

fn bench_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("fft_scaling");
    g.sample_size(10);
    let p = pool(2);
    let sizes: Vec<Vec<usize>> = [64, 128, 256, 512, 1024]
        .iter()
        .map(|&n| vec![n, n])
        .chain([64, 128, 256].iter().map(|&n| vec![n, n, n]))
        .collect();
    for dims in sizes {
        let op = p
            .install(|| Fft::<f32>::all_axes(dims.clone(), FftNorm::Unitary))
            .expect("an FFT");
        g.bench_function(format!("2thr/c32/{}/fwd+adj", dims_name(&dims)), |b| {
            b.iter_custom(timed_in(&p, apply::<Complex<f32>>(&op, true)))
        });
    }
    g.finish();
}

fn criterion() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = bench_fft2d, bench_fft3d, bench_conv, bench_real, bench_scaling
}
criterion_main!(benches);
