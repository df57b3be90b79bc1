//! Per-view shears `B_k(d)`, the depth-to-disparity geometry and the assembled CLIP models:
//! exact adjoints, closed-form shifts of ramps and sinusoids, zero overlap beyond the image.

use std::sync::Arc;

use clip_operators::analysis::to_dense;
use clip_operators::embodiments::{
    light_field_model, refocus_model, shear_stack, BilinearShear, FieldOfView, FourierShear,
    LensletProjection, ShearKind, ViewGeometry,
};
use clip_operators::testing::{check_operator, random_vector, seeded_rng};
use clip_operators::{LinearOperator, SharedOperator};
use num_complex::Complex;

#[test]
fn shears_pass_the_operator_check() {
    for shift in [
        [0.3, -1.7],
        [2.0, 3.0],
        [-0.99, 0.01],
        [40.5, -3.2],
        [1e6, 0.0],
    ] {
        check_operator(&BilinearShear::<f64>::new([9, 13], shift).unwrap());
        check_operator(&BilinearShear::<f32>::new([9, 13], shift).unwrap());
        check_operator(&FourierShear::<f64>::new([8, 13], shift).unwrap());
        check_operator(&FourierShear::<f32>::new([9, 12], shift).unwrap());
        check_operator(&FourierShear::<Complex<f64>>::new([8, 12], shift).unwrap());
    }
    check_operator(&BilinearShear::<Complex<f32>>::new([1, 1], [0.5, 0.5]).unwrap());
}

#[test]
fn bilinear_shear_reproduces_a_linear_ramp_in_the_interior() {
    let (ny, nx) = (12, 15);
    let f = |i: f64, j: f64| 0.7 * i - 1.3 * j + 4.0;
    let h: Vec<f64> = (0..ny * nx)
        .map(|p| f((p / nx) as f64, (p % nx) as f64))
        .collect();
    let (dy, dx) = (1.25, -2.6);
    let out = BilinearShear::<f64>::new([ny, nx], [dy, dx])
        .unwrap()
        .apply_alloc(&h);
    for i in 3..ny - 3 {
        for j in 4..nx - 4 {
            let expect = f(i as f64 - dy, j as f64 - dx);
            assert!((out[i * nx + j] - expect).abs() < 1e-12, "({i}, {j})");
        }
    }
}

#[test]
fn integer_shears_translate_and_large_ones_leave_nothing() {
    let (ny, nx) = (6, 7);
    let h: Vec<f64> = random_vector(ny * nx, &mut seeded_rng(1));
    let out = BilinearShear::<f64>::new([ny, nx], [2.0, -3.0])
        .unwrap()
        .apply_alloc(&h);
    for i in 0..ny {
        for j in 0..nx {
            let (si, sj) = (i as i64 - 2, j as i64 + 3);
            let expect = if (0..ny as i64).contains(&si) && (0..nx as i64).contains(&sj) {
                h[si as usize * nx + sj as usize]
            } else {
                0.0
            };
            assert_eq!(out[i * nx + j], expect);
        }
    }
    for shift in [[6.0, 0.0], [0.0, -7.5], [1e9, 1e9]] {
        let op = BilinearShear::<f64>::new([ny, nx], shift).unwrap();
        assert!(op.apply_alloc(&h).iter().all(|&v| v == 0.0));
        assert!(op.apply_adjoint_alloc(&h).iter().all(|&v| v == 0.0));
    }
}

#[test]
fn fourier_shear_rolls_integers_and_moves_sinusoids_exactly() {
    let (ny, nx) = (8, 10);
    let h: Vec<f64> = random_vector(ny * nx, &mut seeded_rng(2));
    let rolled = FourierShear::<f64>::new([ny, nx], [3.0, -4.0])
        .unwrap()
        .apply_alloc(&h);
    for i in 0..ny {
        for j in 0..nx {
            let src = ((i + ny - 3) % ny) * nx + (j + 4) % nx;
            assert!((rolled[i * nx + j] - h[src]).abs() < 1e-12);
        }
    }
    // A band-limited sinusoid moves by exactly the sub-pixel shift.
    let (ky, kx, dy, dx) = (2.0, 3.0, 0.37, -1.61);
    let g = |i: f64, j: f64| {
        (2.0 * std::f64::consts::PI * (ky * i / ny as f64 + kx * j / nx as f64)).cos()
    };
    let s: Vec<f64> = (0..ny * nx)
        .map(|p| g((p / nx) as f64, (p % nx) as f64))
        .collect();
    let moved = FourierShear::<f64>::new([ny, nx], [dy, dx])
        .unwrap()
        .apply_alloc(&s);
    for (p, &m) in moved.iter().enumerate() {
        let expect = g((p / nx) as f64 - dy, (p % nx) as f64 - dx);
        assert!((m - expect).abs() < 1e-12, "pixel {p}");
    }
    // Complex shears compose: B(a) B(b) = B(a + b), and preserve the norm.
    let z: Vec<Complex<f64>> = random_vector(ny * nx, &mut seeded_rng(3));
    let a = FourierShear::<Complex<f64>>::new([ny, nx], [0.4, 1.3]).unwrap();
    let b = FourierShear::<Complex<f64>>::new([ny, nx], [-2.1, 0.25]).unwrap();
    let ab = FourierShear::<Complex<f64>>::new([ny, nx], [-1.7, 1.55]).unwrap();
    let two = a.apply_alloc(&b.apply_alloc(&z));
    let one = ab.apply_alloc(&z);
    for (u, v) in two.iter().zip(&one) {
        assert!((u - v).norm() < 1e-12);
    }
    let n0: f64 = z.iter().map(|v| v.norm_sqr()).sum();
    let n1: f64 = one.iter().map(|v| v.norm_sqr()).sum();
    assert!((n0 - n1).abs() < 1e-12 * n0);
}

