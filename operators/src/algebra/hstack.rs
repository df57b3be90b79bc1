use super::stacking::{
    accumulate_parts, accumulate_scratch, apply_parts_in_parallel, parallel_scratch, stacked_shape,
};
use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// Horizontal stack `[A_1, .., A_k]` of operators sharing one range.
///
/// Forward `sum_i A_i x_i` on the stacked model `[x_1; ..; x_k]`, adjoint `[A_1^H y; ..; A_k^H y]`
/// (parts in parallel). The domain is `[k, ..s]` when all domains equal `s`, otherwise flat.
#[derive(Debug, Clone)]
pub struct HStack<T: Scalar> {
    parts: Vec<SharedOperator<T>>,
    domain: Shape,
}

impl<T: Scalar> HStack<T> {
    /// Stacks `parts` side by side; all must share the first part's range, and be spread over
    /// processes as the first is (its spaces are the stack's).
    pub fn new(parts: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        let first = parts.first().ok_or(OperatorError::Empty("HStack"))?;
        for p in &parts[1..] {
            if p.range() != first.range() {
                return Err(OperatorError::mismatch(
                    "HStack: ranges",
                    first.range(),
                    p.range(),
                ));
            }
        }
        let domain = stacked_shape(parts.iter().map(|p| p.domain()));
        super::stacking::check_same_spread("HStack", &parts)?;
        Ok(HStack { parts, domain })
    }
}

impl<T: Scalar> LinearOperator<T> for HStack<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        self.parts[0].range()
    }
    /// `sqrt(sum_i B_i^2)` (`||[A_1, ..]||^2 <= sum_i ||A_i||^2`).
    fn norm_bound(&self) -> Option<f64> {
        super::stacking::root_sum_square_bound(&self.parts)
    }
    /// The first part's: distributed parts stack only with parts spread the same way.
    fn domain_space(&self) -> &dyn crate::VectorSpace {
        self.parts[0].domain_space()
    }
    /// The first part's (see [`domain_space`](Self::domain_space)).
    fn range_space(&self) -> &dyn crate::VectorSpace {
        self.parts[0].range_space()
    }
    fn scratch_len(&self) -> usize {
        self.batch_scratch_len(1)
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        accumulate_parts(&self.parts, out, x, true, scratch, false, 1);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        apply_parts_in_parallel(&self.parts, out, y, false, scratch, true, 1);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        parallel_scratch(&self.parts, batch).max(accumulate_scratch(
            &self.parts,
            self.range().len(),
            batch,
        ))
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        accumulate_parts(&self.parts, out, x, true, scratch, false, batch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        apply_parts_in_parallel(&self.parts, out, y, false, scratch, true, batch);
    }
    fn name(&self) -> String {
        format!("HStack[{}]({})", self.parts.len(), self.parts[0].name())
    }
}
