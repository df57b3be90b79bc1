//! [`BinSharing`]: how the time bins of a wall-cube solve are shared between processes, the seam
//! through which an MPI layer (the `clip-distributed` crate) splits [`solve_wall_cube`] without
//! a copy of it.
//!
//! [`solve_wall_cube`]: super::solve_wall_cube

use std::ops::Range;

use clip_operators::{Scalar, SharedOperator};

use super::LiftError;

/// How the selected time bins of a wall-cube solve are shared between processes. The model is
/// independent per bin (`PerTimeBin`), so each process solves a contiguous run of the bins with
/// the same solver, its sums completed across processes by the operators' spaces.
///
/// [`WholeCube`] (one process solves every bin) is what [`solve_wall_cube`](super::solve_wall_cube)
/// uses.
pub trait BinSharing {
    /// The bins of `selected` this process solves (a contiguous sub-range). Every process must
    /// get at least one bin.
    ///
    /// # Errors
    /// When `selected` cannot be shared (fewer bins than processes).
    fn local_bins(&self, selected: Range<usize>) -> Result<Range<usize>, LiftError>;

    /// This process's operator over its bins, wrapped so that its domain and range spaces span
    /// the processes (collective where the sharing is).
    ///
    /// # Errors
    /// When the wrapping is refused.
    fn share<T: Scalar>(&self, local: SharedOperator<T>) -> Result<SharedOperator<T>, LiftError>;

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
    fn local_bins(&self, selected: Range<usize>) -> Result<Range<usize>, LiftError> {
        Ok(selected)
    }
    fn share<T: Scalar>(&self, local: SharedOperator<T>) -> Result<SharedOperator<T>, LiftError> {
        Ok(local)
    }
    fn sum(&self, partial: f64) -> f64 {
        partial
    }
    fn assemble(&self, _cube: &mut [f32]) {}
}
