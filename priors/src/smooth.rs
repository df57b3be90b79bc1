//! [`Smooth`]: a convex function with a Lipschitz gradient, the `f` of FISTA and RED.

use clip_operators::{LocalSpace, Scalar, VectorSpace};

/// A convex function with an `L`-Lipschitz gradient.
pub trait Smooth<T: Scalar>: Send + Sync + std::fmt::Debug {
    /// Length of `x`.
    fn len(&self) -> usize;
    /// Whether `x` is empty.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Scratch length that [`value`](Self::value), [`value_and_gradient`](Self::value_and_gradient)
    /// and [`bregman_distance`](Self::bregman_distance) need.
    fn scratch_len(&self) -> usize;
    /// How `x` spreads over processes ([`LocalSpace`] by default; a least-squares term gives its
    /// operator's domain space): the solvers take norms of `x` over it, and the value of `f`
    /// is a sum over the whole vector.
    fn domain_space(&self) -> &dyn VectorSpace {
        &LocalSpace
    }
    /// `f(x)`.
    fn value(&self, x: &[T], scratch: &mut [T]) -> f64;
    /// `grad = nabla f(x)`, returning `f(x)` (which the gradient computes on the way).
    fn value_and_gradient(&self, grad: &mut [T], x: &[T], scratch: &mut [T]) -> f64;
    /// A Lipschitz constant `L` of the gradient (`||nabla f(x) - nabla f(z)|| <= L ||x - z||`).
    fn lipschitz(&self) -> f64;
    /// The Bregman distance `D_f(x, z) = f(x) - f(z) - Re <nabla f(z), x - z>` (`f_z = f(z)` and
    /// `grad_z = nabla f(z)` given): what backtracking compares with `||x - z||^2 / (2 s)`, since
    /// the sufficient-decrease test `f(x) <= f(z) + <nabla f(z), x - z> + ||x - z||^2 / (2 s)` is
    /// `D_f(x, z) <= ||x - z||^2 / (2 s)`.
    ///
    /// The default evaluates `f(x)` and subtracts: near a minimiser `f(x)` and `f(z)` agree to
    /// rounding and the difference is noise of about `eps f(z)` or more. Functions that can
    /// compute it without the cancellation should (a quadratic `w/2 ||A x - y||^2` has
    /// `D_f = w/2 ||A (x - z)||^2` exactly).
    fn bregman_distance(&self, x: &[T], z: &[T], f_z: f64, grad_z: &[T], scratch: &mut [T]) -> f64 {
        let f_x = self.value(x, scratch);
        let lin: f64 = grad_z
            .iter()
            .zip(x.iter().zip(z))
            .map(|(&g, (&a, &b))| {
                let d = (a - b).to_c64();
                let g = g.to_c64();
                g.re * d.re + g.im * d.im
            })
            .sum();
        f_x - f_z - self.domain_space().sum(lin)
    }
}
