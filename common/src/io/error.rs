//! Errors of the I/O layer.

use std::path::PathBuf;

/// What went wrong reading or writing a file; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The operating system refused (missing file, permissions, disk full).
    #[error("{path}: {cause}")]
    Os {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        cause: std::io::Error,
    },
    /// The file is not a valid file of its format (truncated, corrupt header, inconsistent sizes).
    #[error("{path}: not a valid {format} file: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// The format expected.
        format: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A valid file of a kind this reader does not handle (dtype, colour type, rank, extension).
    #[error("{path}: unsupported {what}")]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What is unsupported.
        what: String,
    },
    /// A variable or field of a data file (a MAT-file's variable, a sidecar's key) is missing,
    /// or has the wrong class, shape or values.
    #[error("{path}: {field} {reason}")]
    Field {
        /// The file.
        path: PathBuf,
        /// The variable, `struct.field` or key.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The data to write cannot be written in this format.
    #[error("{path}: cannot write: {reason}")]
    InvalidData {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

impl IoError {
    /// [`IoError::Field`]: `field` of the file at `path` is wrong for `reason`.
    pub fn field(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        IoError::Field {
            path: path.into(),
            field: field.into(),
            reason: reason.into(),
        }
    }
}
