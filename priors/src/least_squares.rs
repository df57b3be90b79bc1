//! [`LeastSquares`]: the smooth data term `w/2 ||A x - y||^2`.

use std::sync::OnceLock;

use clip_operators::analysis::{step_norm, OpNormParams};
use clip_operators::{
    for_each_chunk_mut, LinearOperator, ParameterError, RealScalar, Scalar, VectorSpace,
};

use crate::error::check_finite;
use crate::{PriorError, Smooth};

/// `f(x) = w/2 ||A x - y||^2`, `nabla f(x) = w A^H (A x - y)`, `L = w ||A||^2`.
///
/// `||A||` comes from [`step_norm`]: `A`'s own norm bound when it knows one, else the power
/// iteration (a lower bound converging from below) inflated by 1 % so that the step `1/L` stays
/// safe; computed on the first call of
/// [`Smooth::lipschitz`]; pass a known bound with [`with_lipschitz`](Self::with_lipschitz) to
/// skip the estimate. Its Bregman distance is computed as `w/2 ||A (x - z)||^2`, without the
/// cancellation of `f(x) - f(z)`.
#[derive(Debug)]
pub struct LeastSquares<'a, T: Scalar, A: LinearOperator<T> + ?Sized> {
    op: &'a A,
    y: &'a [T],
    weight: f64,
    /// `L`, estimated on first use unless given.
    lipschitz: OnceLock<f64>,
}

impl<'a, T: Scalar, A: LinearOperator<T> + ?Sized> LeastSquares<'a, T, A> {
    /// `1/2 ||A x - y||^2`, with `L` estimated by power iteration.
    ///
    /// # Errors
    /// `y` not the length of `A`'s range, or non-finite.
    pub fn new(op: &'a A, y: &'a [T]) -> Result<Self, PriorError> {
        clip_operators::LengthError::check(
            "LeastSquares: measurements vs operator range",
            &[y.len()],
            op.range().len(),
        )?;
        check_finite("measurements", y)?;
        Ok(LeastSquares {
            op,
            y,
            weight: 1.0,
            lipschitz: OnceLock::new(),
        })
    }

    /// The same term with a known `||A||^2` (skips the power iteration; `L = w ||A||^2`).
    ///
    /// # Errors
    /// `norm_sq` not positive and finite.
    pub fn with_operator_norm_sq(self, norm_sq: f64) -> Result<Self, PriorError> {
        ParameterError::positive("operator norm squared", norm_sq)?;
        let l = self.weight * norm_sq;
        self.with_lipschitz(l)
    }

    /// The same term with an explicit gradient Lipschitz constant `L`.
    ///
    /// # Errors
    /// `lipschitz` not positive and finite.
    pub fn with_lipschitz(mut self, lipschitz: f64) -> Result<Self, PriorError> {
        self.lipschitz = OnceLock::from(ParameterError::positive("lipschitz", lipschitz)?);
        Ok(self)
    }

    /// The same term with weight `w` (`L` scales with it).
    ///
    /// # Errors
    /// `weight` not positive and finite.
    pub fn with_weight(mut self, weight: f64) -> Result<Self, PriorError> {
        ParameterError::positive("weight", weight)?;
        if let Some(l) = self.lipschitz.get().copied() {
            self.lipschitz = OnceLock::from(l * weight / self.weight);
        }
        self.weight = weight;
        Ok(self)
    }

    /// The operator `A`.
    pub fn operator(&self) -> &A {
        self.op
    }

    /// The measurements `y`.
    pub fn measurements(&self) -> &[T] {
        self.y
    }

    /// Residual `r = A x - y` into the front of `scratch`, then the operator's own scratch.
    fn residual<'s>(&self, x: &[T], scratch: &'s mut [T]) -> (&'s mut [T], &'s mut [T]) {
        let (r, rest) = scratch.split_at_mut(self.y.len());
        self.op.apply(r, x, &mut rest[..self.op.scratch_len()]);
        let y = self.y;
        for_each_chunk_mut(r, |r, at| {
            for (v, &b) in r.iter_mut().zip(&y[at..]) {
                *v -= b;
            }
        });
        (r, rest)
    }
}

impl<T: Scalar, A: LinearOperator<T> + ?Sized> Smooth<T> for LeastSquares<'_, T, A> {
    fn len(&self) -> usize {
        self.op.domain().len()
    }
    fn domain_space(&self) -> &dyn VectorSpace {
        self.op.domain_space()
    }
    fn scratch_len(&self) -> usize {
        // A x - y (or A d), then d = x - z, then the operator's scratch.
        self.y.len() + self.op.domain().len() + self.op.scratch_len()
    }
    fn value(&self, x: &[T], scratch: &mut [T]) -> f64 {
        let (r, _) = self.residual(x, scratch);
        0.5 * self.weight * self.op.range_space().norm_sq(r)
    }
    fn value_and_gradient(&self, grad: &mut [T], x: &[T], scratch: &mut [T]) -> f64 {
        let (r, rest) = self.residual(x, scratch);
        let f = 0.5 * self.weight * self.op.range_space().norm_sq(r);
        self.op
            .apply_adjoint(grad, r, &mut rest[..self.op.scratch_len()]);
        if self.weight != 1.0 {
            let w = T::Real::from_f64_lossy(self.weight);
            for g in grad.iter_mut() {
                *g = g.scale(w);
            }
        }
        f
    }
    fn lipschitz(&self) -> f64 {
        *self.lipschitz.get_or_init(|| {
            let norm = step_norm(self.op, &OpNormParams::default());
            self.weight * norm * norm
        })
    }
    /// `w/2 ||A (x - z)||^2`: the exact Bregman distance of a quadratic, with no cancellation.
    fn bregman_distance(
        &self,
        x: &[T],
        z: &[T],
        _f_z: f64,
        _grad_z: &[T],
        scratch: &mut [T],
    ) -> f64 {
        let (ad, rest) = scratch.split_at_mut(self.y.len());
        let (d, rest) = rest.split_at_mut(x.len());
        for ((di, &a), &b) in d.iter_mut().zip(x).zip(z) {
            *di = a - b;
        }
        self.op.apply(ad, d, &mut rest[..self.op.scratch_len()]);
        0.5 * self.weight * self.op.range_space().norm_sq(ad)
    }
}
