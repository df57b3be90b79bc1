use crate::{LinearOperator, Scalar, Shape};

/// The identity `I x = x` on a shape (its own adjoint).
#[derive(Debug, Clone)]
pub struct Identity {
    shape: Shape,
}

impl Identity {
    /// The identity on `shape`.
    pub fn new(shape: impl Into<Shape>) -> Self {
        Identity {
            shape: shape.into(),
        }
    }
}

impl<T: Scalar> LinearOperator<T> for Identity {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    /// 1.
    fn norm_bound(&self) -> Option<f64> {
        Some(1.0)
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        out.copy_from_slice(x);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        out.copy_from_slice(y);
    }
}
