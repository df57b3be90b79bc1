use crate::{LinearOperator, RealScalar, Scalar, Shape, SharedOperator};

/// `alpha A` for a scalar `alpha`.
///
/// Forward `out = alpha A x`, adjoint `out = conj(alpha) A^H y`.
#[derive(Debug, Clone)]
pub struct Scaled<T: Scalar> {
    alpha: T,
    op: SharedOperator<T>,
}

impl<T: Scalar> Scaled<T> {
    /// `alpha * op`.
    pub fn new(alpha: T, op: SharedOperator<T>) -> Self {
        Scaled { alpha, op }
    }
}

impl<T: Scalar> LinearOperator<T> for Scaled<T> {
    fn domain(&self) -> &Shape {
        self.op.domain()
    }
    fn range(&self) -> &Shape {
        self.op.range()
    }
    /// `|c| B` from the part's bound `B`.
    fn norm_bound(&self) -> Option<f64> {
        Some(self.alpha.modulus().to_f64_lossy() * self.op.norm_bound()?)
    }
    fn domain_space(&self) -> &dyn crate::VectorSpace {
        self.op.domain_space()
    }
    fn range_space(&self) -> &dyn crate::VectorSpace {
        self.op.range_space()
    }
    fn scratch_len(&self) -> usize {
        self.op.scratch_len()
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.op.apply(out, x, scratch);
        out.iter_mut().for_each(|o| *o *= self.alpha);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.op.apply_adjoint(out, y, scratch);
        let a = self.alpha.conj();
        out.iter_mut().for_each(|o| *o *= a);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.op.batch_scratch_len(batch)
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        self.op.apply_batch(out, x, batch, scratch);
        out.iter_mut().for_each(|o| *o *= self.alpha);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        self.op.apply_adjoint_batch(out, y, batch, scratch);
        let a = self.alpha.conj();
        out.iter_mut().for_each(|o| *o *= a);
    }
    fn name(&self) -> String {
        format!("Scaled({}, {})", self.alpha, self.op.name())
    }
}
