//! [`RankBlockDiag`]: a block-diagonal operator whose blocks live on different ranks.

use clip_operators::{LinearOperator, Scalar, Shape, SharedOperator, VectorSpace};

use crate::{Communicator, DistributedError, DistributedSpace, Partition};

/// `A = blockdiag(A_0, .., A_{P-1})` with block `A_p` on rank `p`: rank `p` holds part `x_p` of
/// the domain and part `y_p = A_p x_p` of the range,
///
/// ```text
/// y_p = A_p x_p,        (A^H y)_p = A_p^H y_p,
/// ```
///
/// so neither direction communicates; only the solvers' sums do (both sides report a
/// [`DistributedSpace`]). The ToF-CLIP and light-field-video case: time bins or snapshots per
/// rank ([`distributed_per_time_bin`](crate::distributed_per_time_bin)). `domain()` and
/// `range()` are this rank's part shapes; the whole vectors are the parts one after another in
/// rank order (flattened), unless a constructor with explicit partitions says otherwise.
#[derive(Debug)]
pub struct RankBlockDiag<T: Scalar> {
    block: SharedOperator<T>,
    space: DistributedSpace,
    domain_partition: Partition,
    range_partition: Partition,
}

impl<T: Scalar> RankBlockDiag<T> {
    /// This rank's block `A_p` of the block-diagonal operator over `comm` (collective: every
    /// rank calls it with its block).
    ///
    /// # Errors
    /// Never for consistent input; [`DistributedError::Partition`] when the parts' lengths
    /// cannot form a partition.
    pub fn new(block: SharedOperator<T>, comm: &Communicator) -> Result<Self, DistributedError> {
        let domain_partition = Partition::concatenated(block.domain().len(), comm)?;
        let range_partition = Partition::concatenated(block.range().len(), comm)?;
        Self::with_partitions(block, comm, domain_partition, range_partition)
    }

    /// This rank's block, with the partitions that place the parts in the whole domain and range
    /// (an [`AxisSplit`](crate::AxisSplit) of a time axis, for instance).
    ///
    /// # Errors
    /// [`DistributedError::Partition`] when a partition is not scattered over `comm`'s ranks or
    /// this rank's part length is not the block's.
    pub fn with_partitions(
        block: SharedOperator<T>,
        comm: &Communicator,
        domain_partition: Partition,
        range_partition: Partition,
    ) -> Result<Self, DistributedError> {
        for (what, p, len) in [
            ("domain", &domain_partition, block.domain().len()),
            ("range", &range_partition, block.range().len()),
        ] {
            match p {
                Partition::Scatter(s) if s.ranks() == comm.size() => {}
                _ => {
                    return Err(DistributedError::Partition(format!(
                        "the {what} partition must scatter over the {} ranks",
                        comm.size()
                    )))
                }
            }
            if p.part_len(comm.rank()) != len {
                return Err(DistributedError::Partition(format!(
                    "rank {}'s {what} part holds {} elements, its block {len}",
                    comm.rank(),
                    p.part_len(comm.rank())
                )));
            }
        }
        Ok(RankBlockDiag {
            block,
            space: DistributedSpace::new(comm),
            domain_partition,
            range_partition,
        })
    }

    /// This rank's block.
    pub fn block(&self) -> &SharedOperator<T> {
        &self.block
    }

    /// How the whole domain is split over ranks.
    pub fn domain_partition(&self) -> &Partition {
        &self.domain_partition
    }

    /// How the whole range is split over ranks.
    pub fn range_partition(&self) -> &Partition {
        &self.range_partition
    }

    /// The communicator.
    pub fn communicator(&self) -> &Communicator {
        self.space.communicator()
    }
}

impl<T: Scalar> LinearOperator<T> for RankBlockDiag<T> {
    fn domain(&self) -> &Shape {
        self.block.domain()
    }
    fn range(&self) -> &Shape {
        self.block.range()
    }
    fn name(&self) -> String {
        format!("RankBlockDiag({})", self.block.name())
    }
    fn domain_space(&self) -> &dyn VectorSpace {
        &self.space
    }
    fn range_space(&self) -> &dyn VectorSpace {
        &self.space
    }
    fn scratch_len(&self) -> usize {
        self.block.scratch_len()
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.block.apply_unchecked(out, x, scratch);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.block.apply_adjoint_unchecked(out, y, scratch);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.block.batch_scratch_len(batch)
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        self.block.apply_batch_unchecked(out, x, batch, scratch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        self.block
            .apply_adjoint_batch_unchecked(out, y, batch, scratch);
    }
}
