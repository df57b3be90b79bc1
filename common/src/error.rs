//! [`ImagingError`]: what a simulation or reconstruction pipeline can fail on.

use clip_operators::{OperatorError, ParameterError};
use clip_priors::PriorError;
use clip_solvers::SolverError;

use crate::io::IoError;

/// Why a pipeline step failed; each variant carries the layer's own error, which names the
/// parameter, shape or file at fault.
#[derive(Debug, thiserror::Error)]
pub enum ImagingError {
    /// A pipeline parameter is outside its valid range.
    #[error(transparent)]
    InvalidParameter(#[from] ParameterError),
    /// Building an operator failed.
    #[error(transparent)]
    Operator(#[from] OperatorError),
    /// A prior refused its parameters.
    #[error(transparent)]
    Prior(#[from] PriorError),
    /// A solver failed.
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// Reading or writing a file failed.
    #[error(transparent)]
    Io(#[from] IoError),
}

impl ImagingError {
    /// Shorthand for [`ImagingError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        ParameterError::new(name, value, reason).into()
    }
}
