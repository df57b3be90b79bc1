//! Criterion benchmarks of the CLIP embodiments on their published sizes, beside this machine's
//! memory bandwidth (the floor of a pass that reads the cube once and writes the measurements once).
//!
//! `cargo bench --bench embodiments`; ids are `family/precision/size[/direction]`. Run with
//! `RAYON_NUM_THREADS=1` for single-thread figures.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use clip_operators::embodiments::{
    covering_detectors, measured_thetas_deg, FieldOfView, LensletArray, PerTimeBin, Projector,
};
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::{LinearOperator, Scalar};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rayon::prelude::*;

const N: usize = 125;
const NT: usize = 1016;

/// The ToF-CLIP camera with each projector (`/linear`, `/footprint`: the footprint's one more bin
/// per pixel, side by side with the linear splat in one run).
fn tof_clip<T: Scalar>(c: &mut Criterion) {
    for (name, projector) in [
        ("linear", Projector::Linear),
        ("footprint", Projector::Footprint),
    ] {
        let array = LensletArray::<T>::with_projector(
            [N, N],
            &measured_thetas_deg(),
            N,
            FieldOfView::InscribedCircle,
            projector,
        )
        .unwrap();
        let op = PerTimeBin::new(Arc::new(array), NT).unwrap();
        let x: Vec<T> = random_vector(op.domain().len(), &mut seeded_rng(1));
        let mut y = vec![T::zero(); op.range().len()];
        let mut back = vec![T::zero(); op.domain().len()];
        let mut scratch = vec![T::zero(); op.scratch_len()];
        let mut g = c.benchmark_group(format!("tof_clip/{}/{N}x{N}x{NT}x7/{name}", T::NAME));
        g.sample_size(20).measurement_time(Duration::from_secs(4));
        g.bench_function("forward", |b| {
            b.iter(|| op.apply(&mut y, black_box(&x), &mut scratch))
        });
        g.bench_function("adjoint", |b| {
            b.iter(|| op.apply_adjoint(&mut back, black_box(&y), &mut scratch))
        });
        g.bench_function("forward+adjoint", |b| {
            b.iter(|| {
                op.apply(&mut y, black_box(&x), &mut scratch);
                op.apply_adjoint(&mut back, &y, &mut scratch);
            })
        });
        g.finish();
    }
}

/// The 7-angle projection of 1016 slices as scikit-image computes it (`circle=False`, 177 bins),
/// for the side-by-side comparison with `peers.py run radon7`.
fn radon7(c: &mut Criterion) {
    let det = covering_detectors(N, N);
    let mut g = c.benchmark_group(format!("radon7/f64/{NT}x{N}x{N}->{det}x7"));
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    for (name, projector) in [
        ("footprint", Projector::Footprint),
        ("linear", Projector::Linear),
    ] {
        let array = LensletArray::<f64>::with_projector(
            [N, N],
            &measured_thetas_deg(),
            det,
            FieldOfView::Full,
            projector,
        )
        .unwrap();
        let op = PerTimeBin::new(Arc::new(array), NT).unwrap();
        let x: Vec<f64> = random_vector(op.domain().len(), &mut seeded_rng(2));
        let mut y = vec![0.0; op.range().len()];
        let mut scratch = vec![0.0; op.scratch_len()];
        g.bench_function(format!("forward/{name}"), |b| {
            b.iter(|| op.apply(&mut y, black_box(&x), &mut scratch))
        });
    }
    g.finish();
}

/// A sum with 8 independent lanes, so the read is not bound by one add chain.
fn lane_sum(s: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    for c in s.chunks_exact(8) {
        for (a, &v) in acc.iter_mut().zip(c) {
            *a += v;
        }
    }
    acc.iter().sum::<f64>() + s.chunks_exact(8).remainder().iter().sum::<f64>()
}

/// Memory bandwidth: a parallel copy of 256 MB (count read + write), and a parallel read-only sum.
fn bandwidth(c: &mut Criterion) {
    let n = 32 << 20; // f64 elements: 256 MB
    let src: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let mut dst = vec![0.0f64; n];
    let mut g = c.benchmark_group("bandwidth/256MB");
    g.sample_size(20).measurement_time(Duration::from_secs(4));
    g.throughput(Throughput::Bytes(2 * 8 * n as u64));
    g.bench_function("copy", |b| {
        b.iter(|| {
            dst.par_chunks_mut(1 << 16)
                .zip(src.par_chunks(1 << 16))
                .for_each(|(d, s)| d.copy_from_slice(s));
            black_box(&dst);
        })
    });
    g.throughput(Throughput::Bytes(8 * n as u64));
    g.bench_function("read", |b| {
        b.iter(|| black_box(src.par_chunks(1 << 16).map(lane_sum).sum::<f64>()))
    });
    g.finish();
}

criterion_group!(benches, tof_clip::<f32>, tof_clip::<f64>, radon7, bandwidth);
criterion_main!(benches);
