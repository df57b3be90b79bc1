//! Errors raised when an operator is built from bad parameters.

use crate::Shape;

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
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// Its value, as text.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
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
        OperatorError::InvalidParameter {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
