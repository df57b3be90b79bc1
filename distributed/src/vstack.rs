//! [`DistributedVStack`]: a vertical stack whose rows (measurements) live on different ranks.

use clip_operators::{LinearOperator, LocalSpace, Shape, SharedOperator, VectorSpace};

use crate::{Communicator, DistributedError, DistributedSpace, MpiScalar, Partition};

/// `A = [A_0; ..; A_{P-1}]` with `A_p` on rank `p`: every rank holds the whole domain vector `x`
/// (broadcast) and its own measurements `y_p = A_p x` (scattered: views, wall pixels),
///
/// ```text
/// y_p = A_p x,        A^H y = sum_p A_p^H y_p,
/// ```
///
/// the adjoint's sum taken by a reduction to rank 0 and a broadcast (the same bits on every
/// rank, so the ranks' copies of `x` stay identical): `|domain|` values sent per rank and
/// adjoint. The forward communicates nothing. The domain reports
/// [`LocalSpace`] (each rank holds it whole), the range a [`DistributedSpace`].
#[derive(Debug)]
pub struct DistributedVStack<T: MpiScalar> {
    part: SharedOperator<T>,
    space: DistributedSpace,
    comm: Communicator,
    range_partition: Partition,
    domain_partition: Partition,
}

impl<T: MpiScalar> DistributedVStack<T> {
    /// This rank's rows `A_p` (collective: every rank calls it with its part).
    ///
    /// # Errors
    /// [`DistributedError::Operators`] when the parts' domains differ in length across ranks.
    pub fn new(part: SharedOperator<T>, comm: &Communicator) -> Result<Self, DistributedError> {
        Self::with_domain_named(part, comm, "a vertical stack's domain")
    }

    /// [`new`](Self::new), its errors naming the domain `what` (the horizontal stack, built on
    /// this one, calls its range so).
    pub(crate) fn with_domain_named(
        part: SharedOperator<T>,
        comm: &Communicator,
        what: &str,
    ) -> Result<Self, DistributedError> {
        let domain_partition = Partition::replicated(part.domain(), comm, what)?;
        let range_partition = Partition::concatenated(part.range().len(), comm)?;
        Ok(DistributedVStack {
            domain_partition,
            part,
            space: DistributedSpace::new(comm),
            comm: comm.clone(),
            range_partition,
        })
    }

    /// The whole range, this rank's measurements at `range_partition().range_of(rank)`.
    pub fn range_partition(&self) -> &Partition {
        &self.range_partition
    }

    /// The domain, held whole by every rank.
    pub fn domain_partition(&self) -> &Partition {
        &self.domain_partition
    }
}

impl<T: MpiScalar> LinearOperator<T> for DistributedVStack<T> {
    fn domain(&self) -> &Shape {
        self.part.domain()
    }
    fn range(&self) -> &Shape {
        self.part.range()
    }
    fn name(&self) -> String {
        format!("DistributedVStack({})", self.part.name())
    }
    fn domain_space(&self) -> &dyn VectorSpace {
        &LocalSpace
    }
    fn range_space(&self) -> &dyn VectorSpace {
        &self.space
    }
    fn scratch_len(&self) -> usize {
        self.part.scratch_len() + self.part.domain().len()
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.part.apply_unchecked(out, x, scratch);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        let (send, rest) = scratch.split_at_mut(self.part.domain().len());
        self.part.apply_adjoint_unchecked(out, y, rest);
        self.comm.sum_vector_into_all(out, send);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.part.batch_scratch_len(batch) + self.part.domain().len() * batch
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        self.part.apply_batch_unchecked(out, x, batch, scratch);
    }
    /// One sum over all `batch` outputs (never the parallel bin-by-bin fallback, whose threads
    /// would make collective calls concurrently).
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        let (send, rest) = scratch.split_at_mut(self.part.domain().len() * batch);
        self.part.apply_adjoint_batch_unchecked(out, y, batch, rest);
        self.comm.sum_vector_into_all(out, send);
    }
}
