//! Criterion benchmarks of the NLOS reconstructions at the sizes of issue 16:
//!
//! - `lct` and `fk` on a 64 x 64 x 512 confocal scan (padded 2x inside), the peer's synthetic
//!   transient (`../shared/peers`, workload `fk`: three points, 32 ps bins, half-width 0.5 m),
//!   rebuilt here with the peer's formula. `lct/plan+apply` includes the Wiener filter's
//!   construction, `lct/apply` reuses it (a video or a sweep pays it once).
//! - `hybrid` and `rsd` at the LIFT size are measured by `clip nlos` on the real wall cube
//!   (seconds in its report.json; too slow for criterion's repetitions).
//!
//! `cargo bench --bench nlos`. The peer in the same sitting:
//! `$PY ../shared/peers/peers.py run fk` (and `fk-lerp`).

use std::hint::black_box;
use std::time::Duration;

use clip_imaging::nlos::{ConfocalScan, FkMigration, LctParams, LightConeTransform};
use criterion::{criterion_group, criterion_main, Criterion};

/// The peer's `fk_synth`: each point adds `a / r^4` at bin `round(2 r / c / bin)` of every wall
/// point, wall `linspace(-0.5, 0.5, 64)^2`.
fn peer_scan() -> ConfocalScan {
    let (m, n, width, bin) = (512usize, 64usize, 0.5, 32e-12);
    let points = [
        (0.1, -0.15, 1.0, 1.0),
        (-0.2, 0.2, 1.4, 0.7),
        (0.0, 0.0, 0.7, 0.5),
    ];
    let wall: Vec<f64> = (0..n)
        .map(|i| -width + 2.0 * width * i as f64 / (n - 1) as f64)
        .collect();
    let mut data = vec![0.0; n * n * m];
    for &(xs, ys, zs, a) in &points {
        for iy in 0..n {
            for ix in 0..n {
                let r: f64 = ((wall[ix] - xs).powi(2) + (wall[iy] - ys).powi(2) + zs * zs).sqrt();
                let b = (2.0 * r / clip_operators::physics::ROUNDED_SPEED_OF_LIGHT / bin).round()
                    as usize;
                if b < m {
                    data[(iy * n + ix) * m + b] += a / r.powi(4);
                }
            }
        }
    }
    ConfocalScan::new(data, n, m, width, bin).expect("valid scan")
}

fn confocal(c: &mut Criterion) {
    let scan = peer_scan();
    let mut g = c.benchmark_group("nlos_64x64x512");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("fk", |b| {
        b.iter(|| {
            FkMigration::for_scan(&scan)
                .reconstruct(black_box(&scan))
                .unwrap()
        })
    });
    g.bench_function("lct/plan+apply", |b| {
        b.iter(|| {
            LightConeTransform::for_scan(&scan, LctParams::default())
                .unwrap()
                .reconstruct(black_box(&scan))
                .unwrap()
        })
    });
    let lct = LightConeTransform::for_scan(&scan, LctParams::default()).unwrap();
    g.bench_function("lct/apply", |b| {
        b.iter(|| lct.reconstruct(black_box(&scan)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, confocal);
criterion_main!(benches);
