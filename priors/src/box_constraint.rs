//! [`BoxConstraint`]: bounds `lo <= x <= hi`, non-negativity included.

use clip_operators::{RealScalar, Scalar};
use num_traits::Zero;

use crate::{PriorError, PriorResult, Prox};

/// The indicator of the real box `{x : lo <= x_i <= hi, Im x_i = 0}` (`lo` may be `-inf`, `hi`
/// `+inf`); [`BoxConstraint::non_negative`] is `[0, inf)`. Its conjugate is the support function
/// `f*(y) = sum_i max(lo Re y_i, hi Re y_i)`:
///
/// ```text
/// prox_{tau f}(x)_i    = clamp(Re x_i, lo, hi)                        (projection, any tau)
/// prox_{sigma f*}(v)_i = Re v_i - sigma hi  if Re v_i > sigma hi,
///                        Re v_i - sigma lo  if Re v_i < sigma lo,   0 otherwise;  plus i Im v_i
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxConstraint {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

impl BoxConstraint {
    /// The box `[lo, hi]` (`lo <= hi`, neither NaN; infinite bounds allowed).
    pub fn new(lo: f64, hi: f64) -> Result<Self, PriorError> {
        if lo.is_nan() || hi.is_nan() || lo > hi || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            return Err(PriorError::invalid(
                "bounds",
                format!("[{lo}, {hi}]"),
                "need lo <= hi, not NaN, and a non-empty box",
            ));
        }
        Ok(BoxConstraint { lo, hi })
    }

    /// Non-negativity, `x >= 0`.
    pub fn non_negative() -> Self {
        BoxConstraint {
            lo: 0.0,
            hi: f64::INFINITY,
        }
    }
}

impl<T: Scalar> Prox<T> for BoxConstraint {
    /// One scalar map per element, with scalar parameters.
    fn is_elementwise(&self) -> bool {
        true
    }
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        let inside = x.iter().all(|v| {
            let r = v.re().to_f64_lossy();
            v.im().is_zero() && r >= self.lo && r <= self.hi
        });
        Ok(if inside { 0.0 } else { f64::INFINITY })
    }
    fn prox_unchecked(&self, out: &mut [T], x: &[T], _tau: T::Real) -> PriorResult {
        let (lo, hi) = (
            T::Real::from_f64_lossy(self.lo),
            T::Real::from_f64_lossy(self.hi),
        );
        for (o, &v) in out.iter_mut().zip(x) {
            let r = v.re();
            *o = T::from_real(if r < lo {
                lo
            } else if r > hi {
                hi
            } else {
                r
            });
        }
        Ok(())
    }
    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], sigma: T::Real) -> PriorResult {
        let s = sigma.to_f64_lossy();
        for (o, &z) in out.iter_mut().zip(v) {
            let u = z.re().to_f64_lossy();
            let re = if u > s * self.hi {
                u - s * self.hi
            } else if u < s * self.lo {
                u - s * self.lo
            } else {
                0.0
            };
            *o = T::from_parts(T::Real::from_f64_lossy(re), z.im());
        }
        Ok(())
    }
}
