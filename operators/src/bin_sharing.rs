//! [`BinSharing`]: how the independent blocks (time bins) of a solve are shared between
//! processes, the seam through which an MPI layer (the `clip-distributed` crate) splits a
//! pipeline's solve (LIFT's wall cube: `clip_imaging::lift::solve_wall_cube_shared`) without a
//! copy of it, and without either side knowing the other.
//!
//! It sits here, beside [`VectorSpace`](crate::VectorSpace), so that the distributed layer
//! depends on the operators only, not on any imaging modality.

use std::ops::Range;

use crate::{OperatorError, Scalar, SharedOperator};

/// How the selected time bins of a solve are shared between processes. The model is
/// independent per bin ([`PerTimeBin`](crate::embodiments::PerTimeBin)), so each process solves a
/// contiguous run of the bins with the same solver, its sums completed across processes by the
/// operators' spaces.
///
/// [`WholeCube`] (one process solves every bin) is what a single-process solve uses.
pub trait BinSharing {
    /// The bins of `selected` this process solves (a contiguous sub-range). Every process must
    /// get at least one bin.
    ///
    /// # Errors
    /// When `selected` cannot be shared (fewer bins than processes).
    fn local_bins(&self, selected: Range<usize>) -> Result<Range<usize>, OperatorError>;

    /// This process's operator over its bins, wrapped so that its domain and range spaces span
    /// the processes (collective where the sharing is).
    ///
    /// # Errors
    /// When the wrapping is refused.
    fn share<T: Scalar>(
        &self,
        local: SharedOperator<T>,
    ) -> Result<SharedOperator<T>, OperatorError>;

    /// The sum over processes of a value computed on this process's bins.
    fn sum(&self, partial: f64) -> f64;

    /// Combines the processes' cubes, each zero outside its own bins, into the whole cube on
    /// every process (a sum: exact, the supports being disjoint).
    fn assemble(&self, cube: &mut [f32]);
}

/// One process solves every bin: no sharing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WholeCube;

impl BinSharing for WholeCube {
    fn local_bins(&self, selected: Range<usize>) -> Result<Range<usize>, OperatorError> {
        Ok(selected)
    }
    fn share<T: Scalar>(
        &self,
        local: SharedOperator<T>,
    ) -> Result<SharedOperator<T>, OperatorError> {
        Ok(local)
    }
    fn sum(&self, partial: f64) -> f64 {
        partial
    }
    fn assemble(&self, _cube: &mut [f32]) {}
}
