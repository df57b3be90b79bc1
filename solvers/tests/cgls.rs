//! CGLS against dense QR solutions (f64, f32, complex; damped and undamped).

use crate::common;

use clip_operators::algebra::Dense;
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::Complex;
use clip_solvers::*;
use faer::Mat;

use common::*;

#[test]
fn cgls_matches_dense_qr_in_f64_f32_and_complex() {
    let a: Dense<f64> = dense_random(40, 20, 1);
    let y: Vec<f64> = random_vector(40, &mut seeded_rng(2));
    let want = qr_solution(&a, &y);
    let mut x = vec![0.0; 20];
    let info = cgls(
        &a,
        &y,
        &mut x,
        &CglsParams {
            tol: 1e-12,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    assert!(info.summary.converged());
    assert!(rel_err(&x, &want) < 1e-9, "f64 {}", rel_err(&x, &want));

    // f32: the normal-equation residual is limited by eps * cond(A)^2.
    let a32: Dense<f32> = dense_random(40, 20, 1);
    let y32: Vec<f32> = y.iter().map(|&v| v as f32).collect();
    let mut x32 = vec![0.0f32; 20];
    cgls(
        &a32,
        &y32,
        &mut x32,
        &CglsParams {
            tol: 1e-6,
            max_iter: 200,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    let x32_64: Vec<f64> = x32.iter().map(|&v| v as f64).collect();
    assert!(
        rel_err(&x32_64, &want) < 1e-4,
        "f32 {}",
        rel_err(&x32_64, &want)
    );

    let ac: Dense<Complex<f64>> = dense_random(30, 12, 3);
    let yc: Vec<Complex<f64>> = random_vector(30, &mut seeded_rng(4));
    let wantc = qr_solution(&ac, &yc);
    let mut xc = vec![Complex::new(0.0, 0.0); 12];
    cgls(
        &ac,
        &yc,
        &mut xc,
        &CglsParams {
            tol: 1e-12,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    assert!(rel_err(&xc, &wantc) < 1e-9);
}

#[test]
fn damped_cgls_matches_the_augmented_qr() {
    let a: Dense<f64> = dense_random(25, 30, 5); // underdetermined: damping makes it unique
    let y: Vec<f64> = random_vector(25, &mut seeded_rng(6));
    let lambda = 0.3f64;
    let aug = Mat::from_fn(55, 30, |i, j| {
        if i < 25 {
            a.matrix()[(i, j)]
        } else if i - 25 == j {
            lambda.sqrt()
        } else {
            0.0
        }
    });
    let mut y_aug = y.clone();
    y_aug.extend(std::iter::repeat_n(0.0, 30));
    let want = qr_solution(&Dense::new(aug), &y_aug);
    let mut x = vec![0.0; 30];
    cgls(
        &a,
        &y,
        &mut x,
        &CglsParams {
            damping: lambda,
            tol: 1e-12,
            max_iter: 500,
        },
        &mut Monitor::new(),
    )
    .unwrap();
    assert!(rel_err(&x, &want) < 1e-9);
}
