//! [`GroupL21`]: the mixed `l2,1` norm of grouped components (isotropic TV of a gradient field,
//! joint sparsity across views or time bins).

use rayon::prelude::*;

use clip_operators::{RealScalar, Scalar};

use crate::error::check_weight;
use crate::{PriorError, PriorResult, Prox};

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

    /// Applies `scale(||x[:, p]||)` to every group, in parallel blocks of groups on long
    /// vectors (the same values as one pass: every group is computed alone).
    fn scale_groups<T: Scalar>(
        &self,
        out: &mut [T],
        x: &[T],
        scale: impl Fn(f64) -> f64 + Sync,
    ) -> PriorResult {
        let g = self.groups(x.len())?;
        let comps = self.components;
        let factor = |p: usize| {
            let n: f64 = (0..comps)
                .map(|c| x[c * g + p].abs_sqr_f64())
                .sum::<f64>()
                .sqrt();
            T::Real::from_f64_lossy(scale(n))
        };
        if x.len() < clip_operators::PARALLEL_MIN_LEN {
            for p in 0..g {
                let s = factor(p);
                for c in 0..comps {
                    out[c * g + p] = x[c * g + p].scale(s);
                }
            }
            return Ok(());
        }
        if comps == 2 {
            // The 2-D gradient's case: both components in one pass.
            let (o0, o1) = out.split_at_mut(g);
            o0.par_chunks_mut(GROUP_BLOCK)
                .zip(o1.par_chunks_mut(GROUP_BLOCK))
                .enumerate()
                .for_each(|(b, (o0, o1))| {
                    let p0 = b * GROUP_BLOCK;
                    for (k, (a, c)) in o0.iter_mut().zip(o1.iter_mut()).enumerate() {
                        let s = factor(p0 + k);
                        *a = x[p0 + k].scale(s);
                        *c = x[g + p0 + k].scale(s);
                    }
                });
            return Ok(());
        }
        // Any other count: one parallel pass per component (the factor recomputed in each).
        for (c, oc) in out.chunks_mut(g).enumerate() {
            oc.par_chunks_mut(GROUP_BLOCK)
                .enumerate()
                .for_each(|(b, oc)| {
                    let p0 = b * GROUP_BLOCK;
                    for (k, o) in oc.iter_mut().enumerate() {
                        *o = x[c * g + p0 + k].scale(factor(p0 + k));
                    }
                });
        }
        Ok(())
    }
}

/// Groups per parallel task of [`GroupL21::scale_groups`].
const GROUP_BLOCK: usize = 1 << 14;

impl<T: Scalar> Prox<T> for GroupL21 {
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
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
    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let t = tau.to_f64_lossy() * self.lambda;
        self.scale_groups(out, x, |n| if n <= t { 0.0 } else { 1.0 - t / n })
    }
    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], _sigma: T::Real) -> PriorResult {
        let l = self.lambda;
        self.scale_groups(out, v, |n| if n <= l { 1.0 } else { l / n })
    }
}
