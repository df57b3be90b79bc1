//! PDHG on an L1 data fit: the subgradient optimality conditions, and ADMM's agreement.

use crate::common;

use std::sync::Arc;

use clip_operators::algebra::{Dense, Identity};
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::{LinearOperator, SharedOperator};
use clip_priors::{L1Data, Prox, SquaredL2};
use clip_solvers::*;

use common::*;

#[test]
fn l1_data_fit_satisfies_its_subgradient_optimality_conditions() {
    // min_x ||A x - y||_1 + mu/2 ||x||^2 with y holding two gross outliers.
    let a: Dense<f64> = dense_random(30, 12, 14);
    let x_true: Vec<f64> = random_vector(12, &mut seeded_rng(15));
    let mut y = a.apply_alloc(&x_true);
    y[3] += 5.0;
    y[17] -= 4.0;
    let mu = 0.05;
    let g = L1Data::new(y.clone(), 1.0).unwrap();
    let f = SquaredL2::new(mu).unwrap();
    let mut x = vec![0.0; 12];
    let mut s = vec![0.0; 30];
    pdhg(
        Some(&f),
        &SplitTerms::single(&g, Arc::new(a.clone())).unwrap(),
        &mut x,
        Some(&mut s),
        &PdhgParams {
            tol: 0.0,
            max_iter: 40_000,
            ..Default::default()
        },
        &mut Monitor::new().objective_every(0),
    )
    .unwrap();
    // Optimality: s in d||.||_1(A x - y) (|s_i| <= 1, s_i = sign(r_i) where r_i != 0) and A^T s + mu x = 0.
    let r: Vec<f64> = a
        .apply_alloc(&x)
        .iter()
        .zip(&y)
        .map(|(p, q)| p - q)
        .collect();
    assert!(s.iter().all(|v| v.abs() <= 1.0 + 1e-9));
    let mut active = 0;
    for (ri, si) in r.iter().zip(&s) {
        if ri.abs() > 1e-6 {
            active += 1;
            assert!((si - ri.signum()).abs() < 1e-6, "r {ri} s {si}");
        }
    }
    assert!(active >= 2, "the outliers stay residuals");
    let ats = a.apply_adjoint_alloc(&s);
    let stat: f64 = ats
        .iter()
        .zip(&x)
        .map(|(p, q)| (p + mu * q).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        stat < 1e-7 * (1.0 + x.iter().map(|v| v * v).sum::<f64>().sqrt()),
        "stationarity {stat}"
    );
    // ADMM with the L1 data fit split off (z = A x) reaches the same minimiser.
    let id = Identity::new([12]);
    let terms = SplitTerms::new(vec![
        (
            &g as &dyn Prox<f64>,
            Arc::new(a.clone()) as SharedOperator<f64>,
        ),
        (
            &f as &dyn Prox<f64>,
            Arc::new(id.clone()) as SharedOperator<f64>,
        ),
    ])
    .unwrap();
    let mut xa = vec![0.0; 12];
    admm(
        None,
        &terms,
        &mut DenseXUpdate::new(),
        &mut xa,
        None,
        &AdmmParams {
            rho: 1.0,
            tol: 0.0,
            max_iter: 20_000,
        },
        &mut Monitor::new().objective_every(0),
    )
    .unwrap();
    assert!(rel_err(&xa, &x) < 1e-5, "admm vs pdhg {}", rel_err(&xa, &x));
}
