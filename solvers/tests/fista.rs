//! FISTA: backtracking from a too-long step, divergence as an error, the monitor's history.

use crate::common;
use clip_priors::PriorResult;

use std::ops::ControlFlow;

use clip_operators::algebra::Dense;
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::LinearOperator;
use clip_priors::{L1Norm, LeastSquares, PriorError, Prox, Smooth};
use clip_solvers::*;

use common::*;

#[test]
fn fista_backtracking_recovers_from_a_too_long_step_and_divergence_is_an_error() {
    let a: Dense<f64> = dense_random(30, 20, 19);
    let y: Vec<f64> = random_vector(30, &mut seeded_rng(20));
    let f = LeastSquares::new(&a, &y).unwrap();
    let l1 = L1Norm::new(0.1).unwrap();
    let mut x_ref = vec![0.0; 20];
    fista(
        &f,
        &l1,
        &mut x_ref,
        &FistaParams {
            tol: 1e-13,
            max_iter: 20_000,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    let mut x = vec![0.0; 20];
    let p = FistaParams {
        step: Some(100.0 / f.lipschitz()),
        backtracking: true,
        tol: 1e-13,
        max_iter: 20_000,
        ..Default::default()
    };
    let info = fista(&f, &l1, &mut x, &p, &mut Monitor::new()).unwrap();
    assert!(
        info.step <= 1.0 / (0.99 * f.lipschitz()) * 2.0,
        "step shrank to {}",
        info.step
    );
    assert!(
        rel_err(&x, &x_ref) < 1e-8,
        "backtracking {} step {} L {} its {}",
        rel_err(&x, &x_ref),
        info.step,
        f.lipschitz(),
        info.summary.iterations
    );
    // Without backtracking a step of 10/L diverges: an error, never a NaN image.
    let mut x = vec![0.0; 20];
    let p = FistaParams {
        step: Some(10.0 / f.lipschitz()),
        tol: 0.0,
        max_iter: 100_000,
        restart: Restart::Never,
        ..Default::default()
    };
    let e = fista(&f, &l1, &mut x, &p, &mut Monitor::new().objective_every(0)).unwrap_err();
    assert!(matches!(e, SolverError::Diverged { .. }), "{e}");
    assert!(x.iter().all(|v| v.is_finite()));
    let mut bad = y.clone();
    bad[4] = f64::INFINITY;
    assert!(matches!(
        LeastSquares::new(&a, &bad).unwrap_err(),
        PriorError::NonFinite { index: 4, .. }
    ));
}

#[test]
fn monitor_records_history_reference_error_and_observer_stops() {
    let a: Dense<f64> = dense_random(40, 20, 21);
    let x_true: Vec<f64> = random_vector(20, &mut seeded_rng(22));
    let y = a.apply_alloc(&x_true);
    let f = LeastSquares::new(&a, &y).unwrap();
    let zero = clip_priors::BoxConstraint::new(-10.0, 10.0).unwrap();
    let mut x = vec![0.0; 20];
    let mut calls = 0;
    let mut mon = Monitor::new().with_reference(&x_true).with_observer(|rec| {
        calls += 1;
        if rec.iteration == 25 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    let info = fista(
        &f,
        &zero,
        &mut x,
        &FistaParams {
            tol: 0.0,
            max_iter: 1000,
            ..Default::default()
        },
        &mut mon,
    )
    .unwrap();
    drop(mon);
    assert_eq!(calls, 25);
    assert_eq!(info.summary.stop, StopReason::Observer);
    let h = &info.summary.history;
    assert_eq!(h.len(), 25);
    assert!(h.windows(2).all(|w| w[1].elapsed_s >= w[0].elapsed_s));
    let e0 = h[0].reference_error.unwrap();
    let e1 = h[24].reference_error.unwrap();
    assert!(e1 < 0.5 * e0, "error falls: {e0} -> {e1}");
    assert!((e1 - rel_err(&x, &x_true)).abs() < 1e-12);
    assert!(h.iter().all(|r| r.objective.is_finite()));
    // Warm start from the answer: converged at once.
    let mut xw = x_true.clone();
    let info = fista(
        &f,
        &zero,
        &mut xw,
        &FistaParams {
            tol: 1e-9,
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap();
    assert_eq!(info.summary.iterations, 1);
}

/// Backtracking from a step of 1.25/L on a LASSO run to convergence keeps its step: it halves at
/// most until the sufficient decrease holds (>= 0.625/L) and does not collapse near the solution,
/// where `f(x) - f(z)` is rounding noise (before the Bregman test it fell to ~5e-6/L, and the tiny
/// steps then met the relative-change stop and reported convergence early). The answer matches
/// a run without backtracking.
#[test]
fn backtracking_keeps_its_step_near_the_solution() {
    // A nearly consistent problem: y = A x_true + 1e-6 noise, so f is tiny next to the rounding
    // of A z - y near the solution.
    let a: Dense<f64> = dense_random(60, 40, 23);
    let x_true: Vec<f64> = random_vector(40, &mut seeded_rng(24));
    let noise: Vec<f64> = random_vector(60, &mut seeded_rng(27));
    let y: Vec<f64> = a
        .apply_alloc(&x_true)
        .iter()
        .zip(&noise)
        .map(|(v, e)| v + 1e-6 * e)
        .collect();
    let f = LeastSquares::new(&a, &y).unwrap();
    let l = f.lipschitz();
    let l1 = L1Norm::new(1e-4).unwrap();
    let mut x_ref = vec![0.0; 40];
    fista(
        &f,
        &l1,
        &mut x_ref,
        &FistaParams {
            tol: 0.0,
            max_iter: 20_000,
            ..Default::default()
        },
        &mut Monitor::new().objective_every(0),
    )
    .unwrap();
    for tol in [0.0, 1e-12] {
        let mut x = vec![0.0; 40];
        let info = fista(
            &f,
            &l1,
            &mut x,
            &FistaParams {
                step: Some(1.25 / l),
                backtracking: true,
                tol,
                max_iter: 20_000,
                ..Default::default()
            },
            &mut Monitor::new().objective_every(0),
        )
        .unwrap();
        assert!(
            info.step * l >= 0.6,
            "tol {tol}: the step collapsed to {:e}/L",
            info.step * l
        );
        assert!(
            rel_err(&x, &x_ref) < 1e-9,
            "tol {tol}: {} after {} iterations ({:?})",
            rel_err(&x, &x_ref),
            info.summary.iterations,
            info.summary.stop
        );
    }
}

/// Least squares by FISTA with backtracking over 20 000 iterations (no prior): the step stays at
/// its start of 0.99/L instead of decaying towards zero once the residual stops changing.
#[test]
fn backtracking_on_least_squares_keeps_a_safe_step_for_20000_iterations() {
    // A consistent system: the residual, and f, go to zero.
    let a: Dense<f64> = dense_random(50, 30, 25);
    let x_true: Vec<f64> = random_vector(30, &mut seeded_rng(26));
    let y = a.apply_alloc(&x_true);
    let f = LeastSquares::new(&a, &y).unwrap();
    let l = f.lipschitz();
    let zero_prior = L1Norm::new(0.0).unwrap();
    let mut x = vec![0.0; 30];
    let info = fista(
        &f,
        &zero_prior,
        &mut x,
        &FistaParams {
            step: Some(0.99 / l),
            backtracking: true,
            tol: 0.0,
            max_iter: 20_000,
            restart: Restart::Never,
        },
        &mut Monitor::new().objective_every(0),
    )
    .unwrap();
    assert!(info.step * l > 0.98, "step fell to {:e}/L", info.step * l);
    assert!(rel_err(&x, &x_true) < 1e-9, "{}", rel_err(&x, &x_true));
}

/// `P` with [`Prox::is_elementwise`] left at `false`: FISTA then takes its unfused path.
#[derive(Debug)]
struct NotDeclaredElementwise<P>(P);
impl<P: Prox<f64>> Prox<f64> for NotDeclaredElementwise<P> {
    fn value_unchecked(&self, x: &[f64]) -> PriorResult<f64> {
        self.0.value(x)
    }
    fn prox_unchecked(&self, out: &mut [f64], x: &[f64], tau: f64) -> PriorResult {
        self.0.prox(out, x, tau)
    }
    fn prox_gradient_step_unchecked(
        &self,
        out: &mut [f64],
        z: &[f64],
        g: &[f64],
        tau: f64,
        scratch: &mut [f64],
    ) -> PriorResult {
        self.0.prox_gradient_step(out, z, g, tau, scratch)
    }
}

#[test]
fn the_fused_step_of_an_elementwise_prior_gives_the_bits_of_the_two_passes() {
    // Lengths on both sides of the parallel threshold (2^16), one not a multiple of the 64 blocks
    // nor of the 4096-element sub-blocks; odd and even iteration counts (the driver alternates).
    for (n, iters) in [
        (37usize, 9usize),
        (200_003, 12),
        (65_536 * 2 + 64 * 4096 + 5, 7),
    ] {
        let mut rng = seeded_rng(n as u64);
        let d: Vec<f64> = random_vector::<f64>(n, &mut rng)
            .iter()
            .map(|v| 0.2 + v.abs())
            .collect();
        let a = clip_operators::algebra::Diagonal::new(d, vec![n]).unwrap();
        let y: Vec<f64> = random_vector(n, &mut rng);
        let f = LeastSquares::new(&a, &y).unwrap();
        let p = FistaParams {
            restart: Restart::Never,
            tol: 0.0,
            max_iter: iters,
            ..Default::default()
        };
        let priors: [Box<dyn Prox<f64>>; 2] = [
            Box::new(clip_priors::NonNegativeL1::new(0.3).unwrap()),
            Box::new(L1Norm::new(0.3).unwrap()),
        ];
        for h in &priors {
            assert!(h.is_elementwise());
            let run = |h: &dyn Prox<f64>| {
                let mut x = vec![0.0; n];
                let info = fista(&f, h, &mut x, &p, &mut Monitor::new()).unwrap();
                (x, info.summary)
            };
            let (x_fused, s_fused) = run(&**h);
            let (x_plain, s_plain) = run(&NotDeclaredElementwise(&**h));
            assert!(x_fused == x_plain, "n {n} {h:?}: iterates differ");
            assert_eq!(s_fused.iterations, iters);
            assert_eq!(s_fused.objective.to_bits(), s_plain.objective.to_bits());
            for (r, q) in s_fused.history.iter().zip(&s_plain.history) {
                assert_eq!(r.primal_residual.to_bits(), q.primal_residual.to_bits());
            }
            assert!(x_fused.iter().any(|&v| v != 0.0), "n {n}: a trivial solve");
        }
    }
}
