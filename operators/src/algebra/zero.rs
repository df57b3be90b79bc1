use crate::operator::check_lengths;
use crate::{LinearOperator, Scalar, Shape};

/// The zero map `0 : K^domain -> K^range` (its adjoint is the zero map back).
#[derive(Debug, Clone)]
pub struct Zero {
    domain: Shape,
    range: Shape,
}

impl Zero {
    /// The zero map between two shapes.
    pub fn new(domain: impl Into<Shape>, range: impl Into<Shape>) -> Self {
        Zero {
            domain: domain.into(),
            range: range.into(),
        }
    }
}

impl<T: Scalar> LinearOperator<T> for Zero {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        check_lengths(self, out, x, scratch, false);
        out.fill(T::zero());
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        check_lengths(self, out, y, scratch, true);
        out.fill(T::zero());
    }
}
