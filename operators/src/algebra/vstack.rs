use super::stacking::{
    accumulate_parts, accumulate_scratch, apply_parts_in_parallel, parallel_scratch, stacked_shape,
};
use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// Vertical stack `[A_1; ..; A_k]` of operators sharing one domain.
///
/// Forward `[A_1 x; ..; A_k x]` (parts in parallel), adjoint `sum_i A_i^H y_i`. The range is
/// `[k, ..s]` when all ranges equal `s` (the `l` sheared views `[B_1(d); ..; B_l(d)]` of one
/// reference image give `[l, n, n]`), otherwise flat.
#[derive(Debug, Clone)]
pub struct VStack<T: Scalar> {
    parts: Vec<SharedOperator<T>>,
    range: Shape,
}

impl<T: Scalar> VStack<T> {
    /// Stacks `parts`; all must share the first part's domain, and be spread over processes as
    /// the first is (its spaces are the stack's).
    pub fn new(parts: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        let first = parts.first().ok_or(OperatorError::Empty("VStack"))?;
        for p in &parts[1..] {
            if p.domain() != first.domain() {
                return Err(OperatorError::mismatch(
                    "VStack: domains",
                    first.domain(),
                    p.domain(),
                ));
            }
        }
        let range = stacked_shape(parts.iter().map(|p| p.range()));
        super::stacking::check_same_spread("VStack", &parts)?;
        Ok(VStack { parts, range })
    }

    /// The stacked operators, in order.
    pub fn parts(&self) -> &[SharedOperator<T>] {
        &self.parts
    }
}

impl<T: Scalar> LinearOperator<T> for VStack<T> {
    fn domain(&self) -> &Shape {
        self.parts[0].domain()
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    /// `sqrt(sum_i B_i^2)` (`||[A_1; ..]||^2 <= sum_i ||A_i||^2`).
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
        apply_parts_in_parallel(&self.parts, out, x, false, scratch, false, 1);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        accumulate_parts(&self.parts, out, y, true, scratch, true, 1);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        parallel_scratch(&self.parts, batch).max(accumulate_scratch(
            &self.parts,
            self.domain().len(),
            batch,
        ))
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        apply_parts_in_parallel(&self.parts, out, x, false, scratch, false, batch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        accumulate_parts(&self.parts, out, y, true, scratch, true, batch);
    }
    fn name(&self) -> String {
        format!("VStack[{}]({})", self.parts.len(), self.parts[0].name())
    }
}
