//! [`GroupL21`]: the mixed `l2,1` norm of grouped components (isotropic TV of a gradient field,
//! joint sparsity across views or time bins).

use clip_operators::{RealScalar, Scalar};

use crate::error::{check_lengths, check_step, check_weight};
use crate::{PriorError, Prox};

/// `f(x) = lambda sum_p ||x[:, p]||_2` for `x` laid out component-major as `[components, groups]`
/// (the layout of `Gradient`'s output `[ndim, ..shape]`: component `c` of group `p` is
/// `x[c * groups + p]`).
///
/// ```text
/// prox_{tau f}(x)[:, p]    = x[:, p] max(0, 1 - tau lambda / ||x[:, p]||)    (group soft threshold)
/// prox_{sigma f*}(v)[:, p] = v[:, p] min(1, lambda / ||v[:, p]||)            (group projection)
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroupL21 {
    lambda: f64,
    components: usize,
}

impl GroupL21 {
    /// `lambda >= 0` over vectors of `components` (at least 1) stacked component-major.
    pub fn new(lambda: f64, components: usize) -> Result<Self, PriorError> {
        check_weight("lambda", lambda)?;
        if components == 0 {
            return Err(PriorError::invalid("components", 0, "needs at least one"));
        }
        Ok(GroupL21 { lambda, components })
    }

    fn groups(&self, len: usize) -> Result<usize, PriorError> {
        if !len.is_multiple_of(self.components) {
            return Err(PriorError::invalid(
                "length",
                len,
                format!("must be a multiple of the {} components", self.components),
            ));
        }
        Ok(len / self.components)
    }

    /// Applies `scale(||x[:, p]||)` to every group.
    fn scale_groups<T: Scalar>(
        &self,
        out: &mut [T],
        x: &[T],
        scale: impl Fn(f64) -> f64,
    ) -> Result<(), PriorError> {
        let g = self.groups(x.len())?;
        for p in 0..g {
            let n: f64 = (0..self.components)
                .map(|c| x[c * g + p].abs_sqr_f64())
                .sum::<f64>()
                .sqrt();
            let s = T::Real::from_f64_lossy(scale(n));
            for c in 0..self.components {
                out[c * g + p] = x[c * g + p].scale(s);
            }
        }
        Ok(())
    }
}

impl<T: Scalar> Prox<T> for GroupL21 {
    fn value(&self, x: &[T]) -> Result<f64, PriorError> {
        let g = self.groups(x.len())?;
        let total: f64 = (0..g)
            .map(|p| {
                (0..self.components)
                    .map(|c| x[c * g + p].abs_sqr_f64())
                    .sum::<f64>()
                    .sqrt()
            })
            .sum();
        Ok(self.lambda * total)
    }
    fn prox(&self, out: &mut [T], x: &[T], tau: T::Real) -> Result<(), PriorError> {
        check_step("tau", tau.to_f64_lossy())?;
        check_lengths("GroupL21::prox", out.len(), x.len(), None)?;
        let t = tau.to_f64_lossy() * self.lambda;
        self.scale_groups(out, x, |n| if n <= t { 0.0 } else { 1.0 - t / n })
    }
    fn prox_conjugate(&self, out: &mut [T], v: &[T], sigma: T::Real) -> Result<(), PriorError> {
        check_step("sigma", sigma.to_f64_lossy())?;
        check_lengths("GroupL21::prox_conjugate", out.len(), v.len(), None)?;
        let l = self.lambda;
        self.scale_groups(out, v, |n| if n <= l { 1.0 } else { l / n })
    }
}
