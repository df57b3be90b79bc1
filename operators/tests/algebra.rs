//! The lazy algebra: every composite passes `check_operator` in all four precisions, equals the
//! product/sum/stack of the dense matrices of its parts, and rejects mismatched shapes by name.

use std::sync::Arc;

use clip_operators::algebra::*;
use clip_operators::analysis::to_dense;
use clip_operators::testing::{
    check_operator, random_vector, seeded_rng, try_check_operator, CheckOptions,
};
use clip_operators::transforms::{Boundary, FiniteDifference, Gradient};
use clip_operators::{LinearOperator, OperatorError, Scalar, SharedOperator};
use faer::Mat;
use num_complex::Complex;

fn dense_op<T: Scalar + faer::traits::ComplexField>(
    rows: usize,
    cols: usize,
    seed: u64,
) -> SharedOperator<T> {
    let data: Vec<T> = random_vector(rows * cols, &mut seeded_rng(seed));
    Arc::new(Dense::from_row_major(rows, cols, &data).unwrap())
}

fn composites<T: Scalar + faer::traits::ComplexField>() -> Vec<SharedOperator<T>> {
    let a = dense_op::<T>(5, 7, 1);
    let b = dense_op::<T>(7, 4, 2);
    let c = dense_op::<T>(5, 7, 3);
    let d =
        Arc::new(FiniteDifference::new([3, 4], 1, Boundary::Neumann).unwrap()) as SharedOperator<T>;
    let diag: Vec<T> = random_vector(12, &mut seeded_rng(4));
    vec![
        Arc::new(Compose::new(a.clone(), b.clone()).unwrap()),
        Arc::new(Stack::sum(vec![a.clone(), c.clone()]).unwrap()),
        Arc::new(Scaled::new(T::from_c64(Complex::new(0.5, -2.0)), a.clone())),
        Arc::new(Adjoint::new(a.clone())),
        Arc::new(Stack::block_diagonal(vec![a.clone(), b.clone(), d.clone()]).unwrap()),
        Arc::new(Stack::vertical(vec![a.clone(), c.clone()]).unwrap()),
        // Single-part stacks and sums (the adjoint of a one-part VStack once split an empty scratch).
        Arc::new(Stack::vertical(vec![a.clone()]).unwrap()),
        Arc::new(Stack::horizontal(vec![b.clone()]).unwrap()),
        Arc::new(Stack::sum(vec![c.clone()]).unwrap()),
        Arc::new(Crop::new([3, 4], &[1, 1], [2, 3]).unwrap()),
        Arc::new(Crop::new([3, 4, 5], &[0, 2, 1], [3, 1, 3]).unwrap()),
        Arc::new(Stack::horizontal(vec![a.clone(), c.clone(), dense_op::<T>(5, 2, 5)]).unwrap()),
        Arc::new(Identity::new([3, 4])),
        Arc::new(Zero::new([3, 4], [5])),
        Arc::new(Diagonal::new(diag, [3, 4]).unwrap()),
        Arc::new(Mask::new((0..12).map(|i| i % 3 != 0).collect(), [3, 4]).unwrap()),
        Arc::new(Restriction::new([3, 4], vec![0, 5, 5, 11, 2]).unwrap()),
        Arc::new(Reshape::new([3, 4], [2, 6]).unwrap()),
        Arc::new(Kronecker::new(a.clone(), d.clone())),
        Arc::new(Kronecker::new(
            b,
            Arc::new(Gradient::new([2, 3], Boundary::Periodic).unwrap()),
        )),
        a,
    ]
}

fn check_all<T: Scalar + faer::traits::ComplexField>() {
    for op in composites::<T>() {
        let r = check_operator(&*op);
        assert!(
            r.dense_error.is_some(),
            "{} should be small enough to materialise",
            r.name
        );
    }
}

#[test]
fn composites_pass_check_operator_f32() {
    check_all::<f32>();
}
#[test]
fn composites_pass_check_operator_f64() {
    check_all::<f64>();
}
#[test]
fn composites_pass_check_operator_c32() {
    check_all::<Complex<f32>>();
}
#[test]
fn composites_pass_check_operator_c64() {
    check_all::<Complex<f64>>();
}

fn max_diff(a: &Mat<Complex<f64>>, b: &Mat<Complex<f64>>) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let mut m: f64 = 0.0;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            m = m.max((a[(i, j)] - b[(i, j)]).norm());
        }
    }
    m
}

fn kron(a: &Mat<Complex<f64>>, b: &Mat<Complex<f64>>) -> Mat<Complex<f64>> {
    Mat::from_fn(a.nrows() * b.nrows(), a.ncols() * b.ncols(), |i, j| {
        a[(i / b.nrows(), j / b.ncols())] * b[(i % b.nrows(), j % b.ncols())]
    })
}

