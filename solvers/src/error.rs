//! [`SolverError`]: everything a solver can refuse or run into, each variant naming where. It is
//! the one error type of every solver of the crate.

use clip_operators::{LengthError, OperatorError, ParameterError};
use clip_priors::PriorError;

/// Why a solve failed. A solver never returns a NaN image: non-finite input is refused before the
/// first iteration, and an iterate that turns non-finite or grows without bound stops the run with
/// [`SolverError::Diverged`] (the solution buffer then holds the last finite iterate).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// A parameter (step, tolerance, iteration cap, penalty, weight) is outside its valid range.
    #[error(transparent)]
    InvalidParameter(#[from] ParameterError),
    /// A vector's length does not match the operator it meets (its context names which vector,
    /// for example `"cg: right-hand side vs operator range"`).
    #[error(transparent)]
    LengthMismatch(#[from] LengthError),
    /// The data, the warm start or a reference holds a NaN or an infinity.
    #[error("non-finite value in {context} at index {index}")]
    NonFinite {
        /// Which array.
        context: &'static str,
        /// Flat index of the first non-finite value.
        index: usize,
    },
    /// In a distributed solve, another process's part of an array holds a NaN or an infinity
    /// (that process reports [`NonFinite`](Self::NonFinite) with the index).
    #[error("non-finite value in {context} on another process")]
    NonFiniteElsewhere {
        /// Which array.
        context: &'static str,
    },
    /// The iteration produced a non-finite or exploding quantity (a step larger than `1/L`, an
    /// indefinite system, a denoiser that is not non-expansive).
    #[error("diverged at iteration {iteration}: {quantity} = {value}")]
    Diverged {
        /// The iteration at which it was detected (1-based).
        iteration: usize,
        /// What blew up.
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// A Krylov method broke down (for CG: `p^H A p <= 0`, the operator is not positive definite).
    #[error("breakdown at iteration {iteration}: {reason}")]
    Breakdown {
        /// The iteration (1-based).
        iteration: usize,
        /// What happened.
        reason: String,
    },
    /// A prior's proximal or denoising step failed.
    #[error(transparent)]
    Prior(#[from] PriorError),
    /// An operator could not be built (step-size estimation, normal operators).
    #[error(transparent)]
    Operator(#[from] OperatorError),
}

impl SolverError {
    /// Shorthand for [`SolverError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        ParameterError::new(name, value, reason).into()
    }
}

/// `Ok` when `v` is positive and finite.
pub(crate) fn check_positive(name: &'static str, v: f64) -> Result<f64, SolverError> {
    Ok(ParameterError::positive(name, v)?)
}

/// `Ok` when `v` is zero or positive and finite.
pub(crate) fn check_non_negative(name: &'static str, v: f64) -> Result<f64, SolverError> {
    Ok(ParameterError::non_negative(name, v)?)
}

/// `Ok` when `n >= 1`.
pub(crate) fn check_iterations(name: &'static str, n: usize) -> Result<usize, SolverError> {
    if n >= 1 {
        Ok(n)
    } else {
        Err(SolverError::invalid(
            name,
            n,
            "needs at least one iteration",
        ))
    }
}

/// `Ok` when `got == expected`.
pub(crate) fn check_len(
    context: &'static str,
    got: usize,
    expected: usize,
) -> Result<(), SolverError> {
    Ok(LengthError::check(context, &[got], expected)?)
}
