//! CG against dense Cholesky solutions, with and without a preconditioner; breakdowns, caps
//! and divergence reported as such.

use crate::common;

use clip_operators::algebra::{Dense, Diagonal};
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::{Complex, LinearOperator, ParameterError};
use clip_solvers::*;
use faer::Mat;

use common::*;

#[test]
fn cg_matches_cholesky_with_and_without_preconditioner() {
    let n = 30;
    let (_, mat) = spd::<f64>(n, 7, 0.5);
    // A badly scaled system D M D: Jacobi preconditioning undoes the scaling.
    let d: Vec<f64> = (0..n).map(|i| 10f64.powf(i as f64 / 10.0)).collect();
    let scaled = Mat::from_fn(n, n, |i, j| d[i] * mat[(i, j)] * d[j]);
    let m2 = Dense::new(scaled.clone());
    let b: Vec<f64> = random_vector(n, &mut seeded_rng(8));
    let llt = scaled.llt(faer::Side::Lower).unwrap();
    let want = {
        use faer::linalg::solvers::Solve;
        let rhs = Mat::from_fn(n, 1, |i, _| b[i]);
        let s = llt.solve(&rhs);
        (0..n).map(|i| s[(i, 0)]).collect::<Vec<_>>()
    };
    let params = CgParams {
        tol: 1e-12,
        max_iter: 2000,
    };
    let mut x = vec![0.0; n];
    let plain = cg(&m2, &b, &mut x, None, &params, &mut Monitor::new()).unwrap();
    assert!(plain.summary.converged());
    assert!(rel_err(&x, &want) < 1e-8, "{}", rel_err(&x, &want));
    let jacobi = Diagonal::new((0..n).map(|i| 1.0 / scaled[(i, i)]).collect(), [n]).unwrap();
    let mut xp = vec![0.0; n];
    let pre = cg(
        &m2,
        &b,
        &mut xp,
        Some(&jacobi),
        &params,
        &mut Monitor::new(),
    )
    .unwrap();
    assert!(rel_err(&xp, &want) < 1e-8);
    assert!(
        pre.summary.iterations < plain.summary.iterations,
        "{} vs {}",
        pre.summary.iterations,
        plain.summary.iterations
    );
    // The unscaled SPD matrix in complex arithmetic.
    let (mc, _) = spd::<Complex<f64>>(12, 9, 1.0);
    let bc: Vec<Complex<f64>> = random_vector(12, &mut seeded_rng(10));
    let mut xc = vec![Complex::new(0.0, 0.0); 12];
    cg(&mc, &bc, &mut xc, None, &params, &mut Monitor::new()).unwrap();
    let back = mc.apply_alloc(&xc);
    assert!(rel_err(&back, &bc) < 1e-10);
}

#[test]
fn cg_reports_breakdown_cap_and_divergence_as_such() {
    let indefinite = Diagonal::new(vec![1.0f64, -1.0, 2.0], [3]).unwrap();
    let mut x = vec![0.0; 3];
    let e = cg(
        &indefinite,
        &[1.0, 1.0, 1.0],
        &mut x,
        None,
        &CgParams::default(),
        &mut Monitor::new(),
    )
    .unwrap_err();
    assert!(matches!(e, SolverError::Breakdown { .. }), "{e}");
    assert!(x.iter().all(|v| v.is_finite()));
    let (m, _) = spd::<f64>(40, 11, 1e-6);
    let b: Vec<f64> = random_vector(40, &mut seeded_rng(12));
    let mut x = vec![0.0; 40];
    let info = cg(
        &m,
        &b,
        &mut x,
        None,
        &CgParams {
            tol: 1e-14,
            max_iter: 3,
        },
        &mut Monitor::new(),
    )
    .unwrap();
    assert_eq!(info.summary.stop, StopReason::IterationCap);
    assert_eq!(info.summary.iterations, 3);
    assert_eq!(info.summary.history.len(), 3);
    let e = cg(
        &m,
        &[f64::NAN; 40],
        &mut x,
        None,
        &CgParams::default(),
        &mut Monitor::new(),
    )
    .unwrap_err();
    assert_eq!(
        e,
        SolverError::NonFinite {
            context: "cg: right-hand side",
            index: 0
        }
    );
    let e = cg(
        &m,
        &b,
        &mut x,
        None,
        &CgParams {
            tol: -1.0,
            max_iter: 3,
        },
        &mut Monitor::new(),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        SolverError::InvalidParameter(ParameterError { name: "tol", .. })
    ));
    // Zero right-hand side: the zero solution at once.
    let mut x = vec![1.0; 40];
    let info = cg(
        &m,
        &[0.0; 40],
        &mut x,
        None,
        &CgParams::default(),
        &mut Monitor::new(),
    )
    .unwrap();
    assert_eq!(info.summary.iterations, 0);
    assert!(x.iter().all(|&v| v == 0.0));
}
