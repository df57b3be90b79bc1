//! [`L1Data`]: the robust data term `w ||z - y||_1` as a proximal operator.

use clip_operators::{ParameterError, RealScalar, Scalar};

use crate::error::check_finite;
use crate::{soft_threshold, PriorError, PriorResult, Prox};

/// The robust data term `f(z) = w ||z - y||_1` (the published CLIP objective `||f - F h||_1`;
/// impulsive noise, outliers, hot pixels). For complex data the modulus replaces `|.|`.
///
/// ```text
/// prox_{tau f}(x)    = y + soft(x - y, tau w)
/// prox_{sigma f*}(v) = clip(v - sigma y, w)        (projection onto |u_i| <= w)
/// ```
#[derive(Debug, Clone)]
pub struct L1Data<T: Scalar> {
    y: Vec<T>,
    weight: f64,
}

impl<T: Scalar> L1Data<T> {
    /// `w ||z - y||_1` with `w > 0`.
    ///
    /// # Errors
    /// Non-finite measurements or a weight that is not positive and finite.
    pub fn new(y: Vec<T>, weight: f64) -> Result<Self, PriorError> {
        check_finite("data term: measurements", &y)?;
        let weight = ParameterError::positive("weight", weight)?;
        Ok(L1Data { y, weight })
    }

    /// The measurements `y`.
    pub fn measurements(&self) -> &[T] {
        &self.y
    }
}

impl<T: Scalar> Prox<T> for L1Data<T> {
    /// The length of the data `y`.
    fn input_len(&self) -> Option<usize> {
        Some(self.y.len())
    }

    fn value_unchecked(&self, z: &[T]) -> PriorResult<f64> {
        let s: f64 = z
            .iter()
            .zip(&self.y)
            .map(|(&a, &b)| (a - b).modulus().to_f64_lossy())
            .sum();
        Ok(self.weight * s)
    }

    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let t = tau.to_f64_lossy();
        let thr = T::Real::from_f64_lossy(t * self.weight);
        for ((o, &v), &b) in out.iter_mut().zip(x).zip(&self.y) {
            *o = b + soft_threshold(v - b, thr);
        }
        Ok(())
    }

    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], sigma: T::Real) -> PriorResult {
        let s = sigma.to_f64_lossy();
        let ms = T::Real::from_f64_lossy(-s);
        let w = self.weight;
        for ((o, &u), &b) in out.iter_mut().zip(v).zip(&self.y) {
            let z = b.scale_add(ms, u);
            let m = z.modulus().to_f64_lossy();
            *o = if m > w {
                z.scale(T::Real::from_f64_lossy(w / m))
            } else {
                z
            };
        }
        Ok(())
    }
}
