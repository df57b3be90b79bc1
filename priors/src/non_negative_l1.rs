//! [`NonNegativeL1`]: sparsity with non-negativity, `lambda ||x||_1 + i_{x >= 0}`.

use clip_operators::{RealScalar, Scalar};
use num_traits::Zero;

use crate::error::check_weight;
use crate::{PriorError, PriorResult, Prox};

/// `f(x) = lambda sum_i x_i` on the real non-negative orthant (`+inf` elsewhere): the prior of
/// LIFT's reconstructions (parallel for long vectors) (soft threshold, then negatives set to zero). Its conjugate is the
/// indicator of `{v : Re v_i <= lambda}`:
///
/// ```text
/// prox_{tau f}(x)_i    = max(Re x_i - tau lambda, 0)          (shrink, then clip at 0: one step)
/// prox_{sigma f*}(v)_i = min(Re v_i, lambda) + i Im v_i        (projection onto Re v <= lambda)
/// ```
///
/// The first line equals [`L1Norm`](crate::L1Norm)'s soft threshold followed by
/// [`BoxConstraint::non_negative`](crate::BoxConstraint::non_negative), which is what
/// `prox_l1_GPU` then `x(x < 0) = 0` do in LIFT's `Solver_PlugPlay_FISTA.m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonNegativeL1 {
    lambda: f64,
}

impl NonNegativeL1 {
    /// `lambda ||x||_1 + i_{x >= 0}` with `lambda >= 0`.
    pub fn new(lambda: f64) -> Result<Self, PriorError> {
        check_weight("lambda", lambda)?;
        Ok(NonNegativeL1 { lambda })
    }
}

/// The prox of `lambda |v| + i_{v >= 0}` on one element with threshold `t = tau lambda`:
/// `max(Re v - t, 0)`, the one element map that [`NonNegativeL1`]'s prox and its fused gradient
/// step share.
#[inline(always)]
fn shrink_non_negative<T: Scalar>(v: T, t: T::Real) -> T {
    let r = v.re() - t;
    T::from_real(if r > T::Real::zero() {
        r
    } else {
        T::Real::zero()
    })
}

impl<T: Scalar> Prox<T> for NonNegativeL1 {
    /// One scalar map per element, with scalar parameters.
    fn is_elementwise(&self) -> bool {
        true
    }
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        let mut sum = 0.0;
        for v in x {
            let r = v.re().to_f64_lossy();
            if !(v.im().is_zero() && r >= 0.0) {
                return Ok(f64::INFINITY);
            }
            sum += r;
        }
        Ok(self.lambda * sum)
    }
    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let t = tau * T::Real::from_f64_lossy(self.lambda);
        clip_operators::for_each_chunk_mut(out, |out, at| {
            for (o, &v) in out.iter_mut().zip(&x[at..]) {
                *o = shrink_non_negative(v, t);
            }
        });
        Ok(())
    }
    /// One pass: `out[i] = max(Re(z[i] - tau g[i]) - tau lambda, 0)`, without the scratch.
    fn prox_gradient_step_unchecked(
        &self,
        out: &mut [T],
        z: &[T],
        g: &[T],
        tau: T::Real,
        _scratch: &mut [T],
    ) -> PriorResult {
        let t = tau * T::Real::from_f64_lossy(self.lambda);
        let ms = -tau;
        clip_operators::for_each_chunk_mut(out, |out, at| {
            for ((o, &zi), &gi) in out.iter_mut().zip(&z[at..]).zip(&g[at..]) {
                *o = shrink_non_negative(gi.scale_add(ms, zi), t);
            }
        });
        Ok(())
    }
    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], _sigma: T::Real) -> PriorResult {
        let lambda = T::Real::from_f64_lossy(self.lambda);
        for (o, &z) in out.iter_mut().zip(v) {
            let r = z.re();
            let re = if r > lambda { lambda } else { r };
            *o = T::from_real(re) + (z - T::from_real(z.re()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BoxConstraint, L1Norm};

    #[test]
    fn prox_is_the_soft_threshold_then_the_clip() {
        let x = [3.0f64, -0.2, 0.5, -2.0, 0.05];
        let mut a = [0.0; 5];
        NonNegativeL1::new(0.5)
            .unwrap()
            .prox(&mut a, &x, 0.2)
            .unwrap();
        let mut s = [0.0; 5];
        L1Norm::new(0.5).unwrap().prox(&mut s, &x, 0.2).unwrap();
        let mut b = [0.0; 5];
        BoxConstraint::non_negative().prox(&mut b, &s, 1.0).unwrap();
        assert_eq!(a, b);
        assert_eq!(a, [2.9, 0.0, 0.4, 0.0, 0.0]);
    }

    #[test]
    fn moreau_identity_holds() {
        // x = prox_{tau f}(x) + tau prox_{f*/tau}(x / tau).
        let f = NonNegativeL1::new(0.7).unwrap();
        let x = [2.0f64, -1.0, 0.3, 0.0, 5.0];
        let tau = 0.4;
        let mut p = [0.0; 5];
        f.prox(&mut p, &x, tau).unwrap();
        let xs: Vec<f64> = x.iter().map(|v| v / tau).collect();
        let mut q = [0.0; 5];
        f.prox_conjugate(&mut q, &xs, 1.0 / tau).unwrap();
        for i in 0..5 {
            assert!((p[i] + tau * q[i] - x[i]).abs() < 1e-12, "{i}");
        }
        assert_eq!(f.value(&[1.0f64, 2.0]).unwrap(), 0.7 * 3.0);
        assert_eq!(f.value(&[1.0f64, -2.0]).unwrap(), f64::INFINITY);
    }

    /// The fused gradient step gives the bits of the two-pass default (gradient step, then prox)
    /// on a vector long enough to run in parallel chunks.
    #[test]
    fn fused_gradient_step_equals_step_then_prox() {
        use clip_operators::testing::{random_vector, seeded_rng};
        let n = (1 << 17) + 3;
        let z: Vec<f32> = random_vector(n, &mut seeded_rng(3));
        let g: Vec<f32> = random_vector(n, &mut seeded_rng(4));
        let f = NonNegativeL1::new(0.3).unwrap();
        let (mut fused, mut scratch) = (vec![0.0f32; n], vec![0.0f32; n]);
        f.prox_gradient_step(&mut fused, &z, &g, 0.7, &mut scratch)
            .unwrap();
        let mut v = vec![0.0f32; n];
        crate::prox::gradient_step(&mut v, &z, &g, 0.7);
        let mut two_pass = vec![0.0f32; n];
        f.prox(&mut two_pass, &v, 0.7).unwrap();
        assert_eq!(fused, two_pass);
        assert!(fused.iter().any(|&x| x > 0.0) && fused.contains(&0.0));
        let short = vec![0.0f32; 5];
        assert!(f
            .prox_gradient_step(&mut fused, &z, &short, 0.7, &mut scratch)
            .is_err());
    }
}
