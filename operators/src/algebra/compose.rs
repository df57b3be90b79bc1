use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// Composition `A B` (apply `B`, then `A`).
///
/// Forward `out = A (B x)`, adjoint `out = B^H (A^H y)`; the intermediate lives in scratch.
#[derive(Debug, Clone)]
pub struct Compose<T: Scalar> {
    outer: SharedOperator<T>,
    inner: SharedOperator<T>,
}

impl<T: Scalar> Compose<T> {
    /// `outer ∘ inner`; the range of `inner` must equal the domain of `outer`.
    pub fn new(outer: SharedOperator<T>, inner: SharedOperator<T>) -> Result<Self, OperatorError> {
        if inner.range() != outer.domain() {
            return Err(OperatorError::mismatch(
                "Compose: range of the inner operator vs domain of the outer",
                inner.range(),
                outer.domain(),
            ));
        }
        Ok(Compose { outer, inner })
    }
    /// The operator applied last.
    pub fn outer(&self) -> &SharedOperator<T> {
        &self.outer
    }
    /// The operator applied first.
    pub fn inner(&self) -> &SharedOperator<T> {
        &self.inner
    }
}

impl<T: Scalar> LinearOperator<T> for Compose<T> {
    fn domain(&self) -> &Shape {
        self.inner.domain()
    }
    fn range(&self) -> &Shape {
        self.outer.range()
    }
    /// `B_outer B_inner` (`||A_1 A_2|| <= ||A_1|| ||A_2||`).
    fn norm_bound(&self) -> Option<f64> {
        Some(self.outer.norm_bound()? * self.inner.norm_bound()?)
    }
    fn domain_space(&self) -> &dyn crate::VectorSpace {
        self.inner.domain_space()
    }
    fn range_space(&self) -> &dyn crate::VectorSpace {
        self.outer.range_space()
    }
    fn scratch_len(&self) -> usize {
        self.inner.range().len() + self.outer.scratch_len().max(self.inner.scratch_len())
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        let (mid, rest) = scratch.split_at_mut(self.inner.range().len());
        self.inner.apply(mid, x, rest);
        self.outer.apply(out, mid, rest);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        let (mid, rest) = scratch.split_at_mut(self.inner.range().len());
        self.outer.apply_adjoint(mid, y, rest);
        self.inner.apply_adjoint(out, mid, rest);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.inner.range().len() * batch
            + self
                .outer
                .batch_scratch_len(batch)
                .max(self.inner.batch_scratch_len(batch))
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        let (mid, rest) = scratch.split_at_mut(self.inner.range().len() * batch);
        self.inner.apply_batch(mid, x, batch, rest);
        self.outer.apply_batch(out, mid, batch, rest);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        let (mid, rest) = scratch.split_at_mut(self.inner.range().len() * batch);
        self.outer.apply_adjoint_batch(mid, y, batch, rest);
        self.inner.apply_adjoint_batch(out, mid, batch, rest);
    }
    fn name(&self) -> String {
        format!("Compose({}, {})", self.outer.name(), self.inner.name())
    }
}
