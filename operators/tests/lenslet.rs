//! Cylindrical lenslets: exact adjoints, the closed-form projections at 0 and 90 degrees, mass
//! conservation, point-source splats (linear) and footprints (against the area of the pixel square
//! inside each bin's strip), and the array against a stack of single lenslets.

use std::sync::Arc;

use clip_operators::algebra::Stack;
use clip_operators::analysis::to_dense;
use clip_operators::embodiments::{
    covering_detectors, measured_thetas_deg, FieldOfView, LensletArray, LensletProjection,
    PerTimeBin, Projector,
};
use clip_operators::testing::{check_operator, random_vector, seeded_rng};
use clip_operators::{LinearOperator, SharedOperator};

#[test]
fn lenslets_pass_the_operator_check_in_f32_and_f64() {
    let thetas = measured_thetas_deg();
    for fov in [FieldOfView::Full, FieldOfView::InscribedCircle] {
        check_operator(&LensletArray::<f64>::new([16, 16], &thetas, 16, fov).unwrap());
        check_operator(&LensletArray::<f32>::new([16, 16], &thetas, 23, fov).unwrap());
        check_operator(&LensletArray::<f64>::new([7, 12], &[-37.0, 400.0, 90.0], 5, fov).unwrap());
        check_operator(&LensletProjection::<f32>::new([9, 9], 33.3, 9, fov).unwrap());
        check_operator(&LensletProjection::<f64>::new([1, 1], 10.0, 1, fov).unwrap());
    }
    check_operator(&LensletArray::<f32>::measured(31).unwrap());
}

#[test]
fn zero_and_ninety_degrees_are_column_and_row_sums() {
    let (ny, nx) = (6, 9);
    let x: Vec<f64> = random_vector(ny * nx, &mut seeded_rng(3));
    // theta = 0: u = x_j + (n_det - 1)/2 = j for n_det = nx, so y[u] = sum_i x[i, u].
    let p0 = LensletProjection::<f64>::new([ny, nx], 0.0, nx, FieldOfView::Full).unwrap();
    let y0 = p0.apply_alloc(&x);
    for (u, &v) in y0.iter().enumerate() {
        let col: f64 = (0..ny).map(|i| x[i * nx + u]).sum();
        assert!((v - col).abs() < 1e-12, "bin {u}: {v} vs column sum {col}");
    }
    // theta = 90: u = y_i + (n_det - 1)/2 = (ny - 1) - i for n_det = ny (y points up).
    let p90 = LensletProjection::<f64>::new([ny, nx], 90.0, ny, FieldOfView::Full).unwrap();
    let y90 = p90.apply_alloc(&x);
    for (u, &v) in y90.iter().enumerate() {
        let i = ny - 1 - u;
        let row: f64 = x[i * nx..(i + 1) * nx].iter().sum();
        assert!((v - row).abs() < 1e-9, "bin {u}: {v} vs row sum {row}");
    }
}

#[test]
fn every_angle_preserves_mass_on_a_covering_detector() {
    let n = 25;
    let x: Vec<f64> = random_vector(n * n, &mut seeded_rng(5));
    let total: f64 = x.iter().sum();
    let thetas: Vec<f64> = (0..24).map(|k| k as f64 * 15.0 + 0.37).collect();
    // The linear splat reaches one bin beyond a pixel centre, the footprint (1 + |c| + |s|) / 2.
    for (projector, n_det) in [
        (Projector::Linear, covering_detectors(n, n)),
        (Projector::Footprint, covering_detectors(n, n) + 1),
    ] {
        let op = LensletArray::<f64>::with_projector(
            [n, n],
            &thetas,
            n_det,
            FieldOfView::Full,
            projector,
        )
        .unwrap();
        let y = op.apply_alloc(&x);
        for (k, row) in y.chunks(op.range().dims()[1]).enumerate() {
            let s: f64 = row.iter().sum();
            assert!(
                (s - total).abs() < 1e-10 * total.abs().max(1.0),
                "{projector:?}, angle {}: mass {s} vs {total}",
                thetas[k]
            );
        }
    }
}

