use super::stacking::{accumulate_parts, accumulate_scratch};
use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// Sum `A_1 + .. + A_k` of operators with one domain and one range.
///
/// Forward `out = sum_i A_i x`, adjoint `out = sum_i A_i^H y`.
#[derive(Debug, Clone)]
pub struct Sum<T: Scalar> {
    parts: Vec<SharedOperator<T>>,
}

impl<T: Scalar> Sum<T> {
    /// The sum of `parts`; all must share the first part's domain and range, and be spread over
    /// processes as the first is.
    pub fn new(parts: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        let first = parts.first().ok_or(OperatorError::Empty("Sum"))?;
        for p in &parts[1..] {
            if p.domain() != first.domain() {
                return Err(OperatorError::mismatch(
                    "Sum: domains",
                    first.domain(),
                    p.domain(),
                ));
            }
            if p.range() != first.range() {
                return Err(OperatorError::mismatch(
                    "Sum: ranges",
                    first.range(),
                    p.range(),
                ));
            }
        }
        super::stacking::check_same_spread("Sum", &parts)?;
        Ok(Sum { parts })
    }
}

impl<T: Scalar> LinearOperator<T> for Sum<T> {
    fn domain(&self) -> &Shape {
        self.parts[0].domain()
    }
    fn range(&self) -> &Shape {
        self.parts[0].range()
    }
    /// `sum_i B_i` (the triangle inequality).
    fn norm_bound(&self) -> Option<f64> {
        self.parts.iter().map(|p| p.norm_bound()).sum()
    }
    fn domain_space(&self) -> &dyn crate::VectorSpace {
        self.parts[0].domain_space()
    }
    fn range_space(&self) -> &dyn crate::VectorSpace {
        self.parts[0].range_space()
    }
    fn scratch_len(&self) -> usize {
        self.batch_scratch_len(1)
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        accumulate_parts(&self.parts, out, x, false, scratch, false, 1);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        accumulate_parts(&self.parts, out, y, false, scratch, true, 1);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        accumulate_scratch(&self.parts, self.range().len(), batch).max(accumulate_scratch(
            &self.parts,
            self.domain().len(),
            batch,
        ))
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        accumulate_parts(&self.parts, out, x, false, scratch, false, batch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        accumulate_parts(&self.parts, out, y, false, scratch, true, batch);
    }
    fn name(&self) -> String {
        let names: Vec<String> = self.parts.iter().map(|p| p.name()).collect();
        format!("Sum({})", names.join(", "))
    }
}
