//! [`red`]: regularisation by denoising (Romano, Elad and Milanfar 2017).

use clip_operators::algebra::Identity;
use clip_operators::analysis::{step_norm, OpNormParams};
use clip_operators::{axpy, real_inner_f64, LinearOperator, RealScalar, Scalar, VectorSpace};
use clip_priors::Denoiser;

use crate::cg::{cg_in, CgParams, CgWorkspace};
use crate::driver::{run, Iteration, Progress};
use crate::error::{check_iterations, check_len, check_non_negative, check_positive};
use crate::monitor::{Monitor, SolveSummary};
use crate::normal_system::NormalSystem;
use crate::vector::{check_finite, relative_change};
use crate::SolverError;

/// The RED iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RedVariant {
    /// Fixed point: `(A^H A + lambda I) x_{k+1} = A^H y + lambda D(x_k)`, solved by warm-started CG
    /// with these settings. Usually the fastest per denoiser call.
    FixedPoint {
        /// The inner CG.
        inner: CgParams,
    },
    /// Steepest descent: `x_{k+1} = x_k - mu (A^H (A x_k - y) + lambda (x_k - D(x_k)))`, with
    /// `mu = 1 / (||A||^2 + 2 lambda)` when `step` is `None`.
    SteepestDescent {
        /// The step `mu`.
        step: Option<f64>,
    },
}

/// Settings of [`red`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RedParams {
    /// Regularisation weight `lambda > 0`.
    pub lambda: f64,
    /// The denoiser's noise level `sigma` (data units).
    pub sigma: f64,
    /// Fixed point or steepest descent.
    pub variant: RedVariant,
    /// Stop when `||x_k - x_{k-1}|| <= tol ||x_k||` (0: never).
    pub tol: f64,
    /// Iteration cap (one denoiser call each).
    pub max_iter: usize,
}

impl Default for RedParams {
    /// `lambda = 0.1`, `sigma = 0.05`, fixed point with 10 inner CG steps, `tol = 1e-4`, 50
    /// iterations.
    fn default() -> Self {
        RedParams {
            lambda: 0.1,
            sigma: 0.05,
            variant: RedVariant::FixedPoint {
                inner: CgParams {
                    tol: 1e-6,
                    max_iter: 10,
                },
            },
            tol: 1e-4,
            max_iter: 50,
        }
    }
}

/// What [`red`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct RedInfo {
    /// Iterations, stop reason, history; the objective is the RED energy
    /// `1/2 ||A x - y||^2 + lambda/2 <x, x - D(x)>` (one extra denoiser call per evaluation).
    pub summary: SolveSummary,
    /// `||A^H (A x - y) + lambda (x - D(x))|| / ||A^H y||` at the returned `x`: the RED
    /// stationarity condition (zero at a fixed point).
    pub stationarity: f64,
}

