//! [`DistributedHStack`]: a horizontal stack whose columns (unknowns) live on different ranks.

use clip_operators::{LinearOperator, LocalSpace, Shape, SharedOperator, VectorSpace};

use crate::{Communicator, DistributedError, DistributedSpace, MpiScalar, Partition};

/// `A = [A_0, .., A_{P-1}]` with `A_p` on rank `p`: rank `p` holds its unknowns `x_p`
/// (scattered) and every rank the whole range vector `y` (broadcast),
///
/// ```text
/// A x = sum_p A_p x_p,        (A^H y)_p = A_p^H y,
/// ```
///
/// the forward's sum taken by a reduction to rank 0 and a broadcast (the same bits on every
/// rank): `|range|` values sent per rank and apply. The adjoint communicates nothing. The domain
/// reports a [`DistributedSpace`], the range [`LocalSpace`].
#[derive(Debug)]
pub struct DistributedHStack<T: MpiScalar> {
    part: SharedOperator<T>,
    space: DistributedSpace,
    comm: Communicator,
    domain_partition: Partition,
    range_partition: Partition,
}

impl<T: MpiScalar> DistributedHStack<T> {
    /// This rank's columns `A_p` (collective: every rank calls it with its part).
    ///
    /// # Errors
    /// [`DistributedError::Operators`] when the parts' ranges differ in length across ranks.
    pub fn new(part: SharedOperator<T>, comm: &Communicator) -> Result<Self, DistributedError> {
        let range_partition =
            Partition::replicated(part.range(), comm, "a horizontal stack's range")?;
        let domain_partition = Partition::concatenated(part.domain().len(), comm)?;
        Ok(DistributedHStack {
            range_partition,
            part,
            space: DistributedSpace::new(comm),
            comm: comm.clone(),
            domain_partition,
        })
    }

    /// The whole domain, this rank's unknowns at `domain_partition().range_of(rank)`.
    pub fn domain_partition(&self) -> &Partition {
        &self.domain_partition
    }

    /// The range, held whole by every rank.
    pub fn range_partition(&self) -> &Partition {
        &self.range_partition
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
        &self.space
    }
    fn range_space(&self) -> &dyn VectorSpace {
        &LocalSpace
    }
    fn scratch_len(&self) -> usize {
        self.part.scratch_len() + self.part.range().len()
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        let (send, rest) = scratch.split_at_mut(self.part.range().len());
        self.part.apply_unchecked(out, x, rest);
        self.comm.sum_vector_into_all(out, send);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.part.apply_adjoint_unchecked(out, y, scratch);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.part.batch_scratch_len(batch) + self.part.range().len() * batch
    }
    /// One sum over all `batch` outputs (never the parallel bin-by-bin fallback, whose threads
    /// would make collective calls concurrently).
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        let (send, rest) = scratch.split_at_mut(self.part.range().len() * batch);
        self.part.apply_batch_unchecked(out, x, batch, rest);
        self.comm.sum_vector_into_all(out, send);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        self.part
            .apply_adjoint_batch_unchecked(out, y, batch, scratch);
    }
}
