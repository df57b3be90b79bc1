//! ADMM: its FFT, dense and CG x-updates agree on a circulant deconvolution, and a restart with
//! its dual stays at the solution.

use crate::common;

use std::sync::Arc;

use clip_operators::algebra::Identity;
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::transforms::{Boundary, ConvMode, Convolution, Gradient};
use clip_operators::{LinearOperator, SharedOperator};
use clip_priors::{GroupL21, Prox};
use clip_solvers::*;

use common::*;

#[test]
fn fft_dense_and_cg_x_updates_agree_on_a_circulant_deconvolution() {
    let shape = [16, 16];
    let kernel: Vec<f64> = vec![0.05, 0.1, 0.05, 0.1, 0.4, 0.1, 0.05, 0.1, 0.05];
    let conv = Convolution::new(shape, &kernel, [3, 3], ConvMode::Circular).unwrap();
    let grad = Gradient::new(shape, Boundary::Periodic).unwrap();
    let x_true: Vec<f64> = random_vector(256, &mut seeded_rng(18));
    let y = conv.apply_alloc(&x_true);
    let l21 = GroupL21::new(0.01, 2).unwrap();
    let terms = SplitTerms::new(vec![(
        &l21 as &dyn Prox<f64>,
        Arc::new(grad.clone()) as SharedOperator<f64>,
    )])
    .unwrap();
    let params = AdmmParams {
        rho: 0.5,
        tol: 0.0,
        max_iter: 40,
    };
    let run = |xu: &mut dyn XUpdate<f64>| {
        let mut x = vec![0.0; 256];
        admm(
            Some((&conv, &y, 1.0)),
            &terms,
            xu,
            &mut x,
            None,
            &params,
            &mut Monitor::new(),
        )
        .unwrap();
        x
    };
    let x_fft = run(&mut FftXUpdate::new());
    let x_dense = run(&mut DenseXUpdate::new());
    let x_cg = run(&mut CgXUpdate::new(CgParams {
        tol: 1e-13,
        max_iter: 500,
    }));
    assert!(
        rel_err(&x_fft, &x_dense) < 1e-10,
        "fft vs dense {}",
        rel_err(&x_fft, &x_dense)
    );
    assert!(
        rel_err(&x_cg, &x_dense) < 1e-9,
        "cg vs dense {}",
        rel_err(&x_cg, &x_dense)
    );
    // A Neumann gradient is not circulant: the FFT x-update says so instead of solving wrongly.
    let neumann = Gradient::new(shape, Boundary::Neumann).unwrap();
    let terms = SplitTerms::new(vec![(
        &l21 as &dyn Prox<f64>,
        Arc::new(neumann.clone()) as SharedOperator<f64>,
    )])
    .unwrap();
    let mut x = vec![0.0; 256];
    let e = admm(
        Some((&conv, &y, 1.0)),
        &terms,
        &mut FftXUpdate::new(),
        &mut x,
        None,
        &params,
        &mut Monitor::new(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("not circulant"), "{e}");
}

/// A restart from a solution `(x*, u*)` with its dual stays at it; without the dual (u = 0) the
/// iteration first walks away from `x*` (it has to rebuild the multiplier).
#[test]
fn admm_warm_started_with_its_dual_stays_at_the_solution() {
    let (b, shape, lambda) = tv_problem();
    let id = Identity::new(shape);
    let grad = Gradient::new(shape, Boundary::Neumann).unwrap();
    let l21 = GroupL21::new(lambda, 2).unwrap();
    let terms = SplitTerms::single(&l21, Arc::new(grad)).unwrap();
    let params = |tol: f64, max_iter: usize| AdmmParams {
        rho: 2.0,
        tol,
        max_iter,
    };
    let solve = |x: &mut [f64], dual: Option<&mut [f64]>, p: AdmmParams| {
        admm(
            Some((&id, &b, 1.0)),
            &terms,
            &mut DenseXUpdate::new(),
            x,
            dual,
            &p,
            &mut Monitor::new().objective_every(0),
        )
        .unwrap()
    };
    let mut x_star = vec![0.0; b.len()];
    let mut u_star = vec![0.0; terms.range_len()];
    solve(&mut x_star, Some(&mut u_star), params(0.0, 20_000));
    let drift = |warm_dual: bool| {
        let mut x = x_star.clone();
        let mut u = if warm_dual {
            u_star.clone()
        } else {
            vec![0.0; u_star.len()]
        };
        let mut worst: f64 = 0.0;
        for _ in 0..61 {
            solve(&mut x, Some(&mut u), params(0.0, 1));
            worst = worst.max(rel_err(&x, &x_star));
        }
        worst
    };
    let (with, without) = (drift(true), drift(false));
    assert!(with < 1e-10, "with the dual: drift {with:e}");
    assert!(without > 1e3 * with.max(1e-14), "without: {without:e}");
    // The dual is checked like any input.
    let mut x = x_star.clone();
    let mut short = vec![0.0; 3];
    let e = admm(
        Some((&id, &b, 1.0)),
        &terms,
        &mut DenseXUpdate::new(),
        &mut x,
        Some(&mut short),
        &params(0.0, 1),
        &mut Monitor::new(),
    )
    .unwrap_err();
    assert!(matches!(e, SolverError::LengthMismatch { .. }), "{e}");
}
