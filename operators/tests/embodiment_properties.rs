//! Property-based verification of every CLIP embodiment over its parameters: sizes 1..64, any
//! angle, shears larger than the image, depths at both ends of the range (down to millimetres and
//! up to infinity). Each case runs the full operator check (dot test, linearity, dirty-scratch
//! rerun, batched application, dense comparison when small) in f32 and f64.

use std::sync::Arc;

use clip_operators::embodiments::*;
use clip_operators::testing::{random_vector, seeded_rng, try_check_operator, CheckOptions};
use clip_operators::{LinearOperator, Scalar, SharedOperator};
use proptest::prelude::*;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 64,
        ..ProptestConfig::default()
    }
}

fn passes<T: Scalar, L: LinearOperator<T>>(op: &L) -> Result<(), TestCaseError> {
    let options = CheckOptions {
        trials: 2,
        dense_limit: 1 << 14,
        ..CheckOptions::default()
    };
    try_check_operator(op, &options)
        .map(|_| ())
        .map_err(|e| TestCaseError::fail(e.to_string()))
}

fn fov(circle: bool) -> FieldOfView {
    if circle {
        FieldOfView::InscribedCircle
    } else {
        FieldOfView::Full
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn lenslet_arrays(ny in 1usize..64, nx in 1usize..64, det in 1usize..96,
                      angles in prop::collection::vec(-720.0f64..720.0, 1..8), circle in any::<bool>()) {
        passes(&LensletArray::<f64>::new([ny, nx], &angles, det, fov(circle)).unwrap())?;
        passes(&LensletArray::<f32>::new([ny, nx], &angles, det, fov(circle)).unwrap())?;
        passes(&LensletProjection::<f32>::new([ny, nx], angles[0], det, fov(circle)).unwrap())?;
        // The large-batch kernels (paired-pixel stencils, chunks of 64 bins) on short cubes.
        let small = LensletArray::<f64>::new([ny.min(24), nx.min(24)], &angles, det, fov(circle)).unwrap();
        passes(&PerTimeBin::new(Arc::new(small), 17 + (ny + nx) % 60).unwrap())?;
    }

    #[test]
    fn shears(ny in 1usize..64, nx in 1usize..64, dy in -200.0f64..200.0, dx in -200.0f64..200.0) {
        passes(&BilinearShear::<f64>::new([ny, nx], [dy, dx]).unwrap())?;
        passes(&BilinearShear::<f32>::new([ny, nx], [dy, dx]).unwrap())?;
        passes(&FourierShear::<f64>::new([ny.min(40), nx.min(40)], [dy, dx]).unwrap())?;
        passes(&FourierShear::<f32>::new([ny.min(40), nx.min(40)], [dy, dx]).unwrap())?;
    }

    #[test]
    fn single_pixel_codes(ny in 1usize..64, nx in 1usize..64, m in 1usize..40, signed in any::<bool>(),
                          seed in any::<u64>(), view in 0u64..16) {
        let kind = if signed { CodeKind::PlusMinusOne } else { CodeKind::ZeroOne };
        passes(&SinglePixel::<f64>::new([ny, nx], m, kind, seed, view).unwrap())?;
        passes(&SinglePixel::<f32>::new([ny, nx], m, kind, seed, view).unwrap())?;
    }

    #[test]
    fn hadamard_patterns(ny in 1usize..40, nx in 1usize..40, picks in prop::collection::vec(any::<u32>(), 1..30)) {
        let padded = (ny * nx).next_power_of_two();
        let mut rows: Vec<usize> = picks.iter().map(|&r| r as usize % padded).collect();
        rows.dedup();
        passes(&HadamardPatterns::<f64>::new([ny, nx], rows.clone()).unwrap())?;
        passes(&HadamardPatterns::<f32>::new([ny, nx], rows).unwrap())?;
    }

    #[test]
    fn diffusers(ny in 1usize..24, nx in 1usize..24, nz in 1usize..4, ky in 1usize..30, kx in 1usize..30,
                 wy in 0.0f64..1.0, wx in 0.0f64..1.0, seed in any::<u64>()) {
        let sensor = [((ny as f64 * wy) as usize).max(1), ((nx as f64 * wx) as usize).max(1)];
        let offset = [(ny - sensor[0]) / 2, (nx - sensor[1]) / 3];
        let h64: Vec<f64> = random_vector(nz * ky * kx, &mut seeded_rng(seed));
        let h32: Vec<f32> = random_vector(nz * ky * kx, &mut seeded_rng(seed));
        passes(&Diffuser::new([ny, nx], &h64, [nz, ky, kx], offset, sensor).unwrap())?;
        passes(&Diffuser::new([ny, nx], &h32, [nz, ky, kx], offset, sensor).unwrap())?;
    }

    #[test]
    fn camera_arrays(ny in 1usize..40, nx in 1usize..40, gy in 1usize..4, gx in 1usize..4,
                     fy in 0.1f64..1.0, fx in 0.1f64..1.0, m in 1usize..8, seed in any::<u64>()) {
        let window = [((ny as f64 * fy) as usize).max(1), ((nx as f64 * fx) as usize).max(1)];
        let a = CameraArray::<f64>::with_random_codes([ny, nx], [gy, gx], window, m, CodeKind::ZeroOne, seed).unwrap();
        passes(&a)?;
        let b = CameraArray::<f32>::with_random_codes([ny, nx], [gy, gx], window, m, CodeKind::PlusMinusOne, seed).unwrap();
        passes(&b)?;
    }

    #[test]
    fn refocus_models(n in 1usize..24, views in 1usize..8, log_depth in -3.0f64..6.0, far in any::<bool>(),
                      fourier in any::<bool>(), lenslets in any::<bool>(), seed in any::<u64>()) {
        // f = 25 mm, pitch 10 um, 15 mm spacing, focused at 0.5 m: a 1 mm depth shears by ~37000 px.
        let geometry = ViewGeometry::linear(views, 0.015, 0.025, 1e-5, 0.5).unwrap();
        let depth = if far { f64::INFINITY } else { 10f64.powf(log_depth) };
        let kind = if fourier { ShearKind::Fourier } else { ShearKind::Bilinear };
        let make = |k: usize| -> SharedOperator<f64> {
            if lenslets {
                Arc::new(LensletProjection::new([n, n], 90.0 - MEASURED_LENSLET_ANGLES_DEG[k % 7], n, FieldOfView::Full).unwrap())
            } else {
                Arc::new(SinglePixel::new([n, n], 7, CodeKind::ZeroOne, seed, k as u64).unwrap())
            }
        };
        let model = refocus_model((0..views).map(make).collect(), &geometry, [n, n], depth, kind).unwrap();
        passes(&model)?;
        let lf = light_field_model::<f64>((0..views).map(make).collect()).unwrap();
        passes(&lf)?;
    }

    #[test]
    fn time_of_flight(n in 1usize..20, nt in 1usize..90, taps in 1usize..80, start in 0.0f64..1.0,
                      len in 0.0f64..1.0, seed in any::<u64>()) {
        let tof = PerTimeBin::new(Arc::new(LensletArray::<f32>::measured(n).unwrap()), nt).unwrap();
        passes(&tof)?;
        let k: Vec<f64> = random_vector(taps, &mut seeded_rng(seed));
        passes(&TemporalResponse::new([n, nt], &k, taps / 3).unwrap())?;
        let t0 = (start * nt as f64) as usize % nt;
        let t1 = (t0 + 1 + (len * (nt - t0) as f64) as usize).min(nt);
        passes(&TimeGate::<f64>::window([n, 2, nt], t0, t1).unwrap())?;
        passes(&TimeGain::<f32>::range_power([n, nt], 1e-11, 5e-11, 2.0).unwrap())?;
    }
}
