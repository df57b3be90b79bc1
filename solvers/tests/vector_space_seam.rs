//! Every solver takes its sums through the operators' [`VectorSpace`]s (the seam the MPI layer
//! plugs into), checked without MPI: an operator whose spaces say "two processes, each holding
//! this very part" describes the problem `blockdiag(A, A) x2 = [y; y]` with `x2 = [x; x]`. Its
//! solution is the single problem's, and every sum over the whole vectors is twice the single
//! problem's: objective values double, while the relative residuals (ratios of sums) and so the
//! iterates do not change. A solver that took a sum past the seam would report the single
//! objective (or, for a norm in a ratio, a different iterate).

use std::sync::Arc;

use clip_operators::algebra::{Dense, Identity};
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::{LinearOperator, Shape, SharedOperator, VectorSpace};
use clip_priors::{L1Norm, LeastSquares, NonNegativeL1};
use clip_solvers::{
    admm, cg, cgls, fista, pdhg, AdmmParams, CgParams, CgXUpdate, CglsParams, FistaParams, Monitor,
    PdhgParams, Restart, SplitTerms,
};

/// Two processes holding equal parts: every partial sum doubles.
#[derive(Debug)]
struct TwoEqualParts;

impl VectorSpace for TwoEqualParts {
    fn sum_partials(&self, partials: &mut [f64]) {
        partials.iter_mut().for_each(|p| *p *= 2.0);
    }
    fn is_distributed(&self) -> bool {
        true
    }
}

/// `A` with both spaces [`TwoEqualParts`].
#[derive(Debug)]
struct Twice(SharedOperator<f64>);

impl LinearOperator<f64> for Twice {
    fn domain(&self) -> &Shape {
        self.0.domain()
    }
    fn range(&self) -> &Shape {
        self.0.range()
    }
    fn domain_space(&self) -> &dyn VectorSpace {
        &TwoEqualParts
    }
    fn range_space(&self) -> &dyn VectorSpace {
        &TwoEqualParts
    }
    fn scratch_len(&self) -> usize {
        self.0.scratch_len()
    }
    fn apply_unchecked(&self, out: &mut [f64], x: &[f64], scratch: &mut [f64]) {
        self.0.apply(out, x, scratch)
    }
    fn apply_adjoint_unchecked(&self, out: &mut [f64], y: &[f64], scratch: &mut [f64]) {
        self.0.apply_adjoint(out, y, scratch)
    }
}

fn matrix(rows: usize, cols: usize, seed: u64) -> SharedOperator<f64> {
    let data: Vec<f64> = random_vector(rows * cols, &mut seeded_rng(seed));
    Arc::new(Dense::from_row_major(rows, cols, &data).unwrap())
}

fn assert_twice(twice: f64, once: f64, what: &str) {
    assert!(
        (twice - 2.0 * once).abs() <= 1e-12 * once.abs(),
        "{what}: objective {twice} over two parts, {once} over one"
    );
}

fn assert_same(a: &[f64], b: &[f64], what: &str) {
    let d = clip_operators::distance_f64(a, b);
    assert!(
        d <= 1e-12 * clip_operators::norm_f64(b),
        "{what}: iterates differ by {d:e}"
    );
}

#[test]
fn cgls_and_cg_sum_through_the_spaces() {
    let a = matrix(20, 8, 1);
    let y: Vec<f64> = random_vector(20, &mut seeded_rng(2));
    let params = CglsParams {
        max_iter: 6,
        tol: 0.0,
        ..Default::default()
    };
    let (mut x1, mut x2) = (vec![0.0; 8], vec![0.0; 8]);
    let one = cgls(&a, &y, &mut x1, &params, &mut Monitor::new()).unwrap();
    let two = cgls(&Twice(a.clone()), &y, &mut x2, &params, &mut Monitor::new()).unwrap();
    assert_twice(two.summary.objective, one.summary.objective, "cgls");
    assert_same(&x2, &x1, "cgls");

    // CG on the normal system M = A^T A (symmetric positive definite).
    let m = clip_solvers::NormalSystem::new(Some((a.as_ref(), 1.0)), vec![], 1e-3).unwrap();
    let m: SharedOperator<f64> = Arc::new(
        clip_operators::algebra::Dense::from_row_major(
            8,
            8,
            &clip_operators::analysis::to_dense_row_major(&m, false),
        )
        .unwrap(),
    );
    let b: Vec<f64> = random_vector(8, &mut seeded_rng(3));
    let params = CgParams {
        max_iter: 5,
        tol: 0.0,
    };
    let (mut x1, mut x2) = (vec![0.0; 8], vec![0.0; 8]);
    let one = cg(m.as_ref(), &b, &mut x1, None, &params, &mut Monitor::new()).unwrap();
    let two = cg(&Twice(m), &b, &mut x2, None, &params, &mut Monitor::new()).unwrap();
    assert_twice(two.summary.objective, one.summary.objective, "cg");
    assert_same(&x2, &x1, "cg");
}

