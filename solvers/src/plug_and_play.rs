//! [`PlugAndPlay`]: a denoiser in the place of a proximal operator (plug-and-play FISTA and ADMM).

use clip_operators::{RealScalar, Scalar};
use clip_priors::PriorResult;
use clip_priors::{Denoiser, PriorError, Prox};

/// Plug-and-play prior (Venkatakrishnan, Bouman and Wohlberg 2013): the prox step of FISTA or
/// ADMM is replaced by a denoiser at a fixed noise level,
///
/// ```text
/// prox_{tau h}(x)  :=  D_sigma(x)          (tau is ignored)
/// ```
///
/// so [`fista`](crate::fista) becomes PnP-ISTA/FISTA and [`admm`](crate::admm) with
/// `K = Identity` becomes PnP-ADMM. There is no objective behind a general denoiser:
/// [`value`](Prox::value) is [`PriorError::NoObjective`], which the solvers record as NaN, so
/// the histories of plug-and-play runs hold only residuals (and the reference error), and
/// convergence follows from the denoiser's own properties.
#[derive(Debug, Clone)]
pub struct PlugAndPlay<D> {
    denoiser: D,
    sigma: f64,
}

impl<D> PlugAndPlay<D> {
    /// `denoiser` run at noise level `sigma` (data units).
    ///
    /// # Errors
    /// `sigma` not positive and finite.
    pub fn new(denoiser: D, sigma: f64) -> Result<Self, PriorError> {
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(PriorError::invalid(
                "sigma",
                sigma,
                "must be positive and finite",
            ));
        }
        Ok(PlugAndPlay { denoiser, sigma })
    }

    /// The denoiser's noise level.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
}

impl<T: Scalar, D: Denoiser<T>> Prox<T> for PlugAndPlay<D> {
    fn value_unchecked(&self, _x: &[T]) -> PriorResult<f64> {
        Err(PriorError::NoObjective("PlugAndPlay"))
    }
    fn prox_unchecked(&self, out: &mut [T], x: &[T], _tau: T::Real) -> PriorResult {
        self.denoiser
            .denoise(out, x, T::Real::from_f64_lossy(self.sigma))
    }
    /// Plug-and-play has no conjugate; PDHG cannot use it.
    fn prox_conjugate_unchecked(&self, _out: &mut [T], _v: &[T], _sigma: T::Real) -> PriorResult {
        Err(PriorError::invalid(
            "prior",
            "PlugAndPlay",
            "a denoiser has no convex conjugate: use it with fista or admm, not pdhg",
        ))
    }
}
