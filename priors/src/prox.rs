//! The [`Prox`] trait: proximal operators of convex functions.

use std::fmt::Debug;

use clip_operators::{LengthError, RealScalar, Scalar};
use num_traits::One;

use crate::error::check_step;
use crate::PriorResult;

/// A proper, closed, convex function `f` with its proximal operator
///
/// ```text
/// prox_{tau f}(x) = argmin_z  tau f(z) + 1/2 ||z - x||^2        (tau > 0)
/// ```
///
/// and the proximal operator of its convex conjugate `f*`, tied to it by Moreau's identity
/// `x = prox_{tau f}(x) + tau prox_{f*/tau}(x / tau)`. For complex vectors the norm is the Euclidean
/// norm of the real and imaginary parts together.
///
/// # Implementing a prior
/// As with `LinearOperator`, the public methods ([`value`](Self::value), [`prox`](Self::prox),
/// [`prox_gradient_step`](Self::prox_gradient_step), [`prox_conjugate`](Self::prox_conjugate))
/// are provided: they refuse a step that is not positive and finite and slices whose lengths
/// differ from each other or from [`input_len`](Self::input_len), then call the kernels. An
/// implementor writes [`value_unchecked`](Self::value_unchecked) and
/// [`prox_unchecked`](Self::prox_unchecked) (and [`input_len`](Self::input_len) when the prior has
/// a shape), and may override the conjugate and gradient-step kernels with closed forms or fused
/// passes. The kernels may assume those checks; they still refuse what only they can see (complex
/// data for a prior of real images). The provided methods are not meant to be overridden;
/// `clip_priors::testing::check_prox` verifies that a bad step and a wrong length are refused.
pub trait Prox<T: Scalar>: Send + Sync + Debug {
    /// The length of the vectors `f` is defined on when the prior has a shape (an image for TV
    /// and wavelets, the data `y` of a data term); `None`, the default, when any length will do.
    fn input_len(&self) -> Option<usize> {
        None
    }

    /// A short name for messages: the type's name without module paths by default.
    fn name(&self) -> String {
        clip_operators::short_type_name(std::any::type_name::<Self>())
    }

    /// `f(x)`; `f64::INFINITY` outside the domain of an indicator.
    ///
    /// # Errors
    /// A length that does not fit [`input_len`](Self::input_len), or what the kernel refuses
    /// (complex input to a prior of real images; [`PriorError::NoObjective`](crate::PriorError::NoObjective) for a stand-in
    /// without one).
    fn value(&self, x: &[T]) -> PriorResult<f64> {
        check_vector_lengths(self, "value", &[x.len()])?;
        self.value_unchecked(x)
    }

    /// `out = prox_{tau f}(x)`.
    ///
    /// # Errors
    /// `tau` not positive and finite, mismatched lengths, or what the kernel refuses.
    fn prox(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        check_step("tau", tau.to_f64_lossy())?;
        check_vector_lengths(self, "prox", &[x.len(), out.len()])?;
        self.prox_unchecked(out, x, tau)
    }

    /// `out = prox_{tau f}(z - tau g)`: the proximal gradient step of FISTA and ISTA (`scratch`
    /// the length of `z`; see [`prox_gradient_step_unchecked`](Self::prox_gradient_step_unchecked)).
    ///
    /// # Errors
    /// `tau` not positive and finite, mismatched lengths, or what the kernel refuses.
    fn prox_gradient_step(
        &self,
        out: &mut [T],
        z: &[T],
        g: &[T],
        tau: T::Real,
        scratch: &mut [T],
    ) -> PriorResult {
        check_step("tau", tau.to_f64_lossy())?;
        check_vector_lengths(
            self,
            "prox_gradient_step",
            &[z.len(), out.len(), g.len(), scratch.len()],
        )?;
        self.prox_gradient_step_unchecked(out, z, g, tau, scratch)
    }