#[test]
fn a_point_source_splats_onto_the_two_nearest_bins() {
    // Pixel (i, j) = (1, 4) of a 5 x 7 image: x = 4 - 3 = 1, y = 2 - 1 = 1.
    let (ny, nx, n_det) = (5, 7, 11);
    let theta: f64 = 30.0;
    let u = theta.to_radians().cos() + theta.to_radians().sin() + (n_det as f64 - 1.0) / 2.0;
    let (u0, f) = (u.floor() as usize, u - u.floor());
    let mut x = vec![0.0f64; ny * nx];
    x[nx + 4] = 2.0;
    let y = LensletProjection::<f64>::with_projector(
        [ny, nx],
        theta,
        n_det,
        FieldOfView::Full,
        Projector::Linear,
    )
    .unwrap()
    .apply_alloc(&x);
    for (b, &v) in y.iter().enumerate() {
        let expect = if b == u0 {
            2.0 * (1.0 - f)
        } else if b == u0 + 1 {
            2.0 * f
        } else {
            0.0
        };
        assert!((v - expect).abs() < 1e-12, "bin {b}: {v} vs {expect}");
    }
}

/// The footprint weight of bin `m` is the area of the pixel's unit square inside the strip of
/// points that project into `[m - 1/2, m + 1/2]`: counted here on a 2000 x 2000 grid of sub-pixel
/// points (an area error below 1e-3 per bin, the grid's edge cells), at angles from axis-aligned
/// to exactly 45 degrees and beyond.
#[test]
fn a_point_source_spreads_its_footprint_over_up_to_three_bins() {
    // Pixel (i, j) = (1, 4) of a 5 x 7 image: centre x = 1, y = 1.
    let (ny, nx, n_det) = (5, 7, 11);
    let mut x = vec![0.0f64; ny * nx];
    x[nx + 4] = 1.0;
    let sub = 2000;
    for theta in [0.0f64, 7.0, 30.0, 45.0, 61.3, 90.0, -45.0, 133.0] {
        let (c, s) = (theta.to_radians().cos(), theta.to_radians().sin());
        let mut area = vec![0.0f64; n_det];
        for a in 0..sub {
            for b in 0..sub {
                let px = 1.0 + (a as f64 + 0.5) / sub as f64 - 0.5;
                let py = 1.0 + (b as f64 + 0.5) / sub as f64 - 0.5;
                let u = px * c + py * s + (n_det as f64 - 1.0) / 2.0;
                let m = (u + 0.5).floor();
                if (0.0..n_det as f64).contains(&m) {
                    area[m as usize] += 1.0 / (sub * sub) as f64;
                }
            }
        }
        let y = LensletProjection::<f64>::with_projector(
            [ny, nx],
            theta,
            n_det,
            FieldOfView::Full,
            Projector::Footprint,
        )
        .unwrap()
        .apply_alloc(&x);
        let nonzero = y.iter().filter(|&&v| v > 0.0).count();
        assert!((1..=3).contains(&nonzero), "{theta}: {nonzero} bins");
        for (m, (&v, &a)) in y.iter().zip(&area).enumerate() {
            assert!(
                (v - a).abs() < 1e-3,
                "{theta} deg, bin {m}: {v} vs area {a}"
            );
        }
        assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn the_inscribed_circle_hides_the_corners() {
    let n = 12;
    let mut x = vec![0.0f64; n * n];
    x[0] = 1.0; // corner pixel
    let op =
        LensletArray::<f64>::new([n, n], &[20.0, 70.0], n, FieldOfView::InscribedCircle).unwrap();
    assert!(op.apply_alloc(&x).iter().all(|&v| v == 0.0));
    x[0] = 0.0;
    x[6 * n + 6] = 1.0; // near the centre
    let s: f64 = op.apply_alloc(&x).iter().sum();
    assert!((s - 2.0).abs() < 1e-12);
}

#[test]
fn the_array_equals_a_stack_of_single_lenslets() {
    let thetas = [12.5, -80.0, 133.0];
    let array = LensletArray::<f64>::new([8, 10], &thetas, 9, FieldOfView::Full).unwrap();
    let parts: Vec<SharedOperator<f64>> = thetas
        .iter()
        .map(|&t| {
            Arc::new(LensletProjection::new([8, 10], t, 9, FieldOfView::Full).unwrap())
                as SharedOperator<f64>
        })
        .collect();
    let stack = Stack::vertical(parts).unwrap();
    let (a, b) = (to_dense(&array), to_dense(&stack));
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            assert!((a[(i, j)] - b[(i, j)]).abs() < 1e-15);
        }
    }
}

