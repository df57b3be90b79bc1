//! Every solver on small problems with known answers: dense QR and Cholesky solves, closed-form
//! soft thresholds, the TV prox of `priors`, subgradient optimality of an L1 data fit, and the
//! RED stationarity condition.

use std::ops::ControlFlow;
use std::sync::Arc;

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use operators::algebra::{Adjoint, Dense, Diagonal, Identity, Scaled};
use operators::analysis::to_dense;
use operators::testing::{random_vector, seeded_rng};
use operators::transforms::{Boundary, ConvMode, Convolution, Gradient, Wavelet, WaveletTransform};
use operators::{Complex, LinearOperator, Scalar};
use priors::{
    GroupL21, L1Norm, PriorError, Prox, ProxDenoiser, SquaredL2, TotalVariation, TvNorm, TvParams,
    TvSolver,
};
use solvers::*;

fn dense_random<T: Scalar + faer::traits::ComplexField>(
    rows: usize,
    cols: usize,
    seed: u64,
) -> Dense<T> {
    let mut rng = seeded_rng(seed);
    let v: Vec<T> = random_vector(rows * cols, &mut rng);
    Dense::from_row_major(rows, cols, &v).unwrap()
}

fn rel_err<T: Scalar>(a: &[T], b: &[T]) -> f64 {
    let d: f64 = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x - y).to_c64().norm_sqr())
        .sum();
    let n: f64 = b.iter().map(|&y| y.to_c64().norm_sqr()).sum();
    (d / n.max(1e-300)).sqrt()
}

fn qr_solution<T: Scalar + faer::traits::ComplexField>(a: &Dense<T>, y: &[T]) -> Vec<T> {
    let rhs = Mat::from_fn(y.len(), 1, |i, _| y[i]);
    let x = a.matrix().qr().solve_lstsq(&rhs);
    (0..x.nrows()).map(|i| x[(i, 0)]).collect()
}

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

/// `A^H A + shift I` from a random dense `A`: Hermitian positive definite.
fn spd<T: Scalar + faer::traits::ComplexField>(
    n: usize,
    seed: u64,
    shift: f64,
) -> (Dense<T>, Mat<T>) {
    let a: Dense<T> = dense_random(n + 5, n, seed);
    let id = Identity::new([n]);
    let normal =
        NormalSystem::new(Some((&a as &dyn LinearOperator<T>, 1.0)), vec![&id], shift).unwrap();
    let m = to_dense(&normal);
    (Dense::new(m.clone()), m)
}

