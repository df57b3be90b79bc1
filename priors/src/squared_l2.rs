//! [`SquaredL2`]: the Tikhonov prior `(lambda / 2) ||x||^2`.

use clip_operators::{RealScalar, Scalar};
use num_traits::One;

use crate::error::check_weight;
use crate::{PriorError, PriorResult, Prox};

/// `f(x) = (lambda / 2) ||x||^2`, `f*(y) = ||y||^2 / (2 lambda)`:
///
/// ```text
/// prox_{tau f}(x)    = x / (1 + tau lambda)
/// prox_{sigma f*}(v) = v lambda / (lambda + sigma)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquaredL2 {
    lambda: f64,
}

impl SquaredL2 {
    /// `(lambda / 2) ||x||^2` with `lambda > 0`.
    pub fn new(lambda: f64) -> Result<Self, PriorError> {
        check_weight("lambda", lambda)?;
        if lambda == 0.0 {
            return Err(PriorError::invalid("lambda", 0, "must be positive"));
        }
        Ok(SquaredL2 { lambda })
    }
}

impl<T: Scalar> Prox<T> for SquaredL2 {
    /// One scalar map per element, with scalar parameters.
    fn is_elementwise(&self) -> bool {
        true
    }
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        Ok(0.5 * self.lambda * x.iter().map(|v| v.abs_sqr_f64()).sum::<f64>())
    }
    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let s = T::Real::one() / (T::Real::one() + tau * T::Real::from_f64_lossy(self.lambda));
        for (o, &v) in out.iter_mut().zip(x) {
            *o = v.scale(s);
        }
        Ok(())
    }
    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], sigma: T::Real) -> PriorResult {
        let l = T::Real::from_f64_lossy(self.lambda);
        let s = l / (l + sigma);
        for (o, &z) in out.iter_mut().zip(v) {
            *o = z.scale(s);
        }
        Ok(())
    }
}
