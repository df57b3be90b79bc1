//! The smooth part of a composite objective: the [`Smooth`] trait and the least-squares data term
//! [`LeastSquares`] `w/2 ||A x - y||^2`.

use std::sync::OnceLock;

use operators::analysis::{opnorm, OpNormParams};
use operators::{LinearOperator, RealScalar, Scalar};

use crate::error::{check_len, check_positive};
use crate::vector::{check_finite, norm_sq};
use crate::SolverError;

/// A convex function with an `L`-Lipschitz gradient, the `f` of FISTA and RED.
pub trait Smooth<T: Scalar>: Send + Sync + std::fmt::Debug {
    /// Length of `x`.
    fn len(&self) -> usize;
    /// Whether `x` is empty.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Scratch length that [`value`](Self::value) and [`value_and_gradient`](Self::value_and_gradient) need.
    fn scratch_len(&self) -> usize;
    /// `f(x)`.
    fn value(&self, x: &[T], scratch: &mut [T]) -> f64;
    /// `grad = nabla f(x)`, returning `f(x)` (which the gradient computes on the way).
    fn value_and_gradient(&self, grad: &mut [T], x: &[T], scratch: &mut [T]) -> f64;
    /// A Lipschitz constant `L` of the gradient (`||nabla f(x) - nabla f(z)|| <= L ||x - z||`).
    fn lipschitz(&self) -> f64;
}

/// `f(x) = w/2 ||A x - y||^2`, `nabla f(x) = w A^H (A x - y)`, `L = w ||A||^2`.
///
/// `||A||` comes from [`opnorm`] (power iteration, a lower bound converging from below), inflated
/// by 1 % so that the step `1/L` stays safe, computed on the first call of
/// [`Smooth::lipschitz`]; pass a known bound with [`with_lipschitz`](Self::with_lipschitz) to
/// skip the estimate.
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
    pub fn new(op: &'a A, y: &'a [T]) -> Result<Self, SolverError> {
        check_len(
            "LeastSquares: measurements vs operator range",
            y.len(),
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
    pub fn with_operator_norm_sq(self, norm_sq: f64) -> Result<Self, SolverError> {
        check_positive("operator norm squared", norm_sq)?;
        let l = self.weight * norm_sq;
        self.with_lipschitz(l)
    }

    /// The same term with an explicit gradient Lipschitz constant `L`.
    ///
    /// # Errors
    /// `lipschitz` not positive and finite.
    pub fn with_lipschitz(mut self, lipschitz: f64) -> Result<Self, SolverError> {
        self.lipschitz = OnceLock::from(check_positive("lipschitz", lipschitz)?);
        Ok(self)
    }

    /// The same term with weight `w` (`L` scales with it).
    ///
    /// # Errors
    /// `weight` not positive and finite.
    pub fn with_weight(mut self, weight: f64) -> Result<Self, SolverError> {
        check_positive("weight", weight)?;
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
        for (v, &b) in r.iter_mut().zip(self.y) {
            *v -= b;
        }
        (r, rest)
    }
}

impl<T: Scalar, A: LinearOperator<T> + ?Sized> Smooth<T> for LeastSquares<'_, T, A> {
    fn len(&self) -> usize {
        self.op.domain().len()
    }
    fn scratch_len(&self) -> usize {
        self.y.len() + self.op.scratch_len()
    }
    fn value(&self, x: &[T], scratch: &mut [T]) -> f64 {
        let (r, _) = self.residual(x, scratch);
        0.5 * self.weight * norm_sq(r)
    }
    fn value_and_gradient(&self, grad: &mut [T], x: &[T], scratch: &mut [T]) -> f64 {
        let (r, rest) = self.residual(x, scratch);
        let f = 0.5 * self.weight * norm_sq(r);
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
            let est = opnorm(self.op, &OpNormParams::default());
            self.weight * 1.01 * est.norm * est.norm
        })
    }
}
