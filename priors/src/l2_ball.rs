//! [`L2Ball`]: the constraint `||x|| <= r` (a data-fidelity bound for known noise energy).

use clip_operators::{norm_f64, RealScalar, Scalar};

use crate::error::check_weight;
use crate::{PriorError, PriorResult, Prox};

/// The indicator of `{x : ||x||_2 <= r}`; its conjugate is the support function `r ||y||`:
///
/// ```text
/// prox_{tau f}(x)    = x min(1, r / ||x||)                      (projection, any tau)
/// prox_{sigma f*}(v) = v max(0, 1 - sigma r / ||v||)            (block soft threshold)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L2Ball {
    radius: f64,
}

impl L2Ball {
    /// The ball of radius `r >= 0` about the origin.
    pub fn new(radius: f64) -> Result<Self, PriorError> {
        check_weight("radius", radius)?;
        Ok(L2Ball { radius })
    }
}

impl<T: Scalar> Prox<T> for L2Ball {
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        // Rounding slack of the projection (a projected point is inside): 16 sqrt(n) ulps.
        let slack = 16.0 * (x.len().max(1) as f64).sqrt() * T::Real::EPS.to_f64_lossy();
        Ok(
            if norm_f64(x) <= self.radius * (1.0 + slack) + f64::MIN_POSITIVE {
                0.0
            } else {
                f64::INFINITY
            },
        )
    }
    fn prox_unchecked(&self, out: &mut [T], x: &[T], _tau: T::Real) -> PriorResult {
        let n = norm_f64(x);
        let s = if n <= self.radius {
            1.0
        } else {
            self.radius / n
        };
        let s = T::Real::from_f64_lossy(s);
        for (o, &v) in out.iter_mut().zip(x) {
            *o = v.scale(s);
        }
        Ok(())
    }
    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], sigma: T::Real) -> PriorResult {
        let n = norm_f64(v);
        let t = sigma.to_f64_lossy() * self.radius;
        let s = if n <= t { 0.0 } else { 1.0 - t / n };
        let s = T::Real::from_f64_lossy(s);
        for (o, &z) in out.iter_mut().zip(v) {
            *o = z.scale(s);
        }
        Ok(())
    }
}
