//! Bad input to every solver and to the reconstruction layer (issue 6): NaN or Inf in data,
//! non-positive steps and weights, zero iteration counts and mismatched lengths each give a typed
//! error that names the problem, before any iteration; nothing panics and no NaN comes back.

use std::sync::Arc;

use clip::operators::algebra::{Diagonal, Identity};
use clip::operators::ParameterError;
use clip::priors::{L1Data, L1Norm, L2Data, LeastSquares, PriorError, Prox, SeparableSum};
use clip::solvers::*;

fn diag(n: usize) -> Diagonal<f64> {
    Diagonal::new((1..=n).map(|i| i as f64).collect(), [n]).unwrap()
}

fn assert_invalid<T>(r: Result<T, SolverError>, name: &str) {
    match r {
        Err(SolverError::InvalidParameter(ParameterError { name: got, .. })) => {
            assert_eq!(got, name)
        }
        Err(e) => panic!("expected an invalid {name}, got {e}"),
        Ok(_) => panic!("expected an invalid {name}, got Ok"),
    }
}

/// A non-finite value at `index`, refused by a solver or by a prior (data terms live in
/// `priors`, so their refusals arrive wrapped).
fn assert_non_finite<T>(r: Result<T, SolverError>, index: usize) {
    match r {
        Err(SolverError::NonFinite {
            index: got,
            context,
        })
        | Err(SolverError::Prior(PriorError::NonFinite {
            index: got,
            context,
        })) => {
            assert_eq!(got, index, "{context}");
            assert!(!context.is_empty());
        }
        Err(e) => panic!("expected non-finite at {index}, got {e}"),
        Ok(_) => panic!("expected non-finite at {index}, got Ok"),
    }
}

fn assert_length<T>(r: Result<T, SolverError>) {
    assert!(
        matches!(
            r,
            Err(SolverError::LengthMismatch { .. })
                | Err(SolverError::Prior(PriorError::LengthMismatch { .. }))
        ),
        "expected a length mismatch"
    );
}

#[test]
fn cg_and_cgls() {
    let m = diag(4);
    let mut x = vec![0.0; 4];
    let mon = || Monitor::new();
    assert_non_finite(
        cg(
            &m,
            &[1.0, f64::NAN, 0.0, 0.0],
            &mut x,
            None,
            &CgParams::default(),
            &mut mon(),
        ),
        1,
    );
    assert_non_finite(
        cg(
            &m,
            &[1.0; 4],
            &mut [0.0, 0.0, f64::INFINITY, 0.0],
            None,
            &CgParams::default(),
            &mut mon(),
        ),
        2,
    );
    assert_invalid(
        cg(
            &m,
            &[1.0; 4],
            &mut x,
            None,
            &CgParams {
                tol: f64::NAN,
                max_iter: 5,
            },
            &mut mon(),
        ),
        "tol",
    );
    assert_invalid(
        cg(
            &m,
            &[1.0; 4],
            &mut x,
            None,
            &CgParams {
                tol: 1e-6,
                max_iter: 0,
            },
            &mut mon(),
        ),
        "max_iter",
    );
    assert_length(cg(
        &m,
        &[1.0; 3],
        &mut x,
        None,
        &CgParams::default(),
        &mut mon(),
    ));
    assert_length(cg(
        &m,
        &[1.0; 4],
        &mut [0.0; 5],
        None,
        &CgParams::default(),
        &mut mon(),
    ));
    let p = diag(3);
    assert_length(cg(
        &m,
        &[1.0; 4],
        &mut x,
        Some(&p),
        &CgParams::default(),
        &mut mon(),
    ));
    assert_non_finite(
        cgls(
            &m,
            &[f64::NAN; 4],
            &mut x,
            &CglsParams::default(),
            &mut mon(),
        ),
        0,
    );
    assert_invalid(
        cgls(
            &m,
            &[1.0; 4],
            &mut x,
            &CglsParams {
                damping: -1.0,
                ..Default::default()
            },
            &mut mon(),
        ),
        "damping",
    );
    assert_length(cgls(
        &m,
        &[1.0; 2],
        &mut x,
        &CglsParams::default(),
        &mut mon(),
    ));
    // A reference of the wrong length or with NaN is refused too.
    let r = [1.0; 3];
    assert_length(cg(
        &m,
        &[1.0; 4],
        &mut x,
        None,
        &CgParams::default(),
        &mut Monitor::new().with_reference(&r),
    ));
    let r = [0.0, f64::NAN, 0.0, 0.0];
    assert_non_finite(
        cg(
            &m,
            &[1.0; 4],
            &mut x,
            None,
            &CgParams::default(),
            &mut Monitor::new().with_reference(&r),
        ),
        1,
    );
}

