//! Several solvers on one problem with a known answer: LASSO with an orthogonal operator (the
//! soft threshold), TV-L2 (the TV prox), and f32 against f64.

use crate::common;

use std::sync::Arc;

use clip_operators::algebra::{Adjoint, Identity, Scaled};
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::transforms::{Boundary, Gradient, Wavelet, WaveletTransform};
use clip_operators::{LinearOperator, SharedOperator};
use clip_priors::{
    GroupL21, L1Norm, L2Data, LeastSquares, Prox, TotalVariation, TvNorm, TvParams, TvSolver,
};
use clip_solvers::*;

use common::*;

#[test]
fn lasso_with_orthogonal_operator_is_the_soft_threshold_for_fista_admm_and_pdhg() {
    let w = orthogonal();
    let a = Adjoint::new(Arc::new(w.clone())); // synthesis W^T: orthogonal
    let y: Vec<f64> = random_vector(256, &mut seeded_rng(13));
    let lambda = 0.3;
    // x* = soft(A^T y, lambda)
    let aty = a.apply_adjoint_alloc(&y);
    let want: Vec<f64> = aty
        .iter()
        .map(|&v| clip_priors::soft_threshold(v, lambda))
        .collect();
    let l1 = L1Norm::new(lambda).unwrap();
    let f = LeastSquares::new(&a, &y).unwrap();
    for restart in [Restart::Never, Restart::Gradient] {
        let mut x = vec![0.0; 256];
        let p = FistaParams {
            tol: 1e-12,
            max_iter: 500,
            restart,
            ..Default::default()
        };
        fista(&f, &l1, &mut x, &p, &mut Monitor::new()).unwrap();
        assert!(
            rel_err(&x, &want) < 1e-9,
            "fista {restart:?}: {}",
            rel_err(&x, &want)
        );
    }
    let mut x = vec![0.0; 256];
    let id = Identity::new([256]);
    let terms = SplitTerms::new(vec![(
        &l1 as &dyn Prox<f64>,
        Arc::new(id.clone()) as SharedOperator<f64>,
    )])
    .unwrap();
    admm(
        Some((&a, &y, 1.0)),
        &terms,
        &mut CgXUpdate::new(CgParams {
            tol: 1e-12,
            max_iter: 100,
        }),
        &mut x,
        None,
        &AdmmParams {
            rho: 1.0,
            tol: 1e-10,
            max_iter: 500,
        },
        &mut Monitor::new(),
    )
    .unwrap();
    assert!(rel_err(&x, &want) < 1e-7, "admm {}", rel_err(&x, &want));
    let g = L2Data::new(y.clone(), 1.0).unwrap();
    let mut x = vec![0.0; 256];
    pdhg(
        Some(&l1),
        &SplitTerms::single(&g, Arc::new(a.clone())).unwrap(),
        &mut x,
        None,
        &PdhgParams {
            tol: 1e-12,
            max_iter: 3000,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    assert!(rel_err(&x, &want) < 1e-7, "pdhg {}", rel_err(&x, &want));
}

#[test]
fn tv_l2_by_fista_on_the_dual_pdhg_and_admm_agrees_with_the_tv_prox() {
    let (b, shape, lambda) = tv_problem();
    let tv = TotalVariation::new(shape, lambda, TvNorm::Isotropic).unwrap();
    let mut want = vec![0.0; b.len()];
    tv.solve(
        &mut want,
        &b,
        lambda,
        &TvParams {
            solver: TvSolver::Fgp { gap_tol: 1e-13 },
            max_iter: 200_000,
        },
    )
    .unwrap();
    let grad = Gradient::new(shape, Boundary::Neumann).unwrap();
    let l21 = GroupL21::new(lambda, 2).unwrap();

    // FISTA on the dual: min_{|p_i| <= 1} 1/2 ||lambda D^T p - b||^2, then x = b - lambda D^T p.
    let dt: Scaled<f64> = Scaled::new(lambda, Arc::new(Adjoint::new(Arc::new(grad.clone()))));
    let f = LeastSquares::new(&dt, &b)
        .unwrap()
        .with_operator_norm_sq(lambda * lambda * 8.0)
        .unwrap();
    let mut p = vec![0.0; 2 * b.len()];
    fista(
        &f,
        &UnitGroupBall(GroupL21::new(1.0, 2).unwrap()),
        &mut p,
        &FistaParams {
            tol: 0.0,
            max_iter: 20_000,
            restart: Restart::Gradient,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    let dtp = dt.apply_alloc(&p);
    let x_dual: Vec<f64> = b.iter().zip(&dtp).map(|(&bi, &v)| bi - v).collect();
    assert!(
        rel_err(&x_dual, &want) < 1e-6,
        "dual fista {}",
        rel_err(&x_dual, &want)
    );

    let data = L2Data::new(b.clone(), 1.0).unwrap();
    let mut x = vec![0.0; b.len()];
    pdhg(
        Some(&data),
        &SplitTerms::single(&l21, Arc::new(grad.clone())).unwrap(),
        &mut x,
        None,
        &PdhgParams {
            tol: 0.0,
            max_iter: 20_000,
            ..Default::default()
        },
        &mut Monitor::new().objective_every(0),
    )
    .unwrap();
    assert!(rel_err(&x, &want) < 1e-6, "pdhg {}", rel_err(&x, &want));

    let id = Identity::new(shape);
    let mut x = vec![0.0; b.len()];
    let terms = SplitTerms::new(vec![(
        &l21 as &dyn Prox<f64>,
        Arc::new(grad.clone()) as SharedOperator<f64>,
    )])
    .unwrap();
    admm(
        Some((&id, &b, 1.0)),
        &terms,
        &mut CgXUpdate::new(CgParams {
            tol: 1e-12,
            max_iter: 200,
        }),
        &mut x,
        None,
        &AdmmParams {
            rho: 2.0,
            tol: 0.0,
            max_iter: 5_000,
        },
        &mut Monitor::new().objective_every(0),
    )
    .unwrap();
    assert!(rel_err(&x, &want) < 1e-6, "admm {}", rel_err(&x, &want));
    // The TV prior's prox through FISTA with A = I is one prox step: the same answer.
    let tv_unit = TotalVariation::new(shape, 1.0, TvNorm::Isotropic)
        .unwrap()
        .with_params(TvParams {
            solver: TvSolver::Fgp { gap_tol: 1e-13 },
            max_iter: 200_000,
        });
    let fi = LeastSquares::new(&id, &b)
        .unwrap()
        .with_operator_norm_sq(1.0)
        .unwrap();
    let scaled_tv = ScaledProx(&tv_unit, lambda);
    let mut x = vec![0.0; b.len()];
    fista(
        &fi,
        &scaled_tv,
        &mut x,
        &FistaParams {
            tol: 1e-14,
            max_iter: 5,
            restart: Restart::Never,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    assert!(rel_err(&x, &want) < 1e-9);
}

#[test]
fn f32_solves_agree_with_f64_to_single_precision() {
    // LASSO with an orthogonal operator in f32: the closed-form answer to ~1e-6 relative.
    let w32: WaveletTransform<f32> = WaveletTransform::new([16, 16], Wavelet::Db2, 2).unwrap();
    let a32 = Adjoint::new(Arc::new(w32));
    let y64: Vec<f64> = random_vector(256, &mut seeded_rng(13));
    let y32: Vec<f32> = y64.iter().map(|&v| v as f32).collect();
    let aty = Adjoint::new(Arc::new(orthogonal())).apply_adjoint_alloc(&y64);
    let want: Vec<f64> = aty
        .iter()
        .map(|&v| clip_priors::soft_threshold(v, 0.3))
        .collect();
    let f = LeastSquares::new(&a32, &y32).unwrap();
    let mut x = vec![0.0f32; 256];
    fista(
        &f,
        &L1Norm::new(0.3).unwrap(),
        &mut x,
        &FistaParams {
            tol: 1e-7,
            max_iter: 500,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    let x64: Vec<f64> = x.iter().map(|&v| v as f64).collect();
    assert!(
        rel_err(&x64, &want) < 1e-5,
        "f32 fista {}",
        rel_err(&x64, &want)
    );
    // TV-L2 by PDHG in f32 and f64: the same fixed iterations agree to single precision.
    let (b, shape, lambda) = tv_problem();
    let grad = Gradient::new(shape, Boundary::Neumann).unwrap();
    let l21 = GroupL21::new(lambda, 2).unwrap();
    let p = PdhgParams {
        tol: 0.0,
        max_iter: 300,
        ..Default::default()
    };
    let mut x64 = vec![0.0; b.len()];
    pdhg(
        Some(&L2Data::new(b.clone(), 1.0).unwrap()),
        &SplitTerms::<f64>::single(&l21, Arc::new(grad.clone())).unwrap(),
        &mut x64,
        None,
        &p,
        &mut Monitor::new(),
    )
    .unwrap();
    let b32: Vec<f32> = b.iter().map(|&v| v as f32).collect();
    let mut x32 = vec![0.0f32; b.len()];
    pdhg(
        Some(&L2Data::new(b32, 1.0).unwrap()),
        &SplitTerms::<f32>::single(&l21, Arc::new(grad.clone())).unwrap(),
        &mut x32,
        None,
        &p,
        &mut Monitor::new(),
    )
    .unwrap();
    let x32_64: Vec<f64> = x32.iter().map(|&v| v as f64).collect();
    assert!(
        rel_err(&x32_64, &x64) < 1e-5,
        "f32 pdhg {}",
        rel_err(&x32_64, &x64)
    );
}
