//! [`cgls`]: conjugate gradients on the normal equations for (damped) least squares.

use clip_operators::{axpy, LinearOperator, RealScalar, Scalar, VectorSpace};

use crate::driver::{run, Iteration, Progress};
use crate::error::{check_iterations, check_len, check_non_negative};
use crate::monitor::{Monitor, SolveSummary};
use crate::vector::check_finite;
use crate::SolverError;

/// Settings of [`cgls`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CglsParams {
    /// Tikhonov damping `lambda >= 0` in `||A x - y||^2 + lambda ||x||^2`.
    pub damping: f64,
    /// Stop when `||A^H (y - A x) - lambda x|| <= tol ||A^H y||` (the normal-equation residual).
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for CglsParams {
    /// No damping, `tol = 1e-8`, at most 500 iterations.
    fn default() -> Self {
        CglsParams {
            damping: 0.0,
            tol: 1e-8,
            max_iter: 500,
        }
    }
}

/// What [`cgls`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct CglsInfo {
    /// Iterations, stop reason, history; the objective is `1/2 ||A x - y||^2 + lambda/2 ||x||^2`.
    pub summary: SolveSummary,
    /// `||y - A x||` at the returned `x`.
    pub residual_norm: f64,
}

/// Minimises `||A x - y||^2 + lambda ||x||^2` by CGLS (CG on `(A^H A + lambda I) x = A^H y`
/// without forming `A^H A`, so the conditioning is that of the normal equations but every step
/// costs one `A` and one `A^H`), starting from the `x` passed in.
///
/// ```text
/// r = y - A x,  s = A^H r - lambda x,  p = s,  gamma = ||s||^2
/// q = A p,  alpha = gamma / (||q||^2 + lambda ||p||^2),  x += alpha p,  r -= alpha q
/// s = A^H r - lambda x,  p = s + (||s||^2 / gamma) p
/// ```
///
/// # Errors
/// Mismatched lengths, non-finite data, bad settings, or a non-finite iterate (then `x` holds the
/// last finite one).
pub fn cgls<T, A>(
    a: &A,
    y: &[T],
    x: &mut [T],
    params: &CglsParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<CglsInfo, SolverError>
where
    T: Scalar,
    A: LinearOperator<T> + ?Sized,
{
    let n = a.domain().len();
    let m = a.range().len();
    check_len("cgls: measurements vs operator range", y.len(), m)?;
    check_len("cgls: solution vs operator domain", x.len(), n)?;
    let lambda = check_non_negative("damping", params.damping)?;
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    check_finite(a.range_space(), "cgls: measurements", y)?;
    check_finite(a.domain_space(), "cgls: warm start", x)?;
    let mut state = CglsIteration {
        a,
        y,
        lambda,
        tol: params.tol,
        r: vec![T::zero(); m],
        s: vec![T::zero(); n],
        p: vec![T::zero(); n],
        q: vec![T::zero(); m],
        scratch: vec![T::zero(); a.scratch_len()],
        denom: 1.0,
        gamma: 0.0,
        beta: None,
    };
    let mut x_prev = vec![T::zero(); n];
    let summary = run(&mut state, x, &mut x_prev, params.max_iter, monitor)?;
    Ok(CglsInfo {
        summary,
        residual_norm: a.range_space().norm(&state.r),
    })
}

/// CGLS's state between iterations.
struct CglsIteration<'a, T: Scalar, A: ?Sized> {
    a: &'a A,
    y: &'a [T],
    lambda: f64,
    tol: f64,
    r: Vec<T>,
    s: Vec<T>,
    p: Vec<T>,
    q: Vec<T>,
    scratch: Vec<T>,
    /// `||A^H y||` (1 when it is zero).
    denom: f64,
    gamma: f64,
    /// `||s_new||^2 / ||s_old||^2` for the direction update that opens the next step.
    beta: Option<f64>,
}

impl<T: Scalar, A: LinearOperator<T> + ?Sized> CglsIteration<'_, T, A> {
    /// `s = A^H r - lambda x`.
    fn normal_residual(&mut self, x: &[T]) {
        self.a
            .apply_adjoint(&mut self.s, &self.r, &mut self.scratch);
        if self.lambda > 0.0 {
            axpy(&mut self.s, -self.lambda, x);
        }
    }
}

impl<T: Scalar, A: LinearOperator<T> + ?Sized> Iteration<T> for CglsIteration<'_, T, A> {
    fn space(&self) -> &dyn VectorSpace {
        self.a.domain_space()
    }

    fn start(&mut self, x: &mut [T]) -> Result<Progress, SolverError> {
        let domain = self.a.domain_space();
        self.a.apply(&mut self.r, x, &mut self.scratch);
        for (ri, &yi) in self.r.iter_mut().zip(self.y) {
            *ri = yi - *ri;
        }
        // A^H y, held in p until the first direction is set.
        self.a.apply_adjoint(&mut self.p, self.y, &mut self.scratch);
        let scale = domain.norm(&self.p);
        self.normal_residual(x);
        self.gamma = domain.norm_sq(&self.s);
        if scale == 0.0 && self.lambda == 0.0 && self.gamma == 0.0 {
            return Ok(Progress::done(0.0));
        }
        self.denom = if scale > 0.0 { scale } else { 1.0 };
        let rel = self.gamma.sqrt() / self.denom;
        if rel <= self.tol {
            return Ok(Progress::done(rel));
        }
        self.p.copy_from_slice(&self.s);
        Ok(Progress::running())
    }

    fn step(&mut self, k: usize, x: &mut [T], _x_prev: &[T]) -> Result<Progress, SolverError> {
        let (domain, range) = (self.a.domain_space(), self.a.range_space());
        if let Some(beta) = self.beta.take() {
            let beta = T::Real::from_f64_lossy(beta);
            for (pi, &si) in self.p.iter_mut().zip(&self.s) {
                *pi = pi.scale_add(beta, si);
            }
        }
        self.a.apply(&mut self.q, &self.p, &mut self.scratch);
        let delta = if self.lambda > 0.0 {
            range.norm_sq(&self.q) + self.lambda * domain.norm_sq(&self.p)
        } else {
            range.norm_sq(&self.q)
        };
        if delta == 0.0 {
            return Ok(Progress::done(self.gamma.sqrt() / self.denom));
        }
        let alpha = self.gamma / delta;
        if !alpha.is_finite() {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "step alpha",
                value: alpha,
            });
        }
        axpy(x, alpha, &self.p);
        axpy(&mut self.r, -alpha, &self.q);
        self.normal_residual(x);
        let gamma_new = domain.norm_sq(&self.s);
        if !gamma_new.is_finite() {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "normal-equation residual",
                value: gamma_new,
            });
        }
        let rel = gamma_new.sqrt() / self.denom;
        self.beta = Some(gamma_new / self.gamma);
        self.gamma = gamma_new;
        Ok(Progress {
            primal_residual: rel,
            dual_residual: f64::NAN,
            converged: rel <= self.tol,
            x_norm: None,
        })
    }

    fn objective(&mut self, x: &[T]) -> Result<f64, SolverError> {
        let data = 0.5 * self.a.range_space().norm_sq(&self.r);
        Ok(data + 0.5 * self.lambda * self.a.domain_space().norm_sq(x))
    }
}
