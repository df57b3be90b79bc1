//! [`NlosError`]: what an NLOS simulation or reconstruction can fail on.

use clip_operators::{OperatorError, ParameterError};

use crate::io::IoError;

/// Why an NLOS step failed; every variant names the file, field or parameter at fault.
#[derive(Debug, thiserror::Error)]
pub enum NlosError {
    /// A parameter, a geometry or a data array is outside its valid range (wrong shape, NaN
    /// positions, an empty time window, a wall with fewer than 3 points).
    #[error(transparent)]
    InvalidParameter(#[from] ParameterError),
    /// A file could not be read or written, or a variable of a data file is missing or has
    /// the wrong class, shape or values ([`IoError::Field`]).
    #[error(transparent)]
    Io(#[from] IoError),
    /// Building an operator failed.
    #[error(transparent)]
    Operator(#[from] OperatorError),
    /// An iterative reconstruction failed.
    #[error(transparent)]
    Imaging(#[from] crate::ImagingError),
}

impl NlosError {
    /// Shorthand for [`NlosError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        ParameterError::new(name, value, reason).into()
    }
}
