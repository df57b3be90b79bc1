//! Diffuser and camera-array embodiments against direct sums, and the caustic PSF generator.

use std::sync::Arc;

use clip_operators::analysis::to_dense;
use clip_operators::embodiments::{
    caustic_psf, ArrayCamera, CameraArray, CausticParams, CodeKind, Diffuser, SinglePixel,
};
use clip_operators::testing::{check_operator, random_vector, seeded_rng};
use clip_operators::{LinearOperator, SharedOperator};

/// `crop(sum_z h_z * x_z)` by direct loops, the kernel centred at `k/2`, zero outside.
fn direct_diffuser(
    x: &[f64],
    h: &[f64],
    (nz, ny, nx): (usize, usize, usize),
    (ky, kx): (usize, usize),
    offset: [usize; 2],
    sensor: [usize; 2],
) -> Vec<f64> {
    let mut full = vec![0.0; ny * nx];
    for z in 0..nz {
        for i in 0..ny {
            for j in 0..nx {
                let mut acc = 0.0;
                for a in 0..ky {
                    for b in 0..kx {
                        let (si, sj) = (
                            i as i64 + (ky / 2) as i64 - a as i64,
                            j as i64 + (kx / 2) as i64 - b as i64,
                        );
                        if (0..ny as i64).contains(&si) && (0..nx as i64).contains(&sj) {
                            acc += h[(z * ky + a) * kx + b]
                                * x[(z * ny + si as usize) * nx + sj as usize];
                        }
                    }
                }
                full[i * nx + j] += acc;
            }
        }
    }
    let mut out = Vec::new();
    for i in 0..sensor[0] {
        for j in 0..sensor[1] {
            out.push(full[(offset[0] + i) * nx + offset[1] + j]);
        }
    }
    out
}

#[test]
fn the_diffuser_equals_the_direct_sum_over_depth_planes() {
    let (nz, ny, nx, ky, kx) = (3, 12, 10, 7, 5);
    let h: Vec<f64> = random_vector(nz * ky * kx, &mut seeded_rng(1));
    let x: Vec<f64> = random_vector(nz * ny * nx, &mut seeded_rng(2));
    let (offset, sensor) = ([2, 1], [8, 7]);
    let op = Diffuser::new([ny, nx], &h, [nz, ky, kx], offset, sensor).unwrap();
    assert_eq!(op.domain().dims(), &[nz, ny, nx]);
    assert_eq!(op.range().dims(), &[8, 7]);
    let expect = direct_diffuser(&x, &h, (nz, ny, nx), (ky, kx), offset, sensor);
    for (u, v) in op.apply_alloc(&x).iter().zip(&expect) {
        assert!((u - v).abs() < 1e-12);
    }
    check_operator(&op);
    let h32: Vec<f32> = random_vector(ky * kx, &mut seeded_rng(3));
    check_operator(&Diffuser::new([ny, nx], &h32, [1, ky, kx], [0, 0], [ny, nx]).unwrap());
    // A PSF wider than the image.
    let wide: Vec<f64> = random_vector(2 * 25 * 31, &mut seeded_rng(4));
    check_operator(&Diffuser::new([9, 8], &wide, [2, 25, 31], [1, 1], [6, 6]).unwrap());
}

#[test]
fn diffuser_rejects_bad_psfs_and_windows() {
    let h = vec![1.0f64; 2 * 9];
    assert!(Diffuser::new([8, 8], &h, [2, 3, 3], [0, 0], [9, 8]).is_err());
    assert!(Diffuser::new([8, 8], &h, [2, 3, 4], [0, 0], [4, 4]).is_err());
    assert!(Diffuser::new([8, 8], &h, [0, 3, 3], [0, 0], [4, 4]).is_err());
    let mut bad = h.clone();
    bad[3] = f64::NAN;
    assert!(Diffuser::new([8, 8], &bad, [2, 3, 3], [0, 0], [4, 4]).is_err());
}

