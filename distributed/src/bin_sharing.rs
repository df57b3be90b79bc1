//! [`MpiBinSharing`]: the time bins of a solve shared over MPI ranks, an implementation of the
//! operators' [`BinSharing`] seam. Plugged into LIFT's `solve_wall_cube_shared` and
//! `run_lift_shared` (`clip-imaging`), it is what `mpirun -np N clip lift` runs (`clip` built
//! with the feature `mpi`); this crate itself knows no modality.

use std::ops::Range;
use std::sync::Arc;

use clip_operators::{BinSharing, OperatorError, Scalar, SharedOperator};

use crate::{AxisSplit, Communicator, DistributedSpace, RankBlockDiag};

/// The selected bins split over the ranks of a communicator in balanced contiguous runs
/// ([`AxisSplit::balanced`]); each rank's `PerTimeBin` becomes its block of a [`RankBlockDiag`],
/// the objective's and TV's sums add over ranks, and the cube is assembled on every rank by a
/// sum (reduction to rank 0 and broadcast: `4 |cube|` bytes per rank, once per solve).
#[derive(Debug, Clone)]
pub struct MpiBinSharing {
    comm: Communicator,
    space: DistributedSpace,
}

impl MpiBinSharing {
    /// The bins shared over `comm`'s ranks.
    pub fn new(comm: &Communicator) -> Self {
        MpiBinSharing {
            comm: comm.clone(),
            space: DistributedSpace::new(comm),
        }
    }
}

impl BinSharing for MpiBinSharing {
    fn local_bins(&self, selected: Range<usize>) -> Result<Range<usize>, OperatorError> {
        let ranks = self.comm.size();
        if selected.len() < ranks {
            return Err(OperatorError::invalid(
                "ranks",
                ranks,
                format!(
                    "more ranks than the {} time bins to solve: run with at most {} ranks",
                    selected.len(),
                    selected.len()
                ),
            ));
        }
        let split = AxisSplit::balanced(clip_operators::Shape::vector(selected.len()), 0, ranks)
            .map_err(|e| OperatorError::invalid("ranks", ranks, e.to_string()))?;
        let own = split.range_of(self.comm.rank());
        Ok(selected.start + own.start..selected.start + own.end)
    }

    fn share<T: Scalar>(
        &self,
        local: SharedOperator<T>,
    ) -> Result<SharedOperator<T>, OperatorError> {
        let op = RankBlockDiag::new(local, &self.comm)
            .map_err(|e| OperatorError::invalid("ranks", self.comm.size(), e.to_string()))?;
        Ok(Arc::new(op))
    }

    fn sum(&self, partial: f64) -> f64 {
        let space: &dyn clip_operators::VectorSpace = &self.space;
        space.sum(partial)
    }

    fn assemble(&self, cube: &mut [f32]) {
        let mut send = vec![0.0f32; cube.len()];
        self.comm.sum_vector_into_all(cube, &mut send);
    }
}
