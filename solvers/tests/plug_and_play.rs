//! Plug-and-play with a MAP denoiser reproduces FISTA and ADMM on its prior.

use crate::common;

use std::sync::Arc;

use clip_operators::algebra::Identity;
use clip_operators::transforms::{ConvMode, Convolution};
use clip_operators::{LinearOperator, SharedOperator};
use clip_priors::{L1Norm, LeastSquares, Prox, ProxDenoiser, Smooth, TotalVariation, TvNorm};
use clip_solvers::*;

use common::*;

#[test]
fn plug_and_play_with_a_map_denoiser_reproduces_the_prior_solvers() {
    // PnP-ADMM with D_sigma = prox_{sigma^2 f} and sigma = 1/sqrt(rho) is ADMM on f.
    let (b, shape, lambda) = tv_problem();
    // Both runs call the same deterministic prox, so the default (Chambolle) settings suffice.
    let tv = TotalVariation::new(shape, lambda, TvNorm::Isotropic).unwrap();
    let conv = Convolution::new(shape, &[0.25, 0.5, 0.25], [1, 3], ConvMode::Same).unwrap();
    let y = conv.apply_alloc(&b);
    let id = Identity::new(shape);
    let rho: f64 = 4.0;
    let pnp = PlugAndPlay::new(ProxDenoiser::new(tv.clone()), 1.0 / rho.sqrt()).unwrap();
    let params = AdmmParams {
        rho,
        tol: 0.0,
        max_iter: 30,
    };
    let run = |g: &dyn Prox<f64>| {
        let mut x = vec![0.0; b.len()];
        let terms = SplitTerms::new(vec![(
            g as &dyn Prox<f64>,
            Arc::new(id.clone()) as SharedOperator<f64>,
        )])
        .unwrap();
        admm(
            Some((&conv, &y, 1.0)),
            &terms,
            &mut DenseXUpdate::new(),
            &mut x,
            None,
            &params,
            &mut Monitor::new(),
        )
        .unwrap();
        x
    };
    let x_prior = run(&tv);
    let x_pnp = run(&pnp);
    assert!(rel_err(&x_pnp, &x_prior) < 1e-12);
    // PnP-FISTA with sigma^2 = step lambda' is FISTA on lambda' f (here f = the unit L1 norm).
    let f = LeastSquares::new(&conv, &y).unwrap();
    let step = 1.0 / f.lipschitz();
    let l1 = L1Norm::new(0.02).unwrap();
    let pnp_l1 =
        PlugAndPlay::new(ProxDenoiser::new(L1Norm::new(0.02).unwrap()), step.sqrt()).unwrap();
    let mut x1 = vec![0.0; b.len()];
    let mut x2 = vec![0.0; b.len()];
    let p = FistaParams {
        tol: 0.0,
        max_iter: 50,
        ..Default::default()
    };
    fista(&f, &l1, &mut x1, &p, &mut Monitor::new()).unwrap();
    let info = fista(&f, &pnp_l1, &mut x2, &p, &mut Monitor::new()).unwrap();
    assert!(rel_err(&x2, &x1) < 1e-12);
    assert!(
        info.summary.objective.is_nan(),
        "plug-and-play has no objective"
    );
    // A denoiser cannot be used where its conjugate is needed.
    let e = pdhg(
        None,
        &SplitTerms::single(&pnp, Arc::new(id.clone())).unwrap(),
        &mut x2,
        None,
        &PdhgParams {
            tau: Some(0.5),
            sigma: Some(0.5),
            ..Default::default()
        },
        &mut Monitor::new(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("no convex conjugate"), "{e}");
}