#[test]
fn composites_equal_the_algebra_of_their_dense_matrices() {
    type C = Complex<f64>;
    let a = dense_op::<C>(5, 7, 1);
    let b = dense_op::<C>(7, 4, 2);
    let c = dense_op::<C>(5, 7, 3);
    let (da, db, dc) = (to_dense(&*a), to_dense(&*b), to_dense(&*c));
    let alpha = C::new(0.3, -1.1);

    let compose = to_dense(&Compose::new(a.clone(), b.clone()).unwrap());
    assert!(max_diff(&compose, &(&da * &db)) < 1e-13);
    let sum = to_dense(&Stack::sum(vec![a.clone(), c.clone()]).unwrap());
    assert!(max_diff(&sum, &(&da + &dc)) < 1e-13);
    let scaled = to_dense(&Scaled::new(alpha, a.clone()));
    assert!(max_diff(&scaled, &Mat::from_fn(5, 7, |i, j| alpha * da[(i, j)])) < 1e-13);
    let adj = to_dense(&Adjoint::new(a.clone()));
    assert!(max_diff(&adj, &da.adjoint().to_owned()) < 1e-13);
    let kr = to_dense(&Kronecker::new(a.clone(), b.clone()));
    assert!(max_diff(&kr, &kron(&da, &db)) < 1e-12);

    let bd = to_dense(&Stack::block_diagonal(vec![a.clone(), b.clone()]).unwrap());
    let expect = Mat::from_fn(12, 11, |i, j| match (i < 5, j < 7) {
        (true, true) => da[(i, j)],
        (false, false) => db[(i - 5, j - 7)],
        _ => C::new(0.0, 0.0),
    });
    assert!(max_diff(&bd, &expect) < 1e-13);
    let vs = to_dense(&Stack::vertical(vec![a.clone(), c.clone()]).unwrap());
    let expect = Mat::from_fn(
        10,
        7,
        |i, j| if i < 5 { da[(i, j)] } else { dc[(i - 5, j)] },
    );
    assert!(max_diff(&vs, &expect) < 1e-13);
    let hs = to_dense(&Stack::horizontal(vec![a, c]).unwrap());
    let expect = Mat::from_fn(
        5,
        14,
        |i, j| if j < 7 { da[(i, j)] } else { dc[(i, j - 7)] },
    );
    assert!(max_diff(&hs, &expect) < 1e-13);
}

#[test]
fn stacked_shapes_keep_structure_when_parts_agree() {
    let g: SharedOperator<f64> = Arc::new(Identity::new([4, 5]));
    let bd = Stack::block_diagonal(vec![g.clone(), g.clone(), g.clone()]).unwrap();
    assert_eq!(
        clip_operators::LinearOperator::domain(&bd).dims(),
        &[3, 4, 5]
    );
    let vs = Stack::vertical(vec![g.clone(), g.clone()]).unwrap();
    assert_eq!(
        clip_operators::LinearOperator::range(&vs).dims(),
        &[2, 4, 5]
    );
    let mixed = Stack::block_diagonal(vec![g, Arc::new(Identity::new([3]))]).unwrap();
    assert_eq!(clip_operators::LinearOperator::domain(&mixed).dims(), &[23]);
}

fn assert_names_both(err: OperatorError, a: &str, b: &str) {
    let msg = err.to_string();
    assert!(
        msg.contains(a) && msg.contains(b),
        "{msg} should name {a} and {b}"
    );
}

#[test]
fn mismatched_shapes_are_errors_naming_both_shapes() {
    let a = dense_op::<f64>(5, 7, 1);
    let b = dense_op::<f64>(6, 4, 2);
    assert_names_both(
        Compose::new(a.clone(), b.clone()).unwrap_err(),
        "[6]",
        "[7]",
    );
    assert_names_both(
        Stack::sum(vec![a.clone(), b.clone()]).unwrap_err(),
        "[7]",
        "[4]",
    );
    assert_names_both(
        Stack::vertical(vec![a.clone(), b.clone()]).unwrap_err(),
        "[7]",
        "[4]",
    );
    assert_names_both(
        Stack::horizontal(vec![a.clone(), b.clone()]).unwrap_err(),
        "[5]",
        "[6]",
    );
    assert_names_both(
        Diagonal::new(vec![1.0; 5], [2, 3]).unwrap_err(),
        "[5]",
        "[2, 3]",
    );
    assert_names_both(
        Mask::new(vec![true; 5], [2, 3]).unwrap_err(),
        "[5]",
        "[2, 3]",
    );
    assert_names_both(Reshape::new([2, 3], [7]).unwrap_err(), "[2, 3]", "[7]");
    assert!(Restriction::new([2, 3], vec![6]).is_err());
    assert!(Stack::<f64>::block_diagonal(vec![]).is_err());
    assert!(Dense::<f64>::from_row_major(2, 3, &[1.0; 5]).is_err());
}

