//! [`distributed_per_time_bin`]: the ToF-CLIP model with its time bins split over ranks.

use std::sync::Arc;

use clip_operators::embodiments::PerTimeBin;
use clip_operators::{Scalar, SharedOperator};

use crate::{AxisSplit, Communicator, DistributedError, Partition, RankBlockDiag};

/// `PerTimeBin(A, bins)` with the bins split over the ranks of `comm`: rank `p` holds bins
/// `t_p .. t_{p+1}` (balanced, [`AxisSplit::balanced`] on the time axis) of both the `(.., t)`
/// cube and the measurement, and applies `PerTimeBin(A, t_{p+1} - t_p)` to them. The bins are
/// independent, so this is a [`RankBlockDiag`] and nothing is communicated by the operator; the
/// whole cube is the parts interleaved back along the time axis (the partitions say how).
///
/// # Errors
/// No bins for some rank (more ranks than bins), or the operator refusing.
pub fn distributed_per_time_bin<T: Scalar>(
    image_op: SharedOperator<T>,
    bins: usize,
    comm: &Communicator,
) -> Result<RankBlockDiag<T>, DistributedError> {
    if bins < comm.size() {
        return Err(DistributedError::Partition(format!(
            "{bins} time bins cannot be split over {} ranks (each needs at least one)",
            comm.size()
        )));
    }
    let t = clip_operators::Shape::vector(bins);
    let domain = image_op.domain().concat(&t);
    let range = image_op.range().concat(&t);
    let time_axis = domain.ndim() - 1;
    let domain_split = AxisSplit::balanced(domain, time_axis, comm.size())?;
    let range_split = AxisSplit::balanced(range.clone(), range.ndim() - 1, comm.size())?;
    let local_bins = domain_split.range_of(comm.rank()).len();
    let block: SharedOperator<T> = Arc::new(PerTimeBin::new(image_op, local_bins)?);
    RankBlockDiag::with_partitions(
        block,
        comm,
        Partition::Scatter(domain_split),
        Partition::Scatter(range_split),
    )
}
