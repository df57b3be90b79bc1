//! [`Partition`]: which elements of a whole vector each rank holds.

use std::ops::Range;

use clip_operators::{Scalar, Shape};

use crate::{Communicator, DistributedError};

/// Which elements of a vector of shape `shape` (row-major) each rank holds: pylops-mpi's
/// `Partition.BROADCAST` and `Partition.SCATTER`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Partition {
    /// Every rank holds the whole vector (the same values on every rank).
    Broadcast(Shape),
    /// Rank `r` holds a contiguous range of one axis.
    Scatter(AxisSplit),
}

impl Partition {
    /// The shape of the whole vector.
    pub fn shape(&self) -> &Shape {
        match self {
            Partition::Broadcast(s) => s,
            Partition::Scatter(split) => split.shape(),
        }
    }

    /// The number of elements `rank` holds.
    pub fn part_len(&self, rank: usize) -> usize {
        match self {
            Partition::Broadcast(s) => s.len(),
            Partition::Scatter(split) => split.part_len(rank),
        }
    }

    /// The flat vector made of every rank's part of `len` elements, one after another in rank
    /// order (collective: the lengths are gathered).
    ///
    /// # Errors
    /// Never for lengths that add up; kept for the partition's checks.
    pub fn concatenated(len: usize, comm: &Communicator) -> Result<Self, DistributedError> {
        let lens = comm.all_gather_usize(len);
        let total = lens.iter().sum();
        Ok(Partition::Scatter(AxisSplit::from_counts(
            Shape::vector(total),
            0,
            &lens,
        )?))
    }

    /// A vector of `shape` held whole by every rank, its length checked to be the same on every
    /// rank (collective); `what` names it in the error.
    ///
    /// # Errors
    /// [`DistributedError::Operators`] when the ranks' lengths differ.
    pub fn replicated(
        shape: &Shape,
        comm: &Communicator,
        what: &str,
    ) -> Result<Self, DistributedError> {
        let lens = comm.all_gather_usize(shape.len());
        if lens.iter().any(|&n| n != lens[0]) {
            return Err(DistributedError::Operators(format!(
                "{what} must be one on every rank; the ranks' lengths are {lens:?}"
            )));
        }
        Ok(Partition::Broadcast(shape.clone()))
    }

    /// Whether the ranks hold disjoint parts (sums over the vector add the ranks' partial sums).
    pub fn is_scattered(&self) -> bool {
        matches!(self, Partition::Scatter(_))
    }
}

/// A split of one axis of a row-major shape into contiguous ranges, one per rank in rank order:
/// rank `r` holds the elements whose index along `axis` lies in `ranges[r]`, laid out row-major
/// in the shape with that axis cut to the range's length.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AxisSplit {
    shape: Shape,
    axis: usize,
    ranges: Vec<Range<usize>>,
}

impl AxisSplit {
    /// `axis` of `shape` split into `ranks` ranges whose lengths differ by at most one (the
    /// longer ones first); ranks beyond the axis length get empty ranges.
    ///
    /// # Errors
    /// No ranks, or `axis` not an axis of `shape`.
    pub fn balanced(shape: Shape, axis: usize, ranks: usize) -> Result<Self, DistributedError> {
        if ranks == 0 {
            return Err(DistributedError::Partition("no ranks".to_string()));
        }
        let n = axis_len(&shape, axis)?;
        let counts: Vec<usize> = (0..ranks)
            .map(|r| n / ranks + usize::from(r < n % ranks))
            .collect();
        Self::from_counts(shape, axis, &counts)
    }

    /// `axis` of `shape` split into consecutive ranges of `counts[r]` indices.
    ///
    /// # Errors
    /// `axis` not an axis of `shape`, or counts that do not add up to its length.
    pub fn from_counts(
        shape: Shape,
        axis: usize,
        counts: &[usize],
    ) -> Result<Self, DistributedError> {
        let n = axis_len(&shape, axis)?;
        let total: usize = counts.iter().sum();
        if total != n || counts.is_empty() {
            return Err(DistributedError::Partition(format!(
                "counts {counts:?} do not split axis {axis} of {shape} (length {n})"
            )));
        }
        let mut at = 0;
        let ranges = counts
            .iter()
            .map(|&c| {
                let r = at..at + c;
                at += c;
                r
            })
            .collect();
        Ok(AxisSplit {
            shape,
            axis,
            ranges,
        })
    }

    /// The shape of the whole vector.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The split axis.
    pub fn axis(&self) -> usize {
        self.axis
    }

    /// The number of ranks.
    pub fn ranks(&self) -> usize {
        self.ranges.len()
    }

