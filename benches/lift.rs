//! Criterion benchmark of the LIFT wall cube on the measured LetterN snapshot: 30 FISTA
//! iterations of LIFT's objective on the 174 x 174 x 1016 problem, with the bins gated from the
//! data (305 solved) and ungated (all 1016), in f32 and f64, with the default footprint projector
//! (and the linear splat, gated f32); plus the rectify-and-cut stage.
//!
//! `cargo bench --bench lift` (reads `../shared/data/lift`, or `CLIP_DATA_DIR`; prints why and
//! does nothing when the data are absent). Compare with LIFT's own code under Octave:
//! `imaging/tests/data/lift_octave/make_lift_octave_fixtures.m ... full` writes its timings.

use std::hint::black_box;

use std::time::Duration;

use clip_imaging::lift::{
    measure, solve_wall_cube, BinSelection, LiftSnapshot, Precision, StreakSidecar, WallCubeParams,
};
use clip_imaging::polyphase_resample::FilterDesign;
use clip_operators::embodiments::Projector;
use criterion::{criterion_group, criterion_main, Criterion};

fn wall_cube(c: &mut Criterion) {
    let Some(nlos) = clip_imaging::measured_data::measured_data("lift/nlos") else {
        return;
    };
    let snap = LiftSnapshot::read(&nlos.join("raw_data_LetterN.mat"), None).unwrap();
    let sidecar = StreakSidecar::read(&nlos.join("raw_data_LetterN.streak_tform.json")).unwrap();
    let t = sidecar.transform("streak_tform").unwrap();
    let mut g = c.benchmark_group("lift/LetterN");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("rectify_and_cut", |b| {
        b.iter(|| measure(black_box(&snap), t, None, None, FilterDesign::Matlab).unwrap())
    });
    let (m, _) = measure(&snap, t, None, None, FilterDesign::Matlab).unwrap();
    for (precision, pname) in [(Precision::F32, "f32"), (Precision::F64, "f64")] {
        for (bins, bname) in [
            (BinSelection::Auto, "gated"),
            (BinSelection::All, "all_bins"),
        ] {
            let params = WallCubeParams {
                precision,
                bins,
                ..WallCubeParams::default()
            };
            g.bench_function(format!("fista30/{pname}/{bname}"), |b| {
                b.iter(|| solve_wall_cube(black_box(&m), &params, &mut |_| {}).unwrap())
            });
        }
    }
    // The linear splat beside the default footprint projector, gated f32.
    let params = WallCubeParams {
        projector: Projector::Linear,
        ..WallCubeParams::default()
    };
    g.bench_function("fista30/f32/gated/linear", |b| {
        b.iter(|| solve_wall_cube(black_box(&m), &params, &mut |_| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, wall_cube);
criterion_main!(benches);
