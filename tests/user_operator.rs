//! The README's "verifying your own operator" example, the kit catching a wrong adjoint, and the
//! trait enforcing its contract: a kernel never sees wrong lengths.

use clip::operators::testing::{check_operator, try_check_operator, CheckOptions};
use clip::operators::{LinearOperator, Scalar, Shape};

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
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _s: &mut [T]) {
        for (o, v) in out.iter_mut().zip(x.iter().rev()) {
            *o = *v;
        }
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], s: &mut [T]) {
        self.apply_unchecked(out, y, s)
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
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _s: &mut [T]) {
        let n = x.len();
        for i in 0..n {
            out[i] = x[(i + 1) % n];
        }
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], s: &mut [T]) {
        self.apply_unchecked(out, y, s)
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
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _s: &mut [T]) {
        let n = x.len();
        out[..n - 1].copy_from_slice(&x[..n - 1]); // forgets the last entry
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], s: &mut [T]) {
        self.apply_unchecked(out, y, s)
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

/// An operator that overrides the checked `apply` with one that skips the length check.
#[derive(Debug)]
struct Unchecked {
    shape: Shape,
}

impl<T: Scalar> LinearOperator<T> for Unchecked {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _s: &mut [T]) {
        for (o, v) in out.iter_mut().zip(x) {
            *o = *v;
        }
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], s: &mut [T]) {
        self.apply_unchecked(out, y, s)
    }
    fn apply(&self, out: &mut [T], x: &[T], s: &mut [T]) {
        self.apply_unchecked(out, x, s)
    }
}

/// The provided `apply`, `apply_adjoint` and batched forms check every length before a kernel
/// runs, for an operator that wrote no check of its own (the kernels above do not check).
#[test]
fn the_provided_methods_check_the_lengths_for_every_kernel() {
    let flip = Flip {
        shape: Shape::new([4]),
    };
    let calls: [Box<dyn Fn() + std::panic::RefUnwindSafe>; 4] = [
        Box::new(|| LinearOperator::<f64>::apply(&flip, &mut [0.0; 5], &[0.0; 4], &mut [])),
        Box::new(|| LinearOperator::<f64>::apply_adjoint(&flip, &mut [0.0; 4], &[0.0; 3], &mut [])),
        Box::new(|| {
            let mut scratch = vec![0.0; LinearOperator::<f64>::batch_scratch_len(&flip, 2)];
            LinearOperator::<f64>::apply_batch(&flip, &mut [0.0; 8], &[0.0; 7], 2, &mut scratch)
        }),
        Box::new(|| {
            LinearOperator::<f64>::apply_adjoint_batch(&flip, &mut [0.0; 8], &[0.0; 8], 2, &mut [])
        }),
    ];
    for (k, call) in calls.iter().enumerate() {
        let caught = std::panic::catch_unwind(call);
        assert!(caught.is_err(), "call {k} ran with wrong lengths");
    }
    // Right lengths run.
    let mut out = [0.0; 4];
    LinearOperator::<f64>::apply(&flip, &mut out, &[1.0, 2.0, 3.0, 4.0], &mut []);
    assert_eq!(out, [4.0, 3.0, 2.0, 1.0]);
}

/// The kit catches an operator that overrides the checked methods.
#[test]
fn the_kit_rejects_an_override_that_skips_the_check() {
    let e = try_check_operator::<f64, _>(
        &Unchecked {
            shape: Shape::new([6]),
        },
        &CheckOptions::default(),
    )
    .expect_err("an unchecked apply must fail the check");
    assert!(!e.report.refuses_wrong_lengths);
    assert!(e.failures.iter().any(|f| f.contains("wrong length")), "{e}");
}
