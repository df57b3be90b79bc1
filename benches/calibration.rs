//! Criterion benchmark of `calibrate` (Zhang: homographies, closed form, Levenberg-Marquardt) on
//! the corner files of the OpenCV fixture: `standard` (640 x 480, 14 views of 54 corners) and
//! `wide` (1280 x 960, 20 views of 88 corners).
//!
//! `cargo bench --bench calibration`. The peer on the same corners, in the same sitting:
//! `PY=$(bash imaging/tests/data/opencv_calibration/setup_opencv.sh | tail -n 1);
//! $PY benches/calibration_peer.py` (OpenCV's `calibrateCamera`, median of 30 calls).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use clip_imaging::calibration::{calibrate, read_corner_file, CalibrationParams};
use criterion::{criterion_group, criterion_main, Criterion};

fn zhang(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("imaging/tests/data/opencv_calibration");
    let mut g = c.benchmark_group("calibration");
    g.sample_size(30).measurement_time(Duration::from_secs(5));
    for case in ["standard", "wide"] {
        let file = read_corner_file(&dir.join(format!("{case}.corners.json"))).unwrap();
        let params = CalibrationParams::default();
        g.bench_function(case, |b| {
            b.iter(|| calibrate(black_box(&file.views), file.image_size, &params).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, zhang);
criterion_main!(benches);