    /// The indices along the axis that `rank` holds.
    pub fn range_of(&self, rank: usize) -> Range<usize> {
        self.ranges[rank].clone()
    }

    /// The shape of `rank`'s part.
    pub fn part_shape(&self, rank: usize) -> Shape {
        let mut dims = self.shape.dims().to_vec();
        dims[self.axis] = self.ranges[rank].len();
        Shape::new(dims)
    }

    /// The number of elements `rank` holds.
    pub fn part_len(&self, rank: usize) -> usize {
        let (outer, _, inner) = self.shape.split_at_axis(self.axis);
        outer * self.ranges[rank].len() * inner
    }

    /// Every rank's part length, in rank order.
    pub fn part_lens(&self) -> Vec<usize> {
        (0..self.ranks()).map(|r| self.part_len(r)).collect()
    }

    /// `rank`'s part of the whole vector `whole`.
    ///
    /// # Panics
    /// When `whole` is not of the split's shape.
    pub fn part_of<T: Scalar>(&self, whole: &[T], rank: usize) -> Vec<T> {
        assert_eq!(
            whole.len(),
            self.shape.len(),
            "AxisSplit::part_of: whole vector vs {}",
            self.shape
        );
        let (outer, n, inner) = self.shape.split_at_axis(self.axis);
        let r = self.range_of(rank);
        let mut part = Vec::with_capacity(outer * r.len() * inner);
        for o in 0..outer {
            part.extend_from_slice(&whole[(o * n + r.start) * inner..(o * n + r.end) * inner]);
        }
        part
    }

    /// The parts of `whole` one after another in rank order (what a scatter sends).
    ///
    /// # Panics
    /// When `whole` is not of the split's shape.
    pub fn pack<T: Scalar>(&self, whole: &[T]) -> Vec<T> {
        (0..self.ranks())
            .flat_map(|r| self.part_of(whole, r))
            .collect()
    }

    /// The inverse of [`pack`](Self::pack): the rank-ordered parts `packed` into `whole`.
    ///
    /// # Panics
    /// When `packed` or `whole` is not of the split's length.
    pub fn unpack<T: Scalar>(&self, packed: &[T], whole: &mut [T]) {
        assert_eq!(
            packed.len(),
            self.shape.len(),
            "AxisSplit::unpack: packed parts vs {}",
            self.shape
        );
        assert_eq!(
            whole.len(),
            self.shape.len(),
            "AxisSplit::unpack: whole vector vs {}",
            self.shape
        );
        let (outer, n, inner) = self.shape.split_at_axis(self.axis);
        let mut at = 0;
        for r in self.ranges.iter() {
            let run = r.len() * inner;
            for o in 0..outer {
                let to = (o * n + r.start) * inner;
                whole[to..to + run].copy_from_slice(&packed[at..at + run]);
                at += run;
            }
        }
    }
}

fn axis_len(shape: &Shape, axis: usize) -> Result<usize, DistributedError> {
    shape.dims().get(axis).copied().ok_or_else(|| {
        DistributedError::Partition(format!("axis {axis} is not an axis of {shape}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pack_and_unpack_are_inverse_and_parts_are_the_slabs() {
        // [2, 5, 3] split along axis 1 over 3 ranks: 2, 2, 1 indices.
        let shape = Shape::new([2, 5, 3]);
        let split = AxisSplit::balanced(shape, 1, 3).unwrap();
        assert_eq!(split.part_lens(), vec![12, 12, 6]);
        let whole: Vec<f64> = (0..30).map(f64::from).collect();
        // Rank 2 holds index 4 of axis 1: elements (o, 4, i) = o * 15 + 12 + i.
        assert_eq!(
            split.part_of(&whole, 2),
            vec![12.0, 13.0, 14.0, 27.0, 28.0, 29.0]
        );
        let packed = split.pack(&whole);
        let mut back = vec![0.0; 30];
        split.unpack(&packed, &mut back);
        assert_eq!(back, whole);
        assert_eq!(split.part_shape(0).dims(), &[2, 2, 3]);
    }

    #[test]
    fn bad_splits_are_refused() {
        assert!(AxisSplit::balanced(Shape::new([4]), 1, 2).is_err());
        assert!(AxisSplit::balanced(Shape::new([4]), 0, 0).is_err());
        assert!(AxisSplit::from_counts(Shape::new([4]), 0, &[1, 2]).is_err());
        // More ranks than indices: the last ranks hold nothing.
        let s = AxisSplit::balanced(Shape::new([2]), 0, 3).unwrap();
        assert_eq!(s.part_lens(), vec![1, 1, 0]);
    }
}
