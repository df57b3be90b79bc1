//! [`DistVector`]: this rank's part of a vector, with its partition and communicator.

use clip_operators::{LocalSpace, VectorSpace};

use crate::{Communicator, DistributedError, DistributedSpace, MpiScalar, Partition};

/// This rank's part (`local`) of a vector whose elements are spread over the ranks of a
/// communicator as its [`Partition`] says, with the reductions over the whole vector and the
/// moves between rank 0's whole vector and the parts. The solvers take the part as a slice
/// ([`local`](Self::local), [`local_mut`](Self::local_mut)).
#[derive(Debug, Clone)]
pub struct DistVector<T: MpiScalar> {
    local: Vec<T>,
    partition: Partition,
    comm: Communicator,
    space: DistributedSpace,
}

impl<T: MpiScalar> DistVector<T> {
    /// Zeros in this rank's part.
    pub fn zeros(partition: Partition, comm: &Communicator) -> Self {
        let local = vec![T::zero(); partition.part_len(comm.rank())];
        DistVector {
            local,
            partition,
            comm: comm.clone(),
            space: DistributedSpace::new(comm),
        }
    }

    /// This rank's part from a whole vector that every rank holds (no communication): the
    /// slab of a scattered partition, a copy of a broadcast one.
    ///
    /// # Errors
    /// [`DistributedError::Length`] when `whole` is not of the partition's shape.
    pub fn from_whole(
        whole: &[T],
        partition: Partition,
        comm: &Communicator,
    ) -> Result<Self, DistributedError> {
        check_whole(&partition, whole.len())?;
        let local = match &partition {
            Partition::Broadcast(_) => whole.to_vec(),
            Partition::Scatter(split) => split.part_of(whole, comm.rank()),
        };
        Ok(DistVector {
            local,
            partition,
            comm: comm.clone(),
            space: DistributedSpace::new(comm),
        })
    }

    /// Rank 0's whole vector `whole` (ignored on the other ranks) sent out: each rank gets its
    /// part of a scattered partition, the whole of a broadcast one. Collective.
    ///
    /// # Errors
    /// [`DistributedError::Length`] on every rank when rank 0's `whole` is missing or not of
    /// the partition's shape (rank 0 checks and tells the others before anything is sent).
    pub fn scatter_from_root(
        whole: Option<&[T]>,
        partition: Partition,
        comm: &Communicator,
    ) -> Result<Self, DistributedError> {
        let expected = partition.shape().len();
        let got = comm.broadcast_usize(whole.map_or(usize::MAX, <[T]>::len));
        if got != expected {
            return Err(DistributedError::Length {
                what: "the whole vector on rank 0",
                expected,
                got: if got == usize::MAX { 0 } else { got },
            });
        }
        let mut v = Self::zeros(partition, comm);
        match &v.partition {
            Partition::Broadcast(_) => {
                if let (true, Some(w)) = (comm.is_root(), whole) {
                    v.local.copy_from_slice(w);
                }
                comm.broadcast(&mut v.local);
            }
            Partition::Scatter(split) => {
                let packed = if comm.is_root() {
                    whole.map(|w| split.pack(w))
                } else {
                    None
                };
                comm.scatter_from_root(packed.as_deref(), &split.part_lens(), &mut v.local)?;
            }
        }
        Ok(v)
    }

    /// The whole vector on rank 0 (`None` on the others). Collective. A broadcast vector is
    /// rank 0's copy.
    ///
    /// # Errors
    /// As [`Communicator::gather_to_root`].
    pub fn gather_to_root(&self) -> Result<Option<Vec<T>>, DistributedError> {
        match &self.partition {
            Partition::Broadcast(_) => Ok(self.comm.is_root().then(|| self.local.clone())),
            Partition::Scatter(split) => {
                let n = split.shape().len();
                let mut packed = if self.comm.is_root() {
                    vec![T::zero(); n]
                } else {
                    Vec::new()
                };
                let target = self.comm.is_root().then_some(&mut packed[..]);
                self.comm
                    .gather_to_root(&self.local, &split.part_lens(), target)?;
                Ok(self.comm.is_root().then(|| {
                    let mut whole = vec![T::zero(); n];
                    split.unpack(&packed, &mut whole);
                    whole
                }))
            }
        }
    }

    /// This rank's part.
    pub fn local(&self) -> &[T] {
        &self.local
    }

    /// This rank's part, to write.
    pub fn local_mut(&mut self) -> &mut [T] {
        &mut self.local
    }

    /// The partition.
    pub fn partition(&self) -> &Partition {
        &self.partition
    }

    /// The space the solvers' sums over this vector go through: a [`DistributedSpace`] for a
    /// scattered vector, [`LocalSpace`] for a broadcast one.
    pub fn space(&self) -> &dyn VectorSpace {
        if self.partition.is_scattered() {
            &self.space
        } else {
            &LocalSpace
        }
    }

    /// `Re <self, other>` over the whole vector (collective for a scattered vector).
    pub fn real_dot(&self, other: &DistVector<T>) -> f64 {
        self.space().real_inner(&self.local, &other.local)
    }

    /// `||self||_2` over the whole vector (collective for a scattered vector).
    pub fn norm(&self) -> f64 {
        self.space().norm(&self.local)
    }
}

fn check_whole(partition: &Partition, len: usize) -> Result<(), DistributedError> {
    if len == partition.shape().len() {
        Ok(())
    } else {
        Err(DistributedError::Length {
            what: "whole vector",
            expected: partition.shape().len(),
            got: len,
        })
    }
}