#[test]
fn caustic_psfs_are_normalised_sparse_and_change_with_depth() {
    let params = CausticParams {
        size: [64, 64],
        defocus: vec![0.0, 8.0, 20.0],
        ..CausticParams::default()
    };
    let stack = caustic_psf(&params).unwrap();
    assert_eq!(stack.len(), 3 * 64 * 64);
    let planes: Vec<&[f64]> = stack.chunks(64 * 64).collect();
    for p in &planes {
        let s: f64 = p.iter().sum();
        assert!((s - 1.0).abs() < 1e-12);
        assert!(p.iter().all(|&v| v >= 0.0 && v.is_finite()));
        // Caustics concentrate light on thin bright curves: a high peak over the mean.
        let peak = p.iter().cloned().fold(0.0, f64::max);
        assert!(peak * (64.0 * 64.0) > 10.0, "peak/mean {}", peak * 4096.0);
    }
    let diff: f64 = planes[0]
        .iter()
        .zip(planes[2])
        .map(|(a, b)| (a - b).abs())
        .sum();
    assert!(diff > 0.2, "depth planes differ by {diff} in L1");
    assert_eq!(stack, caustic_psf(&params).unwrap());
    let other = caustic_psf(&CausticParams {
        seed: 8,
        ..params.clone()
    })
    .unwrap();
    assert_ne!(stack, other);
    for bad in [
        CausticParams {
            size: [1, 64],
            ..params.clone()
        },
        CausticParams {
            defocus: vec![],
            ..params.clone()
        },
        CausticParams {
            phase_strength: f64::NAN,
            ..params.clone()
        },
        CausticParams {
            correlation: 0.0,
            ..params.clone()
        },
    ] {
        assert!(caustic_psf(&bad).is_err());
    }
}

#[test]
fn camera_arrays_stack_windowed_measurements() {
    let scene = [16, 16];
    let array =
        CameraArray::<f64>::with_random_codes(scene, [2, 2], [10, 10], 6, CodeKind::ZeroOne, 3)
            .unwrap();
    assert_eq!(array.cameras(), 4);
    assert_eq!(array.range().len(), 24);
    check_operator(&array);
    // Independent construction: camera (gy, gx) at offset (6 gy, 6 gx), codes of view 2 gy + gx.
    let dense = to_dense(&array);
    for c in 0..4 {
        let (oy, ox) = (6 * (c / 2), 6 * (c % 2));
        let cam = SinglePixel::<f64>::new([10, 10], 6, CodeKind::ZeroOne, 3, c as u64).unwrap();
        for r in 0..6 {
            let code = cam.code(r);
            for p in 0..256 {
                let (i, j) = (p / 16, p % 16);
                let inside = (oy..oy + 10).contains(&i) && (ox..ox + 10).contains(&j);
                let expect = if inside && code[(i - oy) * 10 + (j - ox)] {
                    1.0
                } else {
                    0.0
                };
                assert_eq!(dense[(c * 6 + r, p)], expect);
            }
        }
    }
    // Any measurement per camera: a diffuser PSF on one window, codes on another.
    let h: Vec<f64> = random_vector(9, &mut seeded_rng(7));
    let cams = vec![
        ArrayCamera {
            offset: [0, 0],
            measure: Arc::new(Diffuser::new([8, 8], &h, [1, 3, 3], [1, 1], [4, 4]).unwrap())
                as SharedOperator<f64>,
        },
        ArrayCamera {
            offset: [5, 3],
            measure: Arc::new(SinglePixel::new([6, 9], 5, CodeKind::PlusMinusOne, 1, 0).unwrap()),
        },
    ];
    check_operator(&CameraArray::new([12, 12], cams).unwrap());
    assert!(
        CameraArray::<f64>::with_random_codes(scene, [1, 1], [17, 4], 2, CodeKind::ZeroOne, 0)
            .is_err()
    );
}