#[test]
fn per_time_bin_lenslets_equal_the_bin_by_bin_loop() {
    // 70 bins: one full 64-bin chunk and a partial one.
    let (n, nt) = (11, 70);
    let custom = [0.0, 90.0, 45.0, -45.0, 180.0, 12.3, -100.0];
    for array in [
        LensletArray::<f64>::measured(n).unwrap(),
        // Exact 0/90/45 degree alignments, and a detector too short for the image (dropped bins).
        LensletArray::<f64>::new([n, n], &custom, 6, FieldOfView::Full).unwrap(),
    ] {
        per_time_bin_case(&array, n, nt);
    }
    check_operator(
        &PerTimeBin::<f32>::new(Arc::new(LensletArray::measured(9).unwrap()), 67).unwrap(),
    );
}

/// The large-batch kernels against the single-image ones, bin by bin.
fn per_time_bin_case(array: &LensletArray<f64>, n: usize, nt: usize) {
    let det = array.range().dims()[1];
    let tof = PerTimeBin::new(Arc::new(array.clone()), nt).unwrap();
    assert_eq!(tof.range().dims(), &[7, det, nt]);
    let cube: Vec<f64> = random_vector(n * n * nt, &mut seeded_rng(8));
    let y = tof.apply_alloc(&cube);
    let meas: Vec<f64> = random_vector(7 * det * nt, &mut seeded_rng(9));
    let back = tof.apply_adjoint_alloc(&meas);
    for t in 0..nt {
        let slice: Vec<f64> = (0..n * n).map(|p| cube[p * nt + t]).collect();
        let yt = array.apply_alloc(&slice);
        for (q, &v) in yt.iter().enumerate() {
            assert!((y[q * nt + t] - v).abs() < 1e-12);
        }
        let mt: Vec<f64> = (0..7 * det).map(|q| meas[q * nt + t]).collect();
        let bt = array.apply_adjoint_alloc(&mt);
        for (p, &v) in bt.iter().enumerate() {
            assert!((back[p * nt + t] - v).abs() < 1e-12);
        }
    }
}

#[test]
fn bad_geometry_is_an_error() {
    assert!(LensletArray::<f64>::new([0, 4], &[1.0], 4, FieldOfView::Full).is_err());
    assert!(LensletArray::<f64>::new([4, 4], &[], 4, FieldOfView::Full).is_err());
    assert!(LensletArray::<f64>::new([4, 4], &[f64::NAN], 4, FieldOfView::Full).is_err());
    assert!(LensletArray::<f64>::new([4, 4], &[1.0], 0, FieldOfView::Full).is_err());
}

