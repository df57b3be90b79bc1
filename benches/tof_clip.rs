//! Criterion benchmark of the ToF-CLIP pipeline at the prototype's size (7 views x 125 pixels x
//! 1016 bins) on the built-in boxes scene: the simulation (ray tracing, 3 x 3 sub-rays per
//! pixel), the adjoint fast path and the iterative solve (PDHG with non-negative TV, 40
//! iterations per group of bins) in f32, and the iterative solve in f64.
//!
//! `cargo bench --bench tof_clip`.

use std::hint::black_box;
use std::time::Duration;

use clip_imaging::noise::SensorNoise;
use clip_imaging::tof_clip::{
    reconstruct_tof, simulate_snapshot, Rendering, TofClipCamera, TofMethod,
    TofReconstructionParams, TofScene,
};
use criterion::{criterion_group, criterion_main, Criterion};

fn tof_clip(c: &mut Criterion) {
    let camera = TofClipCamera::prototype(125).unwrap();
    let setup = TofScene::Boxes.build(&camera).unwrap();
    let cam = &setup.camera;
    let mut snapshot = simulate_snapshot(cam, &setup.scene, &Rendering::default()).unwrap();
    SensorNoise::new(1.0, 0.5).unwrap().apply(&mut snapshot, 1);
    let mut g = c.benchmark_group("tof_clip/boxes_125x125x1016");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("simulate", |b| {
        b.iter(|| simulate_snapshot(black_box(cam), &setup.scene, &Rendering::default()).unwrap())
    });
    let adjoint = TofReconstructionParams {
        method: TofMethod::Adjoint,
        ..Default::default()
    };
    g.bench_function("adjoint_f32", |b| {
        b.iter(|| reconstruct_tof::<f32>(black_box(&snapshot), cam, &adjoint).unwrap())
    });
    let iterative = TofReconstructionParams::default();
    g.bench_function("iterative_f32", |b| {
        b.iter(|| reconstruct_tof::<f32>(black_box(&snapshot), cam, &iterative).unwrap())
    });
    g.bench_function("iterative_f64", |b| {
        b.iter(|| reconstruct_tof::<f64>(black_box(&snapshot), cam, &iterative).unwrap())
    });
    g.finish();
}

criterion_group!(benches, tof_clip);
criterion_main!(benches);
