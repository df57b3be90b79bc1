//! [`LiftError`]: what reading or reconstructing a LIFT snapshot can fail on.

use std::path::PathBuf;

use crate::io::IoError;
use crate::ImagingError;

/// Why a LIFT step failed; every variant names the file, field or parameter at fault.
#[derive(Debug, thiserror::Error)]
pub enum LiftError {
    /// The file could not be read or is not a valid MAT-file, or one of its variables or struct
    /// fields is missing or has the wrong class, shape or a non-finite value
    /// ([`IoError::Field`]).
    #[error(transparent)]
    Io(#[from] IoError),
    /// The distortion sidecar is unreadable, of another schema, inconsistent with its own check
    /// points, or does not fit the image it is applied to.
    #[error("{path}: {reason}")]
    Sidecar {
        /// The sidecar.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A parameter of the pipeline is out of range.
    #[error("invalid {name} = {value}: {reason}")]
    Parameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// Building the model or solving failed.
    #[error(transparent)]
    Imaging(#[from] ImagingError),
}

impl LiftError {
    /// Shorthand for [`LiftError::Parameter`].
    pub fn parameter(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        LiftError::Parameter {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

impl From<clip_operators::OperatorError> for LiftError {
    fn from(e: clip_operators::OperatorError) -> Self {
        LiftError::Imaging(e.into())
    }
}

impl From<clip_solvers::SolverError> for LiftError {
    fn from(e: clip_solvers::SolverError) -> Self {
        LiftError::Imaging(e.into())
    }
}

impl From<clip_priors::PriorError> for LiftError {
    fn from(e: clip_priors::PriorError) -> Self {
        LiftError::Imaging(e.into())
    }
}
