//! The [`Denoiser`] trait (for RED and plug-and-play) and [`ProxDenoiser`], the MAP denoiser of
//! any [`Prox`] prior.

use std::fmt::Debug;

use clip_operators::{RealScalar, Scalar};

use crate::{PriorError, PriorResult, Prox};

/// A denoiser `D_sigma`: an estimate of the clean signal from `x = clean + noise`, noise of standard
/// deviation `sigma` (in the units of the data).
pub trait Denoiser<T: Scalar>: Send + Sync + Debug {
    /// `out = D_sigma(x)`.
    ///
    /// # Errors
    /// `sigma` not positive and finite, mismatched lengths, or the denoiser's own limits.
    fn denoise(&self, out: &mut [T], x: &[T], sigma: T::Real) -> PriorResult;
}

/// The maximum-a-posteriori denoiser of a prior `exp(-f)` under Gaussian noise of standard
/// deviation `sigma`: `D_sigma(x) = argmin_z f(z) + ||z - x||^2 / (2 sigma^2) = prox_{sigma^2 f}(x)`.
#[derive(Debug, Clone)]
pub struct ProxDenoiser<P> {
    prior: P,
}

impl<P> ProxDenoiser<P> {
    /// The MAP denoiser of `prior`.
    pub fn new(prior: P) -> Self {
        ProxDenoiser { prior }
    }
}

impl<T: Scalar, P: Prox<T>> Denoiser<T> for ProxDenoiser<P> {
    fn denoise(&self, out: &mut [T], x: &[T], sigma: T::Real) -> PriorResult {
        let s = sigma.to_f64_lossy();
        if !(s.is_finite() && s > 0.0) {
            return Err(PriorError::invalid(
                "sigma",
                s,
                "must be positive and finite",
            ));
        }
        self.prior.prox(out, x, sigma * sigma)
    }
}
