//! Errors of the priors layer.

/// What went wrong in a proximal or denoising call; every variant says which value was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PriorError {
    /// A parameter (step, weight, radius, bound, noise level) is outside its valid range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// Its value, as text.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The input or output length does not match the prior's shape.
    #[error("length mismatch in {context}: {got} versus {expected}")]
    LengthMismatch {
        /// Where it happened.
        context: &'static str,
        /// The length passed.
        got: usize,
        /// The length expected.
        expected: usize,
    },
    /// The input holds a NaN or an infinity.
    #[error("non-finite value in {context} at index {index}")]
    NonFinite {
        /// Which array.
        context: &'static str,
        /// The flat index of the first non-finite value.
        index: usize,
    },
}

impl PriorError {
    /// Shorthand for [`PriorError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        PriorError::InvalidParameter {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// Checks a step size `tau`: finite and positive.
pub(crate) fn check_step(name: &'static str, tau: f64) -> Result<(), PriorError> {
    if tau.is_finite() && tau > 0.0 {
        Ok(())
    } else {
        Err(PriorError::invalid(
            name,
            tau,
            "must be positive and finite",
        ))
    }
}

/// Checks a non-negative finite weight.
pub(crate) fn check_weight(name: &'static str, w: f64) -> Result<(), PriorError> {
    if w.is_finite() && w >= 0.0 {
        Ok(())
    } else {
        Err(PriorError::invalid(
            name,
            w,
            "must be non-negative and finite",
        ))
    }
}

/// Checks that `out` and `x` have the same length (and `expected`, when the prior has a shape).
pub(crate) fn check_lengths(
    context: &'static str,
    out: usize,
    x: usize,
    expected: Option<usize>,
) -> Result<(), PriorError> {
    let want = expected.unwrap_or(x);
    for got in [x, out] {
        if got != want {
            return Err(PriorError::LengthMismatch {
                context,
                got,
                expected: want,
            });
        }
    }
    Ok(())
}
