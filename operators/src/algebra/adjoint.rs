use crate::{LinearOperator, Scalar, Shape, SharedOperator};

/// The adjoint `A^H` of an operator, as an operator: forward is `A^H`, adjoint is `A`.
#[derive(Debug, Clone)]
pub struct Adjoint<T: Scalar> {
    op: SharedOperator<T>,
}

impl<T: Scalar> Adjoint<T> {
    /// `op^H`.
    pub fn new(op: SharedOperator<T>) -> Self {
        Adjoint { op }
    }
}

impl<T: Scalar> LinearOperator<T> for Adjoint<T> {
    fn domain(&self) -> &Shape {
        self.op.range()
    }
    fn range(&self) -> &Shape {
        self.op.domain()
    }
    /// The part's bound (`||A^H|| = ||A||`).
    fn norm_bound(&self) -> Option<f64> {
        self.op.norm_bound()
    }
    fn domain_space(&self) -> &dyn crate::VectorSpace {
        self.op.range_space()
    }
    fn range_space(&self) -> &dyn crate::VectorSpace {
        self.op.domain_space()
    }
    fn scratch_len(&self) -> usize {
        self.op.scratch_len()
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.op.apply_adjoint(out, x, scratch)
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.op.apply(out, y, scratch)
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.op.batch_scratch_len(batch)
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        self.op.apply_adjoint_batch(out, x, batch, scratch)
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        self.op.apply_batch(out, y, batch, scratch)
    }
    fn name(&self) -> String {
        format!("Adjoint({})", self.op.name())
    }
}
