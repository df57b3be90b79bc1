//! The [`Prox`] trait: proximal operators of convex functions.

use std::fmt::Debug;

use clip_operators::{RealScalar, Scalar};
use num_traits::One;

use crate::error::{check_lengths, check_step};
use crate::PriorError;

/// A proper, closed, convex function `f` with its proximal operator
///
/// ```text
/// prox_{tau f}(x) = argmin_z  tau f(z) + 1/2 ||z - x||^2        (tau > 0)
/// ```
///
/// and the proximal operator of its convex conjugate `f*`, tied to it by Moreau's identity
/// `x = prox_{tau f}(x) + tau prox_{f*/tau}(x / tau)`. For complex vectors the norm is the Euclidean
/// norm of the real and imaginary parts together.
pub trait Prox<T: Scalar>: Send + Sync + Debug {
    /// `f(x)`; `f64::INFINITY` outside the domain of an indicator.
    ///
    /// # Errors
    /// When `f` is not defined at `x` (a length that does not fit the prior's shape, complex input
    /// to a prior of real images), or [`PriorError::NoObjective`] for a stand-in without one.
    fn value(&self, x: &[T]) -> Result<f64, PriorError>;

    /// `out = prox_{tau f}(x)`.
    ///
    /// # Errors
    /// `tau` not positive and finite, or mismatched lengths.
    fn prox(&self, out: &mut [T], x: &[T], tau: T::Real) -> Result<(), PriorError>;

    /// `out = prox_{tau f}(z - tau g)`: the proximal gradient step of FISTA and ISTA, by default
    /// as `scratch = z - tau g` (`scratch` the length of `z`) then [`prox`](Self::prox). Priors
    /// whose prox acts element by element override it with one pass over memory (reading `z` and
    /// `g`, writing `out`), the same values to the last bit.
    ///
    /// # Errors
    /// `tau` not positive and finite, or mismatched lengths.
    fn prox_gradient_step(
        &self,
        out: &mut [T],
        z: &[T],
        g: &[T],
        tau: T::Real,
        scratch: &mut [T],
    ) -> Result<(), PriorError> {
        check_lengths("prox_gradient_step: z vs g", z.len(), g.len(), None)?;
        check_lengths(
            "prox_gradient_step: z vs scratch",
            z.len(),
            scratch.len(),
            None,
        )?;
        gradient_step(scratch, z, g, tau);
        self.prox(out, scratch, tau)
    }

    /// Whether the prox acts on every element by one and the same scalar map,
    /// `prox_{tau f}(x)_i = p_tau(x_i)` (an L1 norm, non-negativity, a box, a squared norm), so
    /// that the prox of any sub-slice is that sub-slice of the prox. A solver may then run
    /// [`prox`](Self::prox) and [`prox_gradient_step`](Self::prox_gradient_step) block by block,
    /// fused with its own element-wise passes while a block is in cache. `false` by default: TV,
    /// wavelets, group norms and priors holding per-element data (an offset `b`) are not.
    fn is_elementwise(&self) -> bool {
        false
    }

    /// `out = prox_{sigma f*}(v)`, by default from Moreau's identity
    /// `prox_{sigma f*}(v) = v - sigma prox_{f/sigma}(v / sigma)` (allocates one vector; the
    /// built-in priors override it with closed forms).
    ///
    /// # Errors
    /// `sigma` not positive and finite, or mismatched lengths.
    fn prox_conjugate(&self, out: &mut [T], v: &[T], sigma: T::Real) -> Result<(), PriorError> {
        check_step("sigma", sigma.to_f64_lossy())?;
        check_lengths("prox_conjugate", out.len(), v.len(), None)?;
        let inv = T::Real::one() / sigma;
        let scaled: Vec<T> = v.iter().map(|&z| z.scale(inv)).collect();
        self.prox(out, &scaled, inv)?;
        for (o, &z) in out.iter_mut().zip(v) {
            *o = z - o.scale(sigma);
        }
        Ok(())
    }
}

macro_rules! forward_prox {
    ($($ptr:ty),*) => {$(
        impl<T: Scalar, P: Prox<T> + ?Sized> Prox<T> for $ptr {
            fn value(&self, x: &[T]) -> Result<f64, PriorError> {
                (**self).value(x)
            }
            fn prox(&self, out: &mut [T], x: &[T], tau: T::Real) -> Result<(), PriorError> {
                (**self).prox(out, x, tau)
            }
            fn prox_conjugate(&self, out: &mut [T], v: &[T], sigma: T::Real) -> Result<(), PriorError> {
                (**self).prox_conjugate(out, v, sigma)
            }
            fn prox_gradient_step(
                &self,
                out: &mut [T],
                z: &[T],
                g: &[T],
                tau: T::Real,
                scratch: &mut [T],
            ) -> Result<(), PriorError> {
                (**self).prox_gradient_step(out, z, g, tau, scratch)
            }
            fn is_elementwise(&self) -> bool {
                (**self).is_elementwise()
            }
        }
    )*};
}

forward_prox!(&P, Box<P>, std::sync::Arc<P>);

/// `v = z - tau g`, computed as `g * (-tau) + z` in parallel chunks: the one definition of the
/// gradient step that [`Prox::prox_gradient_step`] and its fused overrides share, so that both
/// give the same bits.
pub(crate) fn gradient_step<T: Scalar>(v: &mut [T], z: &[T], g: &[T], tau: T::Real) {
    let ms = -tau;
    clip_operators::for_each_chunk_mut(v, |v, at| {
        for ((vi, &zi), &gi) in v.iter_mut().zip(&z[at..]).zip(&g[at..]) {
            *vi = gi.scale_add(ms, zi);
        }
    });
}