#[test]
fn fista_pdhg_admm_red() {
    let a = diag(4);
    let y = [1.0, 2.0, 3.0, 4.0];
    let l1 = L1Norm::new(0.1).unwrap();
    let mut x = vec![0.0; 4];
    let f = LeastSquares::new(&a, &y).unwrap();
    assert_non_finite(
        LeastSquares::new(&a, &[1.0, f64::NEG_INFINITY, 0.0, 0.0]).map_err(SolverError::from),
        1,
    );
    assert_length(LeastSquares::new(&a, &[1.0; 3]).map_err(SolverError::from));
    let single = SplitTerms::single(&l1, Arc::new(a.clone())).unwrap();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_invalid(
            fista(
                &f,
                &l1,
                &mut x,
                &FistaParams {
                    step: Some(bad),
                    ..Default::default()
                },
                &mut Monitor::new(),
            ),
            "step",
        );
        assert_invalid(
            pdhg(
                None,
                &single,
                &mut x,
                None,
                &PdhgParams {
                    tau: Some(bad),
                    sigma: Some(0.1),
                    ..Default::default()
                },
                &mut Monitor::new(),
            ),
            "tau",
        );
        assert_invalid(
            pdhg(
                None,
                &single,
                &mut x,
                None,
                &PdhgParams {
                    tau: Some(0.1),
                    sigma: Some(bad),
                    ..Default::default()
                },
                &mut Monitor::new(),
            ),
            "sigma",
        );
        let terms = SplitTerms::single(&l1, Arc::new(Identity::new([4]))).unwrap();
        assert_invalid(
            admm(
                Some((&a, &y, 1.0)),
                &terms,
                &mut CgXUpdate::default(),
                &mut x,
                None,
                &AdmmParams {
                    rho: bad,
                    ..Default::default()
                },
                &mut Monitor::new(),
            ),
            "rho",
        );
        let den = clip::priors::ProxDenoiser::new(L1Norm::new(0.1).unwrap());
        assert_invalid(
            red(
                &a,
                &y,
                &den,
                &mut x,
                &RedParams {
                    lambda: bad,
                    ..Default::default()
                },
                &mut Monitor::new(),
            ),
            "lambda",
        );
        assert_invalid(
            red(
                &a,
                &y,
                &den,
                &mut x,
                &RedParams {
                    sigma: bad,
                    ..Default::default()
                },
                &mut Monitor::new(),
            ),
            "sigma",
        );
        assert!(L2Data::new(y.to_vec(), bad).is_err() && L1Data::new(y.to_vec(), bad).is_err());
        assert!(PlugAndPlay::new(den.clone(), bad).is_err());
    }
    assert_invalid(
        fista(
            &f,
            &l1,
            &mut x,
            &FistaParams {
                max_iter: 0,
                ..Default::default()
            },
            &mut Monitor::new(),
        ),
        "max_iter",
    );
    assert_invalid(
        pdhg(
            None,
            &single,
            &mut x,
            None,
            &PdhgParams {
                theta: 1.5,
                ..Default::default()
            },
            &mut Monitor::new(),
        ),
        "theta",
    );
    assert_length(fista(
        &f,
        &l1,
        &mut [0.0; 3],
        &FistaParams::default(),
        &mut Monitor::new(),
    ));
    assert_length(pdhg(
        None,
        &single,
        &mut x,
        Some(&mut [0.0; 2]),
        &PdhgParams::default(),
        &mut Monitor::new(),
    ));
    assert_non_finite(
        pdhg(
            None,
            &single,
            &mut x,
            Some(&mut [0.0, 0.0, 0.0, f64::NAN]),
            &PdhgParams::default(),
            &mut Monitor::new(),
        ),
        3,
    );
    assert_non_finite(
        fista(
            &f,
            &l1,
            &mut [f64::NAN, 0.0, 0.0, 0.0],
            &FistaParams::default(),
            &mut Monitor::new(),
        ),
        0,
    );
    // ADMM and PDHG take their terms as SplitTerms, which refuses an empty list.
    assert_invalid(SplitTerms::<f64>::new(vec![]), "terms");
    assert!(L2Data::new(vec![f64::NAN], 1.0).is_err());
    // Proxes refuse bad steps as typed prior errors, surfaced by the solvers.
    let l2 = L2Data::new(y.to_vec(), 1.0).unwrap();
    assert!(l2.prox(&mut [0.0; 4], &y, 0.0).is_err());
    assert!(l2.prox(&mut [0.0; 3], &y, 1.0).is_err());
    assert!(SeparableSum::<f64>::new(vec![]).is_err());
}