/// Solves the RED problem `min_x 1/2 ||A x - y||^2 + lambda/2 <x, x - D_sigma(x)>` whose
/// stationary points satisfy `A^H (A x - y) + lambda (x - D_sigma(x)) = 0` (the gradient rule
/// holds for denoisers with a symmetric Jacobian that are locally homogeneous; for others, such as
/// BM3D, the same fixed-point equation defines the solution). `x` holds the warm start on entry.
/// The fixed-point variant's inner CG runs in a workspace sized once.
///
/// # Errors
/// Mismatched lengths, bad settings, non-finite data, a denoiser error, a failing inner CG, or a
/// non-finite iterate (`x` then holds the last finite one).
pub fn red<T, A>(
    a: &A,
    y: &[T],
    denoiser: &dyn Denoiser<T>,
    x: &mut [T],
    params: &RedParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<RedInfo, SolverError>
where
    T: Scalar,
    A: LinearOperator<T>,
{
    let n = a.domain().len();
    check_len("red: solution vs operator domain", x.len(), n)?;
    check_len(
        "red: measurements vs operator range",
        y.len(),
        a.range().len(),
    )?;
    let lambda = check_positive("lambda", params.lambda)?;
    let sigma = T::Real::from_f64_lossy(check_positive("sigma", params.sigma)?);
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    check_finite(a.range_space(), "red: measurements", y)?;
    check_finite(a.domain_space(), "red: warm start", x)?;
    let step = match params.variant {
        RedVariant::SteepestDescent { step: Some(s) } => check_positive("step", s)?,
        RedVariant::SteepestDescent { step: None } => {
            let l = step_norm(a, &OpNormParams::default());
            1.0 / (l * l + 2.0 * lambda)
        }
        RedVariant::FixedPoint { .. } => 0.0,
    };
    let identity = Identity::new(a.domain().clone());
    let system = NormalSystem::new(
        Some((a as &dyn LinearOperator<T>, 1.0)),
        vec![&identity],
        lambda,
    )?;
    let mut scratch = vec![T::zero(); a.scratch_len()];
    let mut aty = vec![T::zero(); n];
    a.apply_adjoint(&mut aty, y, &mut scratch);
    let scale = a.domain_space().norm(&aty).max(f64::MIN_POSITIVE);
    let inner = match params.variant {
        RedVariant::FixedPoint { .. } => Some(CgWorkspace::for_system(&system, None)),
        RedVariant::SteepestDescent { .. } => None,
    };
    let mut state = RedIteration {
        a,
        y,
        denoiser,
        system: &system,
        lambda,
        sigma,
        step,
        variant: params.variant,
        tol: params.tol,
        inner,
        scratch,
        aty,
        r: vec![T::zero(); y.len()],
        d: vec![T::zero(); n],
        grad: vec![T::zero(); n],
        rhs: vec![T::zero(); n],
    };
    let mut x_prev = vec![T::zero(); n];
    let summary = run(&mut state, x, &mut x_prev, params.max_iter, monitor)?;
    // The final objective evaluation left the stationarity gradient at the returned x in grad.
    let stationarity = a.domain_space().norm(&state.grad) / scale;
    Ok(RedInfo {
        summary,
        stationarity,
    })
}

/// RED's state between iterations.
struct RedIteration<'a, T: Scalar, A> {
    a: &'a A,
    y: &'a [T],
    denoiser: &'a dyn Denoiser<T>,
    system: &'a NormalSystem<'a, T>,
    lambda: f64,
    sigma: T::Real,
    step: f64,
    variant: RedVariant,
    tol: f64,
    /// The fixed point's inner CG workspace.
    inner: Option<CgWorkspace<T>>,
    scratch: Vec<T>,
    /// `A^H y`.
    aty: Vec<T>,
    r: Vec<T>,
    /// `D(x)`.
    d: Vec<T>,
    grad: Vec<T>,
    rhs: Vec<T>,
}

impl<T: Scalar, A: LinearOperator<T>> RedIteration<'_, T, A> {
    /// `grad = A^H (A x - y) + lambda (x - d)` with `d = D(x)` given; returns the data term.
    fn gradient(&mut self, x: &[T]) -> f64 {
        self.a.apply(&mut self.r, x, &mut self.scratch);
        for (ri, &yi) in self.r.iter_mut().zip(self.y) {
            *ri -= yi;
        }
        self.a
            .apply_adjoint(&mut self.grad, &self.r, &mut self.scratch);
        let l = T::Real::from_f64_lossy(self.lambda);
        for ((g, &xi), &di) in self.grad.iter_mut().zip(x).zip(&self.d) {
            *g = (xi - di).scale_add(l, *g);
        }
        0.5 * self.a.range_space().norm_sq(&self.r)
    }
}

impl<T: Scalar, A: LinearOperator<T>> Iteration<T> for RedIteration<'_, T, A> {
    fn space(&self) -> &dyn VectorSpace {
        self.a.domain_space()
    }

    fn step(&mut self, _k: usize, x: &mut [T], x_prev: &[T]) -> Result<Progress, SolverError> {
        self.denoiser.denoise(&mut self.d, x, self.sigma)?;
        match self.variant {
            RedVariant::FixedPoint { inner } => {
                self.rhs.copy_from_slice(&self.aty);
                axpy(&mut self.rhs, self.lambda, &self.d);
                let workspace = self.inner.as_mut().ok_or_else(|| {
                    SolverError::invalid("variant", "FixedPoint", "no inner workspace")
                })?;
                cg_in(
                    self.system,
                    &self.rhs,
                    x,
                    None,
                    &inner,
                    &mut Monitor::silent(),
                    workspace,
                )?;
            }
            RedVariant::SteepestDescent { .. } => {
                self.gradient(x);
                axpy(x, -self.step, &self.grad);
            }
        }
        let space = self.a.domain_space();
        let x_norm = space.norm(x);
        let rel = relative_change(space, x, x_prev, x_norm);
        Ok(Progress::primal(rel, self.tol, Some(x_norm)))
    }

    /// The RED energy at `x`; leaves `D(x)` in `d` and the stationarity gradient in `grad`.
    fn objective(&mut self, x: &[T]) -> Result<f64, SolverError> {
        self.denoiser.denoise(&mut self.d, x, self.sigma)?;
        let data = self.gradient(x);
        let (xx, xd) = (real_inner_f64(x, x), real_inner_f64(x, &self.d));
        let (xx, xd) = self.a.domain_space().sum2(xx, xd);
        Ok(data + 0.5 * self.lambda * (xx - xd))
    }
}
