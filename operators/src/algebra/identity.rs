use crate::operator::check_lengths;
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
    fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        check_lengths(self, out, x, scratch, false);
        out.copy_from_slice(x);
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        check_lengths(self, out, y, scratch, true);
        out.copy_from_slice(y);
    }
}
