//! [`fista`]: accelerated proximal gradient for `min_x f(x) + h(x)`.

use operators::{RealScalar, Scalar};
use priors::Prox;

use crate::error::{check_iterations, check_len, check_non_negative, check_positive};
use crate::least_squares::Smooth;
use crate::monitor::{Monitor, SolveSummary, StopReason};
use crate::vector::{
    check_finite, extrapolate, finite_norm_or_restore, re_conj_mul, relative_change,
};
use crate::SolverError;

/// Momentum restart of [`fista`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Restart {
    /// Plain FISTA (Beck and Teboulle 2009), as PyLops and PyProximal run it.
    Never,
    /// O'Donoghue and Candes' (2015) gradient scheme: reset the momentum when
    /// `<z_k - x_{k+1}, x_{k+1} - x_k> > 0` (the step goes against the momentum).
    Gradient,
}

/// Settings of [`fista`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FistaParams {
    /// The step `s`; `None` uses `1 / L` from [`Smooth::lipschitz`].
    pub step: Option<f64>,
    /// Backtracking (Beck-Teboulle): halve the step until
    /// `f(x+) <= f(z) + <grad f(z), x+ - z> + ||x+ - z||^2 / (2 s)`. Costs one more `f` per trial.
    pub backtracking: bool,
    /// Momentum restart.
    pub restart: Restart,
    /// Stop when `||x_k - x_{k-1}|| <= tol ||x_k||` (0: run every iteration).
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for FistaParams {
    /// Step `1/L`, no backtracking, gradient restart, `tol = 1e-5`, at most 200 iterations.
    fn default() -> Self {
        FistaParams {
            step: None,
            backtracking: false,
            restart: Restart::Gradient,
            tol: 1e-5,
            max_iter: 200,
        }
    }
}

/// What [`fista`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct FistaInfo {
    /// Iterations, stop reason, history; objective `f(x) + h(x)`, residual the relative step.
    pub summary: SolveSummary,
    /// The step in force at the end (smaller than the start when backtracking shrank it).
    pub step: f64,
    /// How many times the momentum was restarted.
    pub restarts: usize,
}

/// Minimises `f(x) + h(x)` (`f` smooth, `h` with a cheap prox: an L1 or TV prior, a constraint,
/// or a [`PlugAndPlay`](crate::PlugAndPlay) denoiser) by FISTA, from the `x` passed in.
///
/// ```text
/// x_{k+1} = prox_{s h}(z_k - s grad f(z_k))
/// t_{k+1} = (1 + sqrt(1 + 4 t_k^2)) / 2,   z_{k+1} = x_{k+1} + ((t_k - 1) / t_{k+1}) (x_{k+1} - x_k)
/// ```
///
/// with `z_0 = x_0`, `t_0 = 1`. Constraints enter through `h` (for example a
/// [`BoxConstraint`](priors::BoxConstraint)).
///
/// # Errors
/// Mismatched lengths, a zero or non-finite Lipschitz constant without an explicit step, bad
/// settings, a failing prox, or a non-finite iterate (`x` then holds the last finite iterate).
pub fn fista<T, F>(
    f: &F,
    h: &dyn Prox<T>,
    x: &mut [T],
    params: &FistaParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<FistaInfo, SolverError>
where
    T: Scalar,
    F: Smooth<T> + ?Sized,
{
    let n = f.len();
    check_len("fista: solution vs smooth term", x.len(), n)?;
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    let mut step = match params.step {
        Some(s) => check_positive("step", s)?,
        None => 1.0 / check_positive("lipschitz constant of grad f", f.lipschitz())?,
    };
    check_finite("fista: warm start", x)?;
    monitor.begin(n)?;

    let epsilon = if std::mem::size_of::<T::Real>() == 4 {
        f64::from(f32::EPSILON)
    } else {
        f64::EPSILON
    };
    let mut scratch = vec![T::zero(); f.scratch_len()];
    let mut x_prev = x.to_vec();
    let mut z = x.to_vec();
    let mut g = vec![T::zero(); n];
    let mut v = vec![T::zero(); n];
    let mut t = 1.0f64;
    let mut restarts = 0;
    let mut rel = f64::NAN;
    let mut stop = StopReason::IterationCap;
    let mut k = 0;
    while k < params.max_iter {
        k += 1;
        x_prev.copy_from_slice(x);
        let fz = f.value_and_gradient(&mut g, &z, &mut scratch);
        loop {
            let ms = T::Real::from_f64_lossy(-step);
            for ((vi, &zi), &gi) in v.iter_mut().zip(&z).zip(&g) {
                *vi = gi.scale_add(ms, zi);
            }
            h.prox(x, &v, T::Real::from_f64_lossy(step))?;
            if !params.backtracking {
                break;
            }
            // Sufficient decrease of the quadratic model around z.
            let fx = f.value(x, &mut scratch);
            let mut lin = 0.0;
            let mut quad = 0.0;
            for ((&xi, &zi), &gi) in x.iter().zip(&z).zip(&g) {
                let d = xi - zi;
                lin += re_conj_mul(gi, d);
                quad += d.abs_sqr_f64();
            }
            // Slack of a few ulps of f(z): near the solution both sides agree to rounding, and
            // without it the test would fail on noise and shrink the step for nothing.
            let slack = 8.0 * epsilon * fz.abs();
            if fx.is_finite() && fx <= fz + lin + quad / (2.0 * step) + slack {
                break;
            }
            step *= 0.5;
            if step < 1e-30 {
                x.copy_from_slice(&x_prev);
                return Err(SolverError::Diverged {
                    iteration: k,
                    quantity: "backtracking step (f is not smooth or not finite here)",
                    value: step,
                });
            }
        }
        let x_norm = finite_norm_or_restore(x, &x_prev, k)?;
        rel = relative_change(x, &x_prev, x_norm);
        let mut t_next = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
        if params.restart == Restart::Gradient {
            // <z - x, x - x_prev> > 0: the momentum points uphill.
            let mut c = 0.0;
            for ((&zi, &xi), &pi) in z.iter().zip(x.iter()).zip(&x_prev) {
                c += re_conj_mul(zi - xi, xi - pi);
            }
            if c > 0.0 {
                restarts += 1;
                t = 1.0;
                t_next = 1.0;
            }
        }
        extrapolate(&mut z, x, &x_prev, (t - 1.0) / t_next);
        t = t_next;
        let objective = || Ok(f.value(x, &mut scratch) + h.value(x));
        if monitor.observe(k, x, objective, rel, f64::NAN)?.is_break() {
            stop = StopReason::Observer;
            break;
        }
        if params.tol > 0.0 && rel <= params.tol {
            stop = StopReason::Converged;
            break;
        }
    }
    let objective = f.value(x, &mut scratch) + h.value(x);
    let summary = monitor.finish(k, stop, rel, objective);
    Ok(FistaInfo {
        summary,
        step,
        restarts,
    })
}
