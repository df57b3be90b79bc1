use super::finite_difference::difference;
use super::Boundary;
use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// Discrete gradient `∇x = [D_{a_1} x; ..; D_{a_k} x]` over chosen axes (all by default).
///
/// Domain `s`, range `[k, ..s]`, one forward difference per axis with a size-preserving
/// [`Boundary`] (not `Valid`). The adjoint is `∇^T y = sum_a D_a^T y_a = -div y`. On (x, y, t) cubes,
/// pass the spatial axes only for a per-frame TV.
#[derive(Debug, Clone)]
pub struct Gradient {
    domain: Shape,
    range: Shape,
    axes: Vec<usize>,
    boundary: Boundary,
}

impl Gradient {
    /// Gradient over every axis of `shape`.
    pub fn new(shape: impl Into<Shape>, boundary: Boundary) -> Result<Self, OperatorError> {
        let shape = shape.into();
        let axes: Vec<usize> = (0..shape.ndim()).collect();
        Gradient::with_axes(shape, &axes, boundary)
    }
    /// Gradient over the listed axes (distinct, in the order of the output components).
    pub fn with_axes(
        shape: impl Into<Shape>,
        axes: &[usize],
        boundary: Boundary,
    ) -> Result<Self, OperatorError> {
        let domain = shape.into();
        if domain.is_empty() {
            return Err(OperatorError::invalid(
                "shape",
                &domain,
                "a gradient needs at least one sample along every axis",
            ));
        }
        if boundary == Boundary::Valid {
            return Err(OperatorError::invalid(
                "boundary",
                "Valid",
                "a gradient stacks components of the input's shape; use Neumann, Periodic or Dirichlet",
            ));
        }
        if axes.is_empty() {
            return Err(OperatorError::Empty("Gradient (axes)"));
        }
        for (k, &a) in axes.iter().enumerate() {
            if a >= domain.ndim() || axes[..k].contains(&a) {
                return Err(OperatorError::invalid(
                    "axis",
                    a,
                    format!("must be distinct axes of {domain}"),
                ));
            }
        }
        Ok(Gradient {
            range: domain.stacked(axes.len()),
            domain,
            axes: axes.to_vec(),
            boundary,
        })
    }
    /// The differenced axes, one per output component.
    pub fn axes(&self) -> &[usize] {
        &self.axes
    }
    pub(crate) fn forward<T: Scalar>(&self, out: &mut [T], x: &[T]) {
        let n = self.domain.len();
        for (k, &a) in self.axes.iter().enumerate() {
            difference(
                &mut out[k * n..(k + 1) * n],
                x,
                &self.domain,
                a,
                self.boundary,
                false,
                false,
            );
        }
    }
    pub(crate) fn transpose<T: Scalar>(&self, out: &mut [T], y: &[T]) {
        let n = self.domain.len();
        for (k, &a) in self.axes.iter().enumerate() {
            difference(
                out,
                &y[k * n..(k + 1) * n],
                &self.domain,
                a,
                self.boundary,
                true,
                k > 0,
            );
        }
    }
}

impl<T: Scalar> LinearOperator<T> for Gradient {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    /// `2 sqrt(k)` over `k` axes: each axis's difference `x[i+1] - x[i]` has norm at most 2 (any
    /// boundary), and the components stack, so `||D||^2 <= 4 k` (`sqrt 8` in 2-D).
    fn norm_bound(&self) -> Option<f64> {
        Some(2.0 * (self.axes.len() as f64).sqrt())
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        self.forward(out, x);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        self.transpose(out, y);
    }
    fn name(&self) -> String {
        format!("Gradient(axes {:?}, {:?})", self.axes, self.boundary)
    }
}

/// Discrete divergence `div y = -∇^T y`, the negative adjoint of [`Gradient`].
///
/// Domain `[k, ..s]`, range `s`; its adjoint is `-∇`. With Neumann boundaries this is the
/// divergence of Chambolle's TV projection.
#[derive(Debug, Clone)]
pub struct Divergence {
    gradient: Gradient,
}

impl Divergence {
    /// The divergence matching `gradient`.
    pub fn new(gradient: Gradient) -> Self {
        Divergence { gradient }
    }
}

// Divergence maps the gradient's range back to its domain, so the getters swap on purpose.
#[allow(clippy::misnamed_getters)]
impl<T: Scalar> LinearOperator<T> for Divergence {
    fn domain(&self) -> &Shape {
        &self.gradient.range
    }
    fn range(&self) -> &Shape {
        &self.gradient.domain
    }
    /// The gradient's (`||div|| = ||D^T|| = ||D||`).
    fn norm_bound(&self) -> Option<f64> {
        <Gradient as LinearOperator<T>>::norm_bound(&self.gradient)
    }
    fn apply_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        self.gradient.transpose(out, y);
        out.iter_mut().for_each(|v| *v = -*v);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        self.gradient.forward(out, x);
        out.iter_mut().for_each(|v| *v = -*v);
    }
    fn name(&self) -> String {
        format!(
            "Divergence(axes {:?}, {:?})",
            self.gradient.axes, self.gradient.boundary
        )
    }
}
