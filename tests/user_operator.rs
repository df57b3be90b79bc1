//! The README's "verifying your own operator" example, and the kit catching a wrong adjoint.

use clip::operators::testing::{check_operator, try_check_operator, CheckOptions};
use clip::operators::{check_lengths, LinearOperator, Scalar, Shape};

#[derive(Debug)]
struct Flip {
    shape: Shape,
}

impl<T: Scalar> LinearOperator<T> for Flip {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn apply(&self, out: &mut [T], x: &[T], s: &mut [T]) {
        check_lengths(self, out, x, s, false);
        for (o, v) in out.iter_mut().zip(x.iter().rev()) {
            *o = *v;
        }
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], s: &mut [T]) {
        self.apply(out, y, s)
    }
}

/// A one-step cyclic shift whose "adjoint" shifts the same way: a classic wrong adjoint.
#[derive(Debug)]
struct WrongShift {
    shape: Shape,
}

impl<T: Scalar> LinearOperator<T> for WrongShift {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn apply(&self, out: &mut [T], x: &[T], _s: &mut [T]) {
        let n = x.len();
        for i in 0..n {
            out[i] = x[(i + 1) % n];
        }
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], s: &mut [T]) {
        self.apply(out, y, s)
    }
}

/// An "operator" that leaves part of its output unwritten (reads garbage on a dirty buffer).
#[derive(Debug)]
struct LazyWriter {
    shape: Shape,
}

impl<T: Scalar> LinearOperator<T> for LazyWriter {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn apply(&self, out: &mut [T], x: &[T], _s: &mut [T]) {
        let n = x.len();
        out[..n - 1].copy_from_slice(&x[..n - 1]); // forgets the last entry
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], s: &mut [T]) {
        self.apply(out, y, s)
    }
}

#[test]
fn readme_example_passes_in_every_precision() {
    let flip = Flip {
        shape: Shape::new([5, 3]),
    };
    check_operator::<f64, _>(&flip);
    check_operator::<f32, _>(&flip);
    check_operator::<clip::operators::Complex<f64>, _>(&flip);
}

#[test]
fn the_kit_rejects_a_wrong_adjoint_and_an_unwritten_output() {
    let bad = try_check_operator::<f64, _>(
        &WrongShift {
            shape: Shape::new([7]),
        },
        &CheckOptions::default(),
    )
    .expect_err("wrong adjoint must fail");
    assert!(bad.report.dot_error > 1e-3, "{bad}");
    assert!(bad.failures.iter().any(|f| f.contains("dot test")));
    let lazy = try_check_operator::<f32, _>(
        &LazyWriter {
            shape: Shape::new([6]),
        },
        &CheckOptions::default(),
    )
    .expect_err("unwritten output must fail");
    assert!(lazy.failures.iter().any(|f| f.contains("rerun")), "{lazy}");
}
