//! [`DistributedHStack`]: a horizontal stack whose columns (unknowns) live on different ranks.

use std::sync::Arc;

use clip_operators::algebra::Adjoint;
use clip_operators::{LinearOperator, Shape, SharedOperator, VectorSpace};

use crate::{Communicator, DistributedError, DistributedVStack, MpiScalar, Partition};

/// `A = [A_0, .., A_{P-1}]` with `A_p` on rank `p`: rank `p` holds its unknowns `x_p`
/// (scattered) and every rank the whole range vector `y` (broadcast),
///
/// ```text
/// A x = sum_p A_p x_p,        (A^H y)_p = A_p^H y,
/// ```
///
/// the forward's sum taken by a reduction to rank 0 and a broadcast (the same bits on every
/// rank): `|range|` values sent per rank and apply. The adjoint communicates nothing. The domain
/// reports a [`DistributedSpace`](crate::DistributedSpace), the range
/// [`LocalSpace`](clip_operators::LocalSpace).
///
/// It is the adjoint of the vertical stack of the parts' adjoints,
/// `A = [A_0^H; ..; A_{P-1}^H]^H`, so the reduction is written once, in [`DistributedVStack`].
#[derive(Debug)]
pub struct DistributedHStack<T: MpiScalar> {
    part: SharedOperator<T>,
    /// `[A_0^H; ..; A_{P-1}^H]`: its adjoint is this operator's forward, and its forward this
    /// operator's adjoint.
    transposed: DistributedVStack<T>,
}

impl<T: MpiScalar> DistributedHStack<T> {
    /// This rank's columns `A_p` (collective: every rank calls it with its part).
    ///
    /// # Errors
    /// [`DistributedError::Operators`] when the parts' ranges differ in length across ranks.
    pub fn new(part: SharedOperator<T>, comm: &Communicator) -> Result<Self, DistributedError> {
        let transposed = DistributedVStack::with_domain_named(
            Arc::new(Adjoint::new(part.clone())),
            comm,
            "a horizontal stack's range",
        )?;
        Ok(DistributedHStack { part, transposed })
    }

    /// The whole domain, this rank's unknowns at `domain_partition().range_of(rank)`.
    pub fn domain_partition(&self) -> &Partition {
        self.transposed.range_partition()
    }

    /// The range, held whole by every rank.
    pub fn range_partition(&self) -> &Partition {
        self.transposed.domain_partition()
    }
}

impl<T: MpiScalar> LinearOperator<T> for DistributedHStack<T> {
    fn domain(&self) -> &Shape {
        self.part.domain()
    }
    fn range(&self) -> &Shape {
        self.part.range()
    }
    fn name(&self) -> String {
        format!("DistributedHStack({})", self.part.name())
    }
    fn domain_space(&self) -> &dyn VectorSpace {
        self.transposed.range_space()
    }
    fn range_space(&self) -> &dyn VectorSpace {
        self.transposed.domain_space()
    }
    fn scratch_len(&self) -> usize {
        self.transposed.scratch_len()
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.transposed.apply_adjoint_unchecked(out, x, scratch);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.transposed.apply_unchecked(out, y, scratch);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.transposed.batch_scratch_len(batch)
    }
    /// One sum over all `batch` outputs (never the parallel bin-by-bin fallback, whose threads
    /// would make collective calls concurrently).
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        self.transposed
            .apply_adjoint_batch_unchecked(out, x, batch, scratch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        self.transposed
            .apply_batch_unchecked(out, y, batch, scratch);
    }
}
