//! [`L1Norm`]: the sparsity prior `lambda ||x||_1`.

use clip_operators::{RealScalar, Scalar};

use crate::error::check_weight;
use crate::{PriorError, PriorResult, Prox};

/// `f(x) = lambda sum_i |x_i|` (complex-aware: `|x_i|` is the modulus).
///
/// ```text
/// prox_{tau f}(x)_i   = x_i max(0, 1 - tau lambda / |x_i|)      (soft threshold; 0 at x_i = 0)
/// prox_{sigma f*}(v)_i = v_i min(1, lambda / |v_i|)              (projection onto |v_i| <= lambda)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L1Norm {
    pub(crate) lambda: f64,
}

impl L1Norm {
    /// `lambda ||x||_1` with `lambda >= 0`.
    pub fn new(lambda: f64) -> Result<Self, PriorError> {
        check_weight("lambda", lambda)?;
        Ok(L1Norm { lambda })
    }
}

/// `x max(0, 1 - t / |x|)`: the complex-aware soft threshold at `t`.
#[inline]
pub fn soft_threshold<T: Scalar>(x: T, t: T::Real) -> T {
    let m = x.modulus();
    if m <= t {
        T::zero()
    } else {
        x.scale((m - t) / m)
    }
}

impl<T: Scalar> Prox<T> for L1Norm {
    /// One scalar map per element, with scalar parameters.
    fn is_elementwise(&self) -> bool {
        true
    }
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        Ok(self.lambda * x.iter().map(|v| v.modulus().to_f64_lossy()).sum::<f64>())
    }
    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let t = tau * T::Real::from_f64_lossy(self.lambda);
        for (o, &v) in out.iter_mut().zip(x) {
            *o = soft_threshold(v, t);
        }
        Ok(())
    }
    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], _sigma: T::Real) -> PriorResult {
        let lambda = T::Real::from_f64_lossy(self.lambda);
        for (o, &z) in out.iter_mut().zip(v) {
            let m = z.modulus();
            *o = if m <= lambda { z } else { z.scale(lambda / m) };
        }
        Ok(())
    }
}