#[test]
fn fista_sums_through_the_spaces_on_both_paths() {
    let a = matrix(16, 10, 4);
    let y: Vec<f64> = random_vector(16, &mut seeded_rng(5));
    let prior = NonNegativeL1::new(0.05).unwrap();
    let twice = Twice(a.clone());
    // The fused element-wise tail, then gradient restart with backtracking.
    for (restart, backtracking) in [(Restart::Never, false), (Restart::Gradient, true)] {
        let params = FistaParams {
            restart,
            backtracking,
            tol: 0.0,
            max_iter: 25,
            step: Some(0.05),
        };
        let (mut x1, mut x2) = (vec![0.0; 10], vec![0.0; 10]);
        let f1 = LeastSquares::new(a.as_ref(), &y).unwrap();
        let f2 = LeastSquares::new(&twice, &y).unwrap();
        let one = fista(&f1, &prior, &mut x1, &params, &mut Monitor::new()).unwrap();
        let two = fista(&f2, &prior, &mut x2, &params, &mut Monitor::new()).unwrap();
        assert_twice(two.summary.objective, one.summary.objective, "fista");
        assert_same(&x2, &x1, "fista");
        assert_eq!(two.restarts, one.restarts, "fista restarts");
    }
}

#[test]
fn pdhg_and_admm_sum_through_the_spaces() {
    let a = matrix(12, 9, 6);
    let y: Vec<f64> = random_vector(12, &mut seeded_rng(7));
    let data = clip_priors::L2Data::new(y.clone(), 1.0).unwrap();
    let l1 = L1Norm::new(0.1).unwrap();
    let params = PdhgParams {
        tau: Some(0.2),
        sigma: Some(0.2),
        tol: 0.0,
        max_iter: 30,
        ..Default::default()
    };
    let run_pdhg = |k: SharedOperator<f64>| {
        let terms = SplitTerms::single(&data, k).unwrap();
        let mut x = vec![0.0; 9];
        let info = pdhg(
            Some(&l1),
            &terms,
            &mut x,
            None,
            &params,
            &mut Monitor::new(),
        )
        .unwrap();
        (x, info.summary.objective)
    };
    let (x1, o1) = run_pdhg(a.clone());
    let (x2, o2) = run_pdhg(Arc::new(Twice(a.clone())));
    assert_twice(o2, o1, "pdhg");
    assert_same(&x2, &x1, "pdhg");

    let params = AdmmParams {
        max_iter: 20,
        tol: 0.0,
        ..Default::default()
    };
    let inner = CgParams {
        max_iter: 50,
        tol: 1e-12,
    };
    let run_admm = |a: &dyn LinearOperator<f64>, k: SharedOperator<f64>| {
        let terms = SplitTerms::single(&l1, k).unwrap();
        let mut x = vec![0.0; 9];
        let info = admm(
            Some((a, &y, 1.0)),
            &terms,
            &mut CgXUpdate::new(inner),
            &mut x,
            None,
            &params,
            &mut Monitor::new(),
        )
        .unwrap();
        (x, info.summary.objective)
    };
    let (x1, o1) = run_admm(a.as_ref(), Arc::new(Identity::new([9])));
    let (x2, o2) = run_admm(
        &Twice(a.clone()),
        Arc::new(Twice(Arc::new(Identity::new([9])))),
    );
    assert_twice(o2, o1, "admm");
    assert_same(&x2, &x1, "admm");
}
