//! Errors raised when an operator is built from bad parameters, and the two errors every crate of
//! clip shares: [`ParameterError`] (a value out of range) and [`LengthError`] (a vector of the
//! wrong length).

use std::borrow::Cow;

use crate::Shape;

/// A vector whose length does not match what it meets: where, the length passed and the length
/// expected.
///
/// The priors' and the solvers' errors wrap it (`PriorError::LengthMismatch`,
/// `SolverError::LengthMismatch`), so a length is refused with the same words everywhere.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("length mismatch in {context}: {got} versus {expected}")]
pub struct LengthError {
    /// Where it happened (`"cg: right-hand side vs operator range"`, `"L1Norm::prox"`).
    pub context: Cow<'static, str>,
    /// The length passed.
    pub got: usize,
    /// The length expected.
    pub expected: usize,
}

impl LengthError {
    /// `got` where `expected` was due, in `context`.
    pub fn new(context: impl Into<Cow<'static, str>>, got: usize, expected: usize) -> Self {
        LengthError {
            context: context.into(),
            got,
            expected,
        }
    }

    /// `Ok` when every length of `got` equals `expected`; otherwise the error for the first that
    /// does not. Allocates nothing (the context is a static string).
    ///
    /// # Errors
    /// The first mismatching length.
    pub fn check(context: &'static str, got: &[usize], expected: usize) -> Result<(), LengthError> {
        match got.iter().find(|&&g| g != expected) {
            Some(&g) => Err(LengthError::new(context, g, expected)),
            None => Ok(()),
        }
    }
}

/// A parameter outside its valid range: its name, its value as text and why it is refused.
///
/// Each crate's error type wraps it (`OperatorError::InvalidParameter`,
/// `PriorError::InvalidParameter`, `SolverError::InvalidParameter`,
/// `ImagingError::InvalidParameter`), so a parameter is refused with the same words everywhere.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid parameter {name} = {value}: {reason}")]
pub struct ParameterError {
    /// The parameter's name.
    pub name: &'static str,
    /// Its value, as text.
    pub value: String,
    /// Why it is invalid.
    pub reason: String,
}

impl ParameterError {
    /// `name = value` refused for `reason`.
    pub fn new(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        ParameterError {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// `Ok(v)` when `v` is positive and finite.
    ///
    /// # Errors
    /// Otherwise, naming `name`.
    pub fn positive(name: &'static str, v: f64) -> Result<f64, ParameterError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(ParameterError::new(name, v, "must be positive and finite"))
        }
    }

    /// `Ok(v)` when `v` is zero or positive and finite.
    ///
    /// # Errors
    /// Otherwise, naming `name`.
    pub fn non_negative(name: &'static str, v: f64) -> Result<f64, ParameterError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(ParameterError::new(
                name,
                v,
                "must be non-negative and finite",
            ))
        }
    }
}

/// What went wrong when building an operator; every variant names the offending shapes or values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OperatorError {
    /// Two operators (or an operator and data) whose shapes must agree do not.
    #[error("shape mismatch in {context}: {left} versus {right}")]
    ShapeMismatch {
        /// Where the mismatch happened (for example `"Compose: range of inner vs domain of outer"`).
        context: String,
        /// The first shape.
        left: Shape,
        /// The second shape.
        right: Shape,
    },
    /// A parameter is outside its valid range.
    #[error(transparent)]
    InvalidParameter(#[from] ParameterError),
    /// A list of operators that must not be empty is.
    #[error("{0} needs at least one operator")]
    Empty(&'static str),
}

impl OperatorError {
    /// Shorthand for [`OperatorError::ShapeMismatch`].
    pub fn mismatch(context: impl Into<String>, left: &Shape, right: &Shape) -> Self {
        OperatorError::ShapeMismatch {
            context: context.into(),
            left: left.clone(),
            right: right.clone(),
        }
    }
    /// Shorthand for [`OperatorError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        ParameterError::new(name, value, reason).into()
    }
}
