//! RED reaches its stationary point (closed form with a linear denoiser; a TV denoiser).

use crate::common;

use clip_operators::algebra::Dense;
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::LinearOperator;
use clip_priors::{ProxDenoiser, SquaredL2, TotalVariation, TvNorm, TvParams, TvSolver};
use clip_solvers::*;
use faer::Mat;

use common::*;

#[test]
fn red_reaches_its_stationary_point_with_both_variants() {
    // A linear symmetric denoiser D = (1 + s^2 k)^-1 I (the MAP denoiser of k/2 ||x||^2):
    // then RED's fixed point solves (A^T A + lambda (I - D)) x = A^T y in closed form.
    let a: Dense<f64> = dense_random(20, 15, 16);
    let y: Vec<f64> = random_vector(20, &mut seeded_rng(17));
    let den = ProxDenoiser::new(SquaredL2::new(4.0).unwrap());
    let (lambda, sigma) = (0.7, 0.5);
    let dscale = 1.0 / (1.0 + sigma * sigma * 4.0);
    let ata = {
        let m = a.matrix();
        Mat::from_fn(15, 15, |i, j| {
            (0..20).map(|k| m[(k, i)] * m[(k, j)]).sum::<f64>()
                + if i == j { lambda * (1.0 - dscale) } else { 0.0 }
        })
    };
    let aty = a.apply_adjoint_alloc(&y);
    let want = {
        use faer::linalg::solvers::Solve;
        let s = ata
            .llt(faer::Side::Lower)
            .unwrap()
            .solve(&Mat::from_fn(15, 1, |i, _| aty[i]));
        (0..15).map(|i| s[(i, 0)]).collect::<Vec<_>>()
    };
    for variant in [
        RedVariant::FixedPoint {
            inner: CgParams {
                tol: 1e-12,
                max_iter: 50,
            },
        },
        RedVariant::SteepestDescent { step: None },
    ] {
        let mut x = vec![0.0; 15];
        let p = RedParams {
            lambda,
            sigma,
            variant,
            tol: 1e-13,
            max_iter: 200_000,
        };
        let info = red(
            &a,
            &y,
            &den,
            &mut x,
            &p,
            &mut Monitor::new().objective_every(0),
        )
        .unwrap();
        assert!(
            rel_err(&x, &want) < 1e-8,
            "{variant:?} {}",
            rel_err(&x, &want)
        );
        assert!(
            info.stationarity < 1e-8,
            "{variant:?} stationarity {}",
            info.stationarity
        );
    }
    // A non-linear denoiser (TV): the fixed point still satisfies A^T(Ax - y) + lambda (x - D(x)) = 0.
    let tvd = ProxDenoiser::new(
        TotalVariation::new([3, 5], 1.0, TvNorm::Isotropic)
            .unwrap()
            .with_params(TvParams {
                solver: TvSolver::Fgp { gap_tol: 1e-14 },
                max_iter: 100_000,
            }),
    );
    let mut x = vec![0.0; 15];
    let p = RedParams {
        lambda: 0.5,
        sigma: 0.3,
        variant: RedVariant::FixedPoint {
            inner: CgParams {
                tol: 1e-12,
                max_iter: 50,
            },
        },
        tol: 1e-12,
        max_iter: 2_000,
    };
    let info = red(
        &a,
        &y,
        &tvd,
        &mut x,
        &p,
        &mut Monitor::new().objective_every(0),
    )
    .unwrap();
    assert!(
        info.stationarity < 1e-6,
        "TV stationarity {}",
        info.stationarity
    );
}