#[test]
fn cg_matches_cholesky_with_and_without_preconditioner() {
    let n = 30;
    let (m, mat) = spd::<f64>(n, 7, 0.5);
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
    let _ = m;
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

/// An orthogonal operator: a 2-level db2 wavelet transform on 16 x 16.
fn orthogonal() -> WaveletTransform<f64> {
    WaveletTransform::new([16, 16], Wavelet::Db2, 2).unwrap()
}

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
        .map(|&v| priors::soft_threshold(v, lambda))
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
    let terms = [AdmmTerm { g: &l1, k: &id }];
    admm(
        Some((&a, &y, 1.0)),
        &terms,
        &mut CgXUpdate::new(CgParams {
            tol: 1e-12,
            max_iter: 100,
        }),
        &mut x,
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
        &g,
        &a,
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

/// The indicator of `{p : |p_i|_2 <= 1}` (its prox is the group projection): the constraint of the
/// TV dual.
#[derive(Debug)]
struct UnitGroupBall(GroupL21);

impl Prox<f64> for UnitGroupBall {
    fn value(&self, _x: &[f64]) -> f64 {
        0.0
    }
    fn prox(&self, out: &mut [f64], x: &[f64], _tau: f64) -> Result<(), PriorError> {
        self.0.prox_conjugate(out, x, 1.0)
    }
}

fn tv_problem() -> (Vec<f64>, [usize; 2], f64) {
    let shape = [12, 14];
    let b: Vec<f64> = (0..168)
        .map(|i| {
            let (r, c) = (i / 14, i % 14);
            let step = if r > 5 && c > 4 { 1.0 } else { 0.0 };
            step + 0.2 * ((i * 7919 % 97) as f64 / 97.0 - 0.5)
        })
        .collect();
    (b, shape, 0.15)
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
        &l21,
        &grad,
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
    let terms = [AdmmTerm { g: &l21, k: &grad }];
    admm(
        Some((&id, &b, 1.0)),
        &terms,
        &mut CgXUpdate::new(CgParams {
            tol: 1e-12,
            max_iter: 200,
        }),
        &mut x,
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
    let tv_prior = tv.clone().with_params(TvParams {
        solver: TvSolver::Fgp { gap_tol: 1e-13 },
        max_iter: 200_000,
    });
    let tv_unit = TotalVariation::new(shape, 1.0, TvNorm::Isotropic)
        .unwrap()
        .with_params(TvParams {
            solver: TvSolver::Fgp { gap_tol: 1e-13 },
            max_iter: 200_000,
        });
    let _ = tv_prior;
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

/// `lambda h` from `h` (a test helper: the prox step scales).
#[derive(Debug)]
struct ScaledProx<'a>(&'a TotalVariation, f64);
impl Prox<f64> for ScaledProx<'_> {
    fn value(&self, x: &[f64]) -> f64 {
        self.1 * self.0.value(x)
    }
    fn prox(&self, out: &mut [f64], x: &[f64], tau: f64) -> Result<(), PriorError> {
        self.0.prox(out, x, tau * self.1)
    }
}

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
        &g,
        &a,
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
    let terms = [AdmmTerm { g: &g, k: &a }, AdmmTerm { g: &f, k: &id }];
    let mut xa = vec![0.0; 12];
    admm(
        None,
        &terms,
        &mut DenseXUpdate::new(),
        &mut xa,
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
        let terms = [AdmmTerm { g, k: &id }];
        admm(
            Some((&conv, &y, 1.0)),
            &terms,
            &mut DenseXUpdate::new(),
            &mut x,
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
        &pnp,
        &id,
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

#[test]
fn fft_dense_and_cg_x_updates_agree_on_a_circulant_deconvolution() {
    let shape = [16, 16];
    let kernel: Vec<f64> = vec![0.05, 0.1, 0.05, 0.1, 0.4, 0.1, 0.05, 0.1, 0.05];
    let conv = Convolution::new(shape, &kernel, [3, 3], ConvMode::Circular).unwrap();
    let grad = Gradient::new(shape, Boundary::Periodic).unwrap();
    let x_true: Vec<f64> = random_vector(256, &mut seeded_rng(18));
    let y = conv.apply_alloc(&x_true);
    let l21 = GroupL21::new(0.01, 2).unwrap();
    let terms = [AdmmTerm { g: &l21, k: &grad }];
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
    let terms = [AdmmTerm {
        g: &l21,
        k: &neumann,
    }];
    let mut x = vec![0.0; 256];
    let e = admm(
        Some((&conv, &y, 1.0)),
        &terms,
        &mut FftXUpdate::new(),
        &mut x,
        &params,
        &mut Monitor::new(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("not circulant"), "{e}");
}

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
        SolverError::NonFinite { index: 4, .. }
    ));
}

#[test]
fn monitor_records_history_reference_error_and_observer_stops() {
    let a: Dense<f64> = dense_random(40, 20, 21);
    let x_true: Vec<f64> = random_vector(20, &mut seeded_rng(22));
    let y = a.apply_alloc(&x_true);
    let f = LeastSquares::new(&a, &y).unwrap();
    let zero = priors::BoxConstraint::new(-10.0, 10.0).unwrap();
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
        .map(|&v| priors::soft_threshold(v, 0.3))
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
        &l21,
        &grad,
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
        &l21,
        &grad,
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