/// The refocused array with integer shifts is `blockdiag(A_k) [B_1; ..; B_l]` exactly (the
/// bilinear shear of an integer shift moves pixels without interpolation, and the view's field
/// stop is tested at the moved pixel in both), for both projectors and fields of view; with
/// fractional shifts it passes the operator check and stays within the interpolation error of
/// the sheared model.
#[test]
fn refocused_lenslets_equal_lenslets_over_sheared_views() {
    use clip_operators::embodiments::{refocus_model, ShearKind, ViewGeometry};
    let n = 21;
    let thetas = [-44.1, -25.6, 0.8, 21.8, 37.7];
    let x: Vec<f64> = random_vector(n * n, &mut seeded_rng(11));
    for projector in [Projector::Linear, Projector::Footprint] {
        for fov in [FieldOfView::Full, FieldOfView::InscribedCircle] {
            let views: Vec<SharedOperator<f64>> = thetas
                .iter()
                .map(|&t| -> SharedOperator<f64> {
                    Arc::new(
                        LensletProjection::with_projector([n, n], t, n, fov, projector).unwrap(),
                    )
                })
                .collect();
            // f / p = 0.125 / 2^-9 = 64, views 2^-6 m apart along x, focused at infinity: at
            // d = 0.5 m the shears are -(64 b / 0.5) = 4, 2, 0, -2, -4 columns, exactly.
            let geometry =
                ViewGeometry::linear(5, 0.015625, 0.125, 0.001953125, f64::INFINITY).unwrap();
            let sheared =
                refocus_model(views, &geometry, [n, n], 0.5, ShearKind::Bilinear).unwrap();
            let shifts: Vec<[f64; 2]> = (0..5).map(|k| geometry.shear(k, 0.5).unwrap()).collect();
            assert_eq!(shifts[0], [0.0, 4.0]);
            let fused =
                LensletArray::<f64>::with_view_shifts([n, n], &thetas, n, fov, projector, &shifts)
                    .unwrap();
            let (a, b) = (sheared.apply_alloc(&x), fused.apply_alloc(&x));
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, (p, q)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (p - q).abs() <= 1e-12 * scale,
                    "{projector:?} {fov:?} bin {i}: {p} vs {q}"
                );
            }
            check_operator(&fused);
        }
    }
    // Fractional shifts: the fused model keeps the footprint exact where the bilinear shear
    // blurs, so they differ, but only by the interpolation error (a few percent of a smooth
    // image's projections).
    let smooth: Vec<f64> = (0..n * n)
        .map(|p| {
            let (i, j) = ((p / n) as f64 - 10.0, (p % n) as f64 - 10.0);
            (-(i * i + j * j) / 18.0).exp()
        })
        .collect();
    let shifts = [
        [0.3, -1.7],
        [0.0, 0.45],
        [-0.2, 0.0],
        [1.25, 2.5],
        [0.0, -3.3],
    ];
    let fused = LensletArray::<f64>::with_view_shifts(
        [n, n],
        &thetas,
        n,
        FieldOfView::Full,
        Projector::Footprint,
        &shifts,
    )
    .unwrap();
    check_operator(&fused);
    let views: Vec<SharedOperator<f64>> = thetas
        .iter()
        .zip(&shifts)
        .map(|(&t, &s)| -> SharedOperator<f64> {
            let lens = LensletProjection::new([n, n], t, n, FieldOfView::Full).unwrap();
            let shear = clip_operators::embodiments::BilinearShear::new([n, n], s).unwrap();
            Arc::new(
                clip_operators::algebra::Compose::new(Arc::new(lens), Arc::new(shear)).unwrap(),
            )
        })
        .collect();
    let stacked = Stack::vertical(views).unwrap();
    let (a, b) = (stacked.apply_alloc(&smooth), fused.apply_alloc(&smooth));
    let err = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p - q).powi(2))
        .sum::<f64>()
        .sqrt()
        / a.iter().map(|p| p * p).sum::<f64>().sqrt();
    assert!(err < 0.02, "fused vs sheared on a smooth blob: {err}");
    // One shift per lenslet, finite.
    for bad in [&shifts[..4], &[[f64::NAN, 0.0]; 5][..]] {
        assert!(LensletArray::<f64>::with_view_shifts(
            [n, n],
            &thetas,
            n,
            FieldOfView::Full,
            Projector::Footprint,
            bad
        )
        .is_err());
    }
}
