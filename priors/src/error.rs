//! Errors of the priors layer.

use clip_operators::{LengthError, ParameterError};

/// What went wrong in a proximal or denoising call; every variant says which value was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PriorError {
    /// A parameter (step, weight, radius, bound, noise level) is outside its valid range.
    #[error(transparent)]
    InvalidParameter(#[from] ParameterError),
    /// The input or output length does not match the prior's shape (or the other vectors).
    #[error(transparent)]
    LengthMismatch(#[from] LengthError),
    /// The input holds a NaN or an infinity.
    #[error("non-finite value in {context} at index {index}")]
    NonFinite {
        /// Which array.
        context: &'static str,
        /// The flat index of the first non-finite value.
        index: usize,
    },
    /// The function has no value to report (a plug-and-play denoiser stands in for a prox that
    /// belongs to no known objective); solvers record NaN for it.
    #[error("{0} has no objective value")]
    NoObjective(&'static str),
}

/// The result of a prior's methods: `Result<T, PriorError>` (`()` by default).
pub type PriorResult<T = ()> = Result<T, PriorError>;

impl PriorError {
    /// Shorthand for [`PriorError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        ParameterError::new(name, value, reason).into()
    }
}

/// Checks a step size `tau`: finite and positive.
pub(crate) fn check_step(name: &'static str, tau: f64) -> PriorResult {
    ParameterError::positive(name, tau)?;
    Ok(())
}

/// Checks a non-negative finite weight.
pub(crate) fn check_weight(name: &'static str, w: f64) -> PriorResult {
    ParameterError::non_negative(name, w)?;
    Ok(())
}

/// `Err(NonFinite)` naming `context` when `x` holds a NaN or an infinity.
pub(crate) fn check_finite<T: clip_operators::Scalar>(
    context: &'static str,
    x: &[T],
) -> PriorResult {
    match x.iter().position(|v| !v.is_finite_value()) {
        Some(index) => Err(PriorError::NonFinite { context, index }),
        None => Ok(()),
    }
}

/// Checks that `out` and `x` have the same length (and `expected`, when the prior has a shape).
pub(crate) fn check_lengths(
    context: &'static str,
    out: usize,
    x: usize,
    expected: Option<usize>,
) -> PriorResult {
    Ok(LengthError::check(
        context,
        &[x, out],
        expected.unwrap_or(x),
    )?)
}

/// The real parts of `x`; an error when any imaginary part is non-zero (for priors of real
/// images: TV, wavelet shrinkage).
pub(crate) fn real_parts<T: clip_operators::Scalar>(x: &[T]) -> Result<Vec<T::Real>, PriorError> {
    use clip_operators::RealScalar;
    if T::IS_COMPLEX && x.iter().any(|v| v.im().to_f64_lossy() != 0.0) {
        return Err(PriorError::invalid(
            "input",
            "complex",
            "acts on real images only",
        ));
    }
    Ok(x.iter().map(|v| v.re()).collect())
}