    /// `out = prox_{sigma f*}(v)`.
    ///
    /// # Errors
    /// `sigma` not positive and finite, mismatched lengths, or what the kernel refuses.
    fn prox_conjugate(&self, out: &mut [T], v: &[T], sigma: T::Real) -> PriorResult {
        check_step("sigma", sigma.to_f64_lossy())?;
        check_vector_lengths(self, "prox_conjugate", &[v.len(), out.len()])?;
        self.prox_conjugate_unchecked(out, v, sigma)
    }

    /// The kernel of [`value`](Self::value): `x` has the prior's length.
    ///
    /// # Errors
    /// What only the kernel can see (complex input to a prior of real images, no objective).
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64>;

    /// The kernel of [`prox`](Self::prox): `tau` positive and finite, `out` and `x` of the
    /// prior's length.
    ///
    /// # Errors
    /// What only the kernel can see (complex input to a prior of real images).
    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult;

    /// The kernel of [`prox_gradient_step`](Self::prox_gradient_step), by default
    /// `scratch = z - tau g` then [`prox_unchecked`](Self::prox_unchecked). Priors whose prox acts
    /// element by element override it with one pass over memory (reading `z` and `g`, writing
    /// `out`), the same values to the last bit.
    ///
    /// # Errors
    /// As [`prox_unchecked`](Self::prox_unchecked).
    fn prox_gradient_step_unchecked(
        &self,
        out: &mut [T],
        z: &[T],
        g: &[T],
        tau: T::Real,
        scratch: &mut [T],
    ) -> PriorResult {
        gradient_step(scratch, z, g, tau);
        self.prox_unchecked(out, scratch, tau)
    }

    /// The kernel of [`prox_conjugate`](Self::prox_conjugate), by default from Moreau's identity
    /// `prox_{sigma f*}(v) = v - sigma prox_{f/sigma}(v / sigma)` (allocates one vector; the
    /// built-in priors override it with closed forms).
    ///
    /// # Errors
    /// `1 / sigma` not finite (a subnormal `sigma`), or what the prox kernel refuses.
    fn prox_conjugate_unchecked(&self, out: &mut [T], v: &[T], sigma: T::Real) -> PriorResult {
        let inv = T::Real::one() / sigma;
        check_step("1 / sigma", inv.to_f64_lossy())?;
        let scaled: Vec<T> = v.iter().map(|&z| z.scale(inv)).collect();
        self.prox_unchecked(out, &scaled, inv)?;
        for (o, &z) in out.iter_mut().zip(v) {
            *o = z - o.scale(sigma);
        }
        Ok(())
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
}

/// `Ok` when every length of `lengths` equals `prior`'s [`Prox::input_len`] (or, for a prior of
/// any length, the first): the one length check of the provided methods. Allocates only for the
/// error.
fn check_vector_lengths<T: Scalar, P: Prox<T> + ?Sized>(
    prior: &P,
    method: &'static str,
    lengths: &[usize],
) -> PriorResult {
    let expected = prior
        .input_len()
        .unwrap_or_else(|| lengths.first().copied().unwrap_or(0));
    match lengths.iter().find(|&&l| l != expected) {
        Some(&got) => {
            Err(LengthError::new(format!("{}::{method}", prior.name()), got, expected).into())
        }
        None => Ok(()),
    }
}

macro_rules! forward_prox {
    ($($ptr:ty),*) => {$(
        impl<T: Scalar, P: Prox<T> + ?Sized> Prox<T> for $ptr {
            fn input_len(&self) -> Option<usize> {
                (**self).input_len()
            }
            fn name(&self) -> String {
                (**self).name()
            }
            fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
                (**self).value_unchecked(x)
            }
            fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
                (**self).prox_unchecked(out, x, tau)
            }
            fn prox_conjugate_unchecked(
                &self,
                out: &mut [T],
                v: &[T],
                sigma: T::Real,
            ) -> PriorResult {
                (**self).prox_conjugate_unchecked(out, v, sigma)
            }
            fn prox_gradient_step_unchecked(
                &self,
                out: &mut [T],
                z: &[T],
                g: &[T],
                tau: T::Real,
                scratch: &mut [T],
            ) -> PriorResult {
                (**self).prox_gradient_step_unchecked(out, z, g, tau, scratch)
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
