use super::stacking::{apply_parts_in_parallel, parallel_scratch, stacked_shape};
use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// Block-diagonal operator `blockdiag(A_1, .., A_k)`: each block acts on its own slice.
///
/// Forward `[y_1; ..; y_k] = [A_1 x_1; ..; A_k x_k]`, adjoint `[A_1^H y_1; ..; A_k^H y_k]`. The blocks
/// run in parallel (rayon), each with its own part of the scratch. Domain and range are
/// `[k, ..s]` when all blocks share the shape `s` (for example the `l` views of a light field,
/// `[l, n, n]`), otherwise flat.
#[derive(Debug, Clone)]
pub struct BlockDiag<T: Scalar> {
    blocks: Vec<SharedOperator<T>>,
    domain: Shape,
    range: Shape,
}

impl<T: Scalar> BlockDiag<T> {
    /// The block-diagonal operator of `blocks` (any shapes), all spread over processes as the
    /// first is (its spaces are the composite's).
    pub fn new(blocks: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        if blocks.is_empty() {
            return Err(OperatorError::Empty("BlockDiag"));
        }
        super::stacking::check_same_spread("BlockDiag", &blocks)?;
        let domain = stacked_shape(blocks.iter().map(|b| b.domain()));
        let range = stacked_shape(blocks.iter().map(|b| b.range()));
        Ok(BlockDiag {
            blocks,
            domain,
            range,
        })
    }
    /// The blocks, in order.
    pub fn blocks(&self) -> &[SharedOperator<T>] {
        &self.blocks
    }
}

impl<T: Scalar> LinearOperator<T> for BlockDiag<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    /// `max_i B_i` (the norm of a block diagonal is its largest block's).
    fn norm_bound(&self) -> Option<f64> {
        self.blocks
            .iter()
            .try_fold(0.0f64, |m, b| Some(m.max(b.norm_bound()?)))
    }
    /// The first part's: distributed parts stack only with parts spread the same way.
    fn domain_space(&self) -> &dyn crate::VectorSpace {
        self.blocks[0].domain_space()
    }
    /// The first part's (see [`domain_space`](Self::domain_space)).
    fn range_space(&self) -> &dyn crate::VectorSpace {
        self.blocks[0].range_space()
    }
    fn scratch_len(&self) -> usize {
        self.batch_scratch_len(1)
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        apply_parts_in_parallel(&self.blocks, out, x, true, scratch, false, 1);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        apply_parts_in_parallel(&self.blocks, out, y, true, scratch, true, 1);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        parallel_scratch(&self.blocks, batch)
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        apply_parts_in_parallel(&self.blocks, out, x, true, scratch, false, batch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        apply_parts_in_parallel(&self.blocks, out, y, true, scratch, true, batch);
    }
    fn name(&self) -> String {
        format!(
            "BlockDiag[{}]({})",
            self.blocks.len(),
            self.blocks[0].name()
        )
    }
}
