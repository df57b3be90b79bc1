//! [`DistributedError`]: what the distributed layer refuses.

use clip_operators::OperatorError;

/// Errors of the distributed vectors and operators.
#[derive(Debug, thiserror::Error)]
pub enum DistributedError {
    /// MPI could not be initialised as needed.
    #[error("MPI initialisation: {0}")]
    Initialisation(String),
    /// A vector or part of the wrong length.
    #[error("{what}: expected {expected} elements, got {got}")]
    Length {
        /// Which vector.
        what: &'static str,
        /// The length the partition gives.
        expected: usize,
        /// The length passed.
        got: usize,
    },
    /// A partition that does not fit its vector or communicator.
    #[error("partition: {0}")]
    Partition(String),
    /// The ranks' operators do not agree (different domains of a vertical stack, different
    /// ranges of a horizontal one), or a rank's operator is refused.
    #[error("operators across ranks: {0}")]
    Operators(String),
    /// More elements than one MPI call can count (`int` counts).
    #[error("{elements} elements exceed MPI's count limit {limit}")]
    TooLarge {
        /// Elements asked for.
        elements: usize,
        /// `INT_MAX`.
        limit: usize,
    },
    /// An operator of this rank could not be built.
    #[error(transparent)]
    Operator(#[from] OperatorError),
}
