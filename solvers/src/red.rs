//! [`red`]: regularisation by denoising (Romano, Elad and Milanfar 2017).

use operators::algebra::Identity;
use operators::analysis::{opnorm, OpNormParams};
use operators::{LinearOperator, RealScalar, Scalar};
use priors::Denoiser;

use crate::cg::{cg, CgParams};
use crate::error::{check_iterations, check_len, check_non_negative, check_positive};
use crate::monitor::{Monitor, SolveSummary, StopReason};
use crate::normal_system::NormalSystem;
use crate::vector::{
    axpy, check_finite, dot_re, finite_norm_or_restore, norm, norm_sq, relative_change,
};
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
    check_finite("red: measurements", y)?;
    check_finite("red: warm start", x)?;
    let step = match params.variant {
        RedVariant::SteepestDescent { step: Some(s) } => check_positive("step", s)?,
        RedVariant::SteepestDescent { step: None } => {
            let l = opnorm(a, &OpNormParams::default()).norm * 1.01;
            1.0 / (l * l + 2.0 * lambda)
        }
        RedVariant::FixedPoint { .. } => 0.0,
    };
    monitor.begin(n)?;
    let identity = Identity::new(a.domain().clone());
    let system = NormalSystem::new(
        Some((a as &dyn LinearOperator<T>, 1.0)),
        vec![&identity],
        lambda,
    )?;

    let mut scratch = vec![T::zero(); a.scratch_len()];
    let mut aty = vec![T::zero(); n];
    a.apply_adjoint(&mut aty, y, &mut scratch);
    let scale = norm(&aty).max(f64::MIN_POSITIVE);
    let mut r = vec![T::zero(); y.len()];
    let mut d = vec![T::zero(); n];
    let mut grad = vec![T::zero(); n];
    let mut rhs = vec![T::zero(); n];
    let mut x_prev = x.to_vec();
    // grad = A^H (A x - y) + lambda (x - d), with d = D(x) given; returns the data term.
    let gradient = |grad: &mut [T], x: &[T], d: &[T], r: &mut [T], scratch: &mut [T]| -> f64 {
        a.apply(r, x, scratch);
        for (ri, &yi) in r.iter_mut().zip(y) {
            *ri -= yi;
        }
        a.apply_adjoint(grad, r, scratch);
        let l = T::Real::from_f64_lossy(lambda);
        for ((g, &xi), &di) in grad.iter_mut().zip(x).zip(d) {
            *g = (xi - di).scale_add(l, *g);
        }
        0.5 * norm_sq(r)
    };
    // The RED energy at x; leaves D(x) in d and the stationarity gradient in grad.
    let energy = |x: &[T], d: &mut [T], grad: &mut [T], r: &mut [T], scratch: &mut [T]| {
        denoiser.denoise(d, x, sigma)?;
        let data = gradient(grad, x, d, r, scratch);
        Ok::<f64, SolverError>(data + 0.5 * lambda * (dot_re(x, x) - dot_re(x, d)))
    };
    let mut rel = f64::NAN;
    let mut stop = StopReason::IterationCap;
    let mut it = 0;
    while it < params.max_iter {
        it += 1;
        x_prev.copy_from_slice(x);
        denoiser.denoise(&mut d, x, sigma)?;
        match params.variant {
            RedVariant::FixedPoint { inner } => {
                rhs.copy_from_slice(&aty);
                axpy(&mut rhs, lambda, &d);
                cg(
                    &system,
                    &rhs,
                    x,
                    None,
                    &inner,
                    &mut Monitor::new().objective_every(0),
                )?;
            }
            RedVariant::SteepestDescent { .. } => {
                gradient(&mut grad, x, &d, &mut r, &mut scratch);
                axpy(x, -step, &grad);
            }
        }
        let x_norm = finite_norm_or_restore(x, &x_prev, it)?;
        rel = relative_change(x, &x_prev, x_norm);
        let objective = || energy(x, &mut d, &mut grad, &mut r, &mut scratch);
        if monitor.observe(it, x, objective, rel, f64::NAN)?.is_break() {
            stop = StopReason::Observer;
            break;
        }
        if params.tol > 0.0 && rel <= params.tol {
            stop = StopReason::Converged;
            break;
        }
    }
    let objective = energy(x, &mut d, &mut grad, &mut r, &mut scratch)?;
    let stationarity = norm(&grad) / scale;
    Ok(RedInfo {
        summary: monitor.finish(it, stop, rel, objective),
        stationarity,
    })
}
