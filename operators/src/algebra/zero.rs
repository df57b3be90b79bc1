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
    /// 0.
    fn norm_bound(&self) -> Option<f64> {
        Some(0.0)
    }
    fn apply_unchecked(&self, out: &mut [T], _x: &[T], _scratch: &mut [T]) {
        out.fill(T::zero());
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], _y: &[T], _scratch: &mut [T]) {
        out.fill(T::zero());
    }
}
