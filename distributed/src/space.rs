//! [`DistributedSpace`]: vectors scattered over the ranks of a communicator.

use clip_operators::VectorSpace;

use crate::Communicator;

/// The [`VectorSpace`] of vectors scattered over the ranks of a communicator: each rank holds
/// a part, and a sum over the vector is the sum of the ranks' partial sums,
///
/// ```text
/// <u, v> = sum_p <u_p, v_p>,
/// ```
///
/// completed by [`Communicator::sum_f64_in_rank_order`]: an all-gather of the partials added in
/// rank order, the same bits on every rank (so the solvers' stopping decisions agree). One
/// collective call of `8 P k` bytes per `k` sums.
#[derive(Debug, Clone)]
pub struct DistributedSpace {
    comm: Communicator,
}

impl DistributedSpace {
    /// The space of vectors scattered over `comm`.
    pub fn new(comm: &Communicator) -> Self {
        DistributedSpace { comm: comm.clone() }
    }

    /// Its communicator.
    pub fn communicator(&self) -> &Communicator {
        &self.comm
    }
}

impl VectorSpace for DistributedSpace {
    fn sum_partials(&self, partials: &mut [f64]) {
        self.comm.sum_f64_in_rank_order(partials);
    }
    fn is_distributed(&self) -> bool {
        self.comm.size() > 1
    }
}