#[test]
fn disparity_follows_the_pinhole_formula() {
    // f = 50 mm, pitch 5 um, focus at 2 m, views 15 mm apart.
    let g = ViewGeometry::linear(3, 0.015, 0.05, 5e-6, 2.0).unwrap();
    assert_eq!(g.shear(1, 2.0).unwrap(), [0.0, 0.0]);
    let d = 1.0;
    let expect = -(0.05 / 5e-6) * 0.015 * (1.0 / d - 1.0 / 2.0);
    let s = g.shear(2, d).unwrap();
    assert!((s[1] - expect).abs() < 1e-9 && s[0] == 0.0);
    assert!((g.shear(0, d).unwrap()[1] + expect).abs() < 1e-9);
    // Far limit and inverse.
    let far = g.shear(2, f64::INFINITY).unwrap()[1];
    assert!((far - (0.05 / 5e-6) * 0.015 / 2.0).abs() < 1e-9);
    let back = g.depth_for_shear(2, s[1]).unwrap();
    assert!((back - d).abs() < 1e-12);
    // Near depths shear beyond any image: the refocused model is then zero.
    assert!(g.shear(2, 1e-4).unwrap()[1].abs() > 1e5);
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(g.shear(0, bad).is_err());
        assert!(ViewGeometry::linear(3, 0.015, bad, 5e-6, 2.0).is_err());
        assert!(ViewGeometry::linear(3, 0.015, 0.05, bad, 2.0).is_err());
        assert!(ViewGeometry::linear(3, 0.015, 0.05, 5e-6, bad).is_err());
    }
    assert!(g.shear(3, 1.0).is_err());
}

fn lenslet_views(n: usize, views: usize) -> Vec<SharedOperator<f64>> {
    (0..views)
        .map(|k| {
            Arc::new(
                LensletProjection::new([n, n], 20.0 * k as f64 - 50.0, n, FieldOfView::Full)
                    .unwrap(),
            ) as SharedOperator<f64>
        })
        .collect()
}

#[test]
fn the_refocus_model_is_the_product_of_its_parts() {
    let n = 9;
    let geometry = ViewGeometry::linear(4, 0.01, 0.03, 1e-5, 1.5).unwrap();
    for kind in [ShearKind::Bilinear, ShearKind::Fourier] {
        let model = refocus_model(lenslet_views(n, 4), &geometry, [n, n], 1.2, kind).unwrap();
        check_operator(&model);
        let a = to_dense(&light_field_model(lenslet_views(n, 4)).unwrap());
        let b = to_dense(&shear_stack::<f64>([n, n], &geometry, 1.2, kind).unwrap());
        let f = to_dense(&model);
        let ab = &a * &b;
        for i in 0..f.nrows() {
            for j in 0..f.ncols() {
                assert!((f[(i, j)] - ab[(i, j)]).abs() < 1e-12);
            }
        }
    }
    // At the focus distance every shear is the identity: F(d_f) h = A' [h; ..; h].
    let model = refocus_model(
        lenslet_views(n, 4),
        &geometry,
        [n, n],
        1.5,
        ShearKind::Bilinear,
    )
    .unwrap();
    let h: Vec<f64> = random_vector(n * n, &mut seeded_rng(4));
    let stacked: Vec<f64> = (0..4).flat_map(|_| h.iter().copied()).collect();
    let direct = light_field_model(lenslet_views(n, 4))
        .unwrap()
        .apply_alloc(&stacked);
    for (u, v) in model.apply_alloc(&h).iter().zip(&direct) {
        assert!((u - v).abs() < 1e-12);
    }
}

#[test]
fn the_refocus_model_rejects_mismatched_views() {
    let geometry = ViewGeometry::linear(4, 0.01, 0.03, 1e-5, 1.5).unwrap();
    let err = refocus_model(
        lenslet_views(9, 3),
        &geometry,
        [9, 9],
        1.0,
        ShearKind::Bilinear,
    );
    assert!(err.unwrap_err().to_string().contains("geometry views"));
    let err = refocus_model(
        lenslet_views(9, 4),
        &geometry,
        [8, 9],
        1.0,
        ShearKind::Bilinear,
    );
    assert!(err.unwrap_err().to_string().contains("[9, 9]"));
    assert!(BilinearShear::<f64>::new([4, 4], [f64::NAN, 0.0]).is_err());
    assert!(FourierShear::<f64>::new([0, 4], [0.0, 0.0]).is_err());
}