/// Found by the composition-tree property: `D R` with `R` repeating one sample is the zero map, but
/// its f32 adjoint leaves `O(eps)` residues; the kit normalises a zero norm estimate as 1 instead
/// of reporting an infinite relative error.
#[test]
fn a_composite_that_cancels_to_zero_passes_in_f32() {
    let r: SharedOperator<Complex<f32>> = Arc::new(Restriction::new([1], vec![0, 0, 0]).unwrap());
    let d: SharedOperator<Complex<f32>> = Arc::new(Gradient::new([3], Boundary::Neumann).unwrap());
    let op = Compose::new(d, Arc::new(Scaled::new(Complex::new(0.149, -0.236), r))).unwrap();
    let report = check_operator(&op);
    assert_eq!(report.opnorm.norm, 0.0);
    assert!(report.dot_error <= 1e-5);
}

#[test]
fn crop_extracts_the_window_and_pads_it_back() {
    let x: Vec<f64> = (0..60).map(|v| v as f64).collect();
    let crop = Crop::<f64>::new([3, 4, 5], &[1, 2, 1], [2, 2, 3]).unwrap();
    let y = crop.apply_alloc(&x);
    let mut expect = Vec::new();
    for i in 1..3 {
        for j in 2..4 {
            for k in 1..4 {
                expect.push(x[(i * 4 + j) * 5 + k]);
            }
        }
    }
    assert_eq!(y, expect);
    let back = crop.apply_adjoint_alloc(&y);
    let kept: f64 = back.iter().sum();
    assert_eq!(kept, expect.iter().sum::<f64>());
    assert!(Crop::<f64>::new([3, 4], &[2, 0], [2, 4]).is_err());
    assert!(Crop::<f64>::new([3, 4], &[0, 0], [2]).is_err());
}

/// Found by the composition-tree property: the adjoint of `M D [R; I]` on a one-element domain
/// (`R` repeats the sample, `D` a periodic difference, `M` a dense bridge) is zero in exact
/// arithmetic but leaves `1e-16` rounding residues, and its norm estimate is a residue too; the
/// kit's norm floor keeps that from reading as an `O(1)` error, while the wrong adjoint of an
/// operator of norm `1e-6` still fails.
#[test]
fn a_composite_at_rounding_level_passes_and_a_tiny_wrong_adjoint_fails() {
    use clip_operators::testing::strategies::{build_tree, LeafSpec, TreeSpec};
    use clip_operators::transforms::Boundary;
    let spec = TreeSpec::Adjoint(Box::new(TreeSpec::Compose(
        Box::new(TreeSpec::Leaf(LeafSpec::Difference {
            axis: 0,
            boundary: Boundary::Periodic,
        })),
        Box::new(TreeSpec::VStack(
            Box::new(TreeSpec::Leaf(LeafSpec::Restriction { count: 5, seed: 0 })),
            Box::new(TreeSpec::Leaf(LeafSpec::Identity)),
        )),
    )));
    let op = build_tree::<f64>(&spec, &clip_operators::Shape::new([1]));
    let report = check_operator(&*op);
    assert!(report.opnorm.norm < 1e-12, "{}", report.opnorm.norm);
    // A tiny operator with a wrong adjoint: A = 1e-6 [[0, 1], [0, 0]], "A^H" = A.
    let lying = LyingTiny {
        shape: clip_operators::Shape::new([2]),
    };
    let e = try_check_operator(&lying, &CheckOptions::default()).unwrap_err();
    assert!(e.failures.iter().any(|f| f.contains("dot test")), "{e}");
}

/// `A = 1e-6 [[0, 1], [0, 0]]` whose "adjoint" applies `A` again.
#[derive(Debug)]
struct LyingTiny {
    shape: clip_operators::Shape,
}

impl LinearOperator<f64> for LyingTiny {
    fn domain(&self) -> &clip_operators::Shape {
        &self.shape
    }
    fn range(&self) -> &clip_operators::Shape {
        &self.shape
    }
    fn apply_unchecked(&self, out: &mut [f64], x: &[f64], _s: &mut [f64]) {
        out[0] = 1e-6 * x[1];
        out[1] = 0.0;
    }
    fn apply_adjoint_unchecked(&self, out: &mut [f64], y: &[f64], s: &mut [f64]) {
        self.apply_unchecked(out, y, s)
    }
}
