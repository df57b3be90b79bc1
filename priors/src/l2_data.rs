//! [`L2Data`]: the least-squares data term `w/2 ||z - y||^2` as a proximal operator.

use clip_operators::{ParameterError, RealScalar, Scalar};

use crate::error::check_finite;
use crate::{PriorError, PriorResult, Prox};

/// The least-squares data term `f(z) = w/2 ||z - y||^2` (Gaussian noise), for splitting methods
/// that take the data fit apart from the forward model (`z = F h` in ADMM and PDHG).
///
/// ```text
/// prox_{tau f}(x)    = (x + tau w y) / (1 + tau w)
/// prox_{sigma f*}(v) = (v - sigma y) / (1 + sigma / w)        (f*(u) = <u, y> + ||u||^2 / (2w))
/// ```
#[derive(Debug, Clone)]
pub struct L2Data<T: Scalar> {
    y: Vec<T>,
    weight: f64,
}

impl<T: Scalar> L2Data<T> {
    /// `w/2 ||z - y||^2` with `w > 0`.
    ///
    /// # Errors
    /// Non-finite measurements or a weight that is not positive and finite.
    pub fn new(y: Vec<T>, weight: f64) -> Result<Self, PriorError> {
        check_finite("data term: measurements", &y)?;
        let weight = ParameterError::positive("weight", weight)?;
        Ok(L2Data { y, weight })
    }

    /// The measurements `y`.
    pub fn measurements(&self) -> &[T] {
        &self.y
    }

    /// The weight `w`.
    pub fn weight(&self) -> f64 {
        self.weight
    }
}

impl<T: Scalar> Prox<T> for L2Data<T> {
    /// The length of the data `y`.
    fn input_len(&self) -> Option<usize> {
        Some(self.y.len())
    }

    fn value_unchecked(&self, z: &[T]) -> PriorResult<f64> {
        let s: f64 = z
            .iter()
            .zip(&self.y)
            .map(|(&a, &b)| (a - b).abs_sqr_f64())
            .sum();
        Ok(0.5 * self.weight * s)
    }

    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let t = tau.to_f64_lossy();
        let tw = T::Real::from_f64_lossy(t * self.weight);
        let inv = T::Real::from_f64_lossy(1.0 / (1.0 + t * self.weight));
        for ((o, &v), &b) in out.iter_mut().zip(x).zip(&self.y) {
            *o = b.scale_add(tw, v).scale(inv);
        }
        Ok(())
    }

    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], sigma: T::Real) -> PriorResult {
        let s = sigma.to_f64_lossy();
        let ms = T::Real::from_f64_lossy(-s);
        let inv = T::Real::from_f64_lossy(1.0 / (1.0 + s / self.weight));
        for ((o, &u), &b) in out.iter_mut().zip(v).zip(&self.y) {
            *o = b.scale_add(ms, u).scale(inv);
        }
        Ok(())
    }
}
