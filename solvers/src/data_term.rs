//! The data terms `w/2 ||z - y||^2` ([`L2Data`]) and `w ||z - y||_1` ([`L1Data`]) as proximal
//! operators, so that ADMM and PDHG split them off the forward model (`z = F h`).

use operators::{RealScalar, Scalar};
use priors::{PriorError, Prox};

use crate::vector::check_finite;
use crate::SolverError;

fn check_step(name: &'static str, t: f64) -> Result<f64, PriorError> {
    if t.is_finite() && t > 0.0 {
        Ok(t)
    } else {
        Err(PriorError::invalid(name, t, "must be positive and finite"))
    }
}

fn check_lengths(context: &'static str, out: usize, x: usize, y: usize) -> Result<(), PriorError> {
    for got in [out, x] {
        if got != y {
            return Err(PriorError::LengthMismatch {
                context,
                got,
                expected: y,
            });
        }
    }
    Ok(())
}

fn checked_data<T: Scalar>(y: Vec<T>, weight: f64) -> Result<(Vec<T>, f64), SolverError> {
    check_finite("data term: measurements", &y)?;
    if !(weight.is_finite() && weight > 0.0) {
        return Err(SolverError::invalid(
            "weight",
            weight,
            "must be positive and finite",
        ));
    }
    Ok((y, weight))
}

/// The least-squares data term `f(z) = w/2 ||z - y||^2` (Gaussian noise).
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
    pub fn new(y: Vec<T>, weight: f64) -> Result<Self, SolverError> {
        let (y, weight) = checked_data(y, weight)?;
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
    fn value(&self, z: &[T]) -> f64 {
        let s: f64 = z
            .iter()
            .zip(&self.y)
            .map(|(&a, &b)| (a - b).abs_sqr_f64())
            .sum();
        0.5 * self.weight * s
    }

    fn prox(&self, out: &mut [T], x: &[T], tau: T::Real) -> Result<(), PriorError> {
        let t = check_step("tau", tau.to_f64_lossy())?;
        check_lengths("L2Data::prox", out.len(), x.len(), self.y.len())?;
        let tw = T::Real::from_f64_lossy(t * self.weight);
        let inv = T::Real::from_f64_lossy(1.0 / (1.0 + t * self.weight));
        for ((o, &v), &b) in out.iter_mut().zip(x).zip(&self.y) {
            *o = b.scale_add(tw, v).scale(inv);
        }
        Ok(())
    }

    fn prox_conjugate(&self, out: &mut [T], v: &[T], sigma: T::Real) -> Result<(), PriorError> {
        let s = check_step("sigma", sigma.to_f64_lossy())?;
        check_lengths("L2Data::prox_conjugate", out.len(), v.len(), self.y.len())?;
        let ms = T::Real::from_f64_lossy(-s);
        let inv = T::Real::from_f64_lossy(1.0 / (1.0 + s / self.weight));
        for ((o, &u), &b) in out.iter_mut().zip(v).zip(&self.y) {
            *o = b.scale_add(ms, u).scale(inv);
        }
        Ok(())
    }
}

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
    pub fn new(y: Vec<T>, weight: f64) -> Result<Self, SolverError> {
        let (y, weight) = checked_data(y, weight)?;
        Ok(L1Data { y, weight })
    }

    /// The measurements `y`.
    pub fn measurements(&self) -> &[T] {
        &self.y
    }
}

impl<T: Scalar> Prox<T> for L1Data<T> {
    fn value(&self, z: &[T]) -> f64 {
        let s: f64 = z
            .iter()
            .zip(&self.y)
            .map(|(&a, &b)| (a - b).modulus().to_f64_lossy())
            .sum();
        self.weight * s
    }

    fn prox(&self, out: &mut [T], x: &[T], tau: T::Real) -> Result<(), PriorError> {
        let t = check_step("tau", tau.to_f64_lossy())?;
        check_lengths("L1Data::prox", out.len(), x.len(), self.y.len())?;
        let thr = T::Real::from_f64_lossy(t * self.weight);
        for ((o, &v), &b) in out.iter_mut().zip(x).zip(&self.y) {
            *o = b + priors::soft_threshold(v - b, thr);
        }
        Ok(())
    }

    fn prox_conjugate(&self, out: &mut [T], v: &[T], sigma: T::Real) -> Result<(), PriorError> {
        let s = check_step("sigma", sigma.to_f64_lossy())?;
        check_lengths("L1Data::prox_conjugate", out.len(), v.len(), self.y.len())?;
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
