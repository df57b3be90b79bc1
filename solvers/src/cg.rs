//! [`cg`]: preconditioned conjugate gradients for Hermitian positive-definite systems.

use clip_operators::{axpy, real_inner_f64, LinearOperator, RealScalar, Scalar, VectorSpace};

use crate::driver::{run, Iteration, Progress};
use crate::error::{check_iterations, check_len, check_non_negative};
use crate::monitor::{Monitor, SolveSummary};
use crate::vector::check_finite;
use crate::SolverError;

/// Settings of [`cg`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgParams {
    /// Stop when `||b - M x|| <= tol ||b||`.
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for CgParams {
    /// `tol = 1e-6`, at most 1000 iterations.
    fn default() -> Self {
        CgParams {
            tol: 1e-6,
            max_iter: 1000,
        }
    }
}

/// What [`cg`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct CgInfo {
    /// Iterations, stop reason, history; the objective is `1/2 x^H M x - Re b^H x`.
    pub summary: SolveSummary,
    /// The final relative residual `||b - M x|| / ||b||` (recurrence value).
    pub relative_residual: f64,
}

/// The work buffers of [`cg`], sized once for a system (faer's `conjugate_gradient_scratch`): a
/// solve through [`cg_in`] with a workspace allocates nothing, so an inner CG (ADMM's x-update,
/// RED's fixed point) costs no allocation per outer iteration.
#[derive(Debug, Clone)]
pub struct CgWorkspace<T: Scalar> {
    r: Vec<T>,
    z: Vec<T>,
    p: Vec<T>,
    mp: Vec<T>,
    x_prev: Vec<T>,
    scratch: Vec<T>,
}

impl<T: Scalar> CgWorkspace<T> {
    /// Buffers for systems of `n` unknowns whose operator and preconditioner need at most
    /// `scratch_len` scratch elements.
    pub fn new(n: usize, scratch_len: usize) -> Self {
        CgWorkspace {
            r: vec![T::zero(); n],
            z: vec![T::zero(); n],
            p: vec![T::zero(); n],
            mp: vec![T::zero(); n],
            x_prev: vec![T::zero(); n],
            scratch: vec![T::zero(); scratch_len],
        }
    }

    /// Buffers sized for `m` (and `preconditioner`): the workspace query.
    pub fn for_system<M: LinearOperator<T> + ?Sized>(
        m: &M,
        preconditioner: Option<&dyn LinearOperator<T>>,
    ) -> Self {
        let scratch = m
            .scratch_len()
            .max(preconditioner.map_or(0, |p| p.scratch_len()));
        Self::new(m.domain().len(), scratch)
    }

    /// Whether the buffers fit `n` unknowns and `scratch_len` scratch.
    fn fits(&self, n: usize, scratch_len: usize) -> bool {
        self.r.len() == n && self.scratch.len() >= scratch_len
    }
}

/// Solves `M x = b` for Hermitian positive-definite `M` by (preconditioned) conjugate gradients,
/// starting from the `x` passed in (a warm start; zeros for a cold one).
///
/// ```text
/// r_0 = b - M x_0,  z_0 = P r_0,  p_0 = z_0
/// alpha_k = <r_k, z_k> / <p_k, M p_k>,  x_{k+1} = x_k + alpha_k p_k,  r_{k+1} = r_k - alpha_k M p_k
/// z_{k+1} = P r_{k+1},  p_{k+1} = z_{k+1} + (<r_{k+1}, z_{k+1}> / <r_k, z_k>) p_k
/// ```
///
/// `P` (optional) approximates `M^-1` and must itself be Hermitian positive definite. Stops when
/// the recurrence residual satisfies `||r_k|| <= tol ||b||` (or `p` vanishes: `x` is exact);
/// reaching the cap is reported as [`StopReason::IterationCap`](crate::StopReason) in the
/// summary, not as an error.
///
/// # Errors
/// Mismatched lengths, a non-square `M`, non-finite `b` or `x`, bad settings; a breakdown
/// (`<p, M p> <= 0` or `<r, P r> <= 0`: `M` or `P` is not positive definite), or a non-finite
/// iterate ([`SolverError::Diverged`]). On error `x` holds the last finite iterate.
///
/// ```
/// use clip_operators::algebra::Diagonal;
/// use clip_solvers::{cg, CgParams, Monitor};
/// let m = Diagonal::new(vec![1.0f64, 2.0, 4.0], [3]).unwrap();
/// let mut x = vec![0.0; 3];
/// let info = cg(&m, &[1.0, 1.0, 1.0], &mut x, None, &CgParams::default(), &mut Monitor::new()).unwrap();
/// assert!(info.summary.converged());
/// assert!((x[2] - 0.25).abs() < 1e-12);
/// ```
pub fn cg<T, M>(
    m: &M,
    b: &[T],
    x: &mut [T],
    preconditioner: Option<&dyn LinearOperator<T>>,
    params: &CgParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<CgInfo, SolverError>
where
    T: Scalar,
    M: LinearOperator<T> + ?Sized,
{
    let mut workspace = CgWorkspace::for_system(m, preconditioner);
    cg_in(m, b, x, preconditioner, params, monitor, &mut workspace)
}

/// [`cg`] in a caller's [`CgWorkspace`] (sized by [`CgWorkspace::for_system`]): allocates nothing
/// when `monitor` records no history ([`Monitor::silent`]).
///
/// # Errors
/// As [`cg`], and a workspace that does not fit the system.
pub fn cg_in<T, M>(
    m: &M,
    b: &[T],
    x: &mut [T],
    preconditioner: Option<&dyn LinearOperator<T>>,
    params: &CgParams,
    monitor: &mut Monitor<'_, T>,
    workspace: &mut CgWorkspace<T>,
) -> Result<CgInfo, SolverError>
where
    T: Scalar,
    M: LinearOperator<T> + ?Sized,
{
    let n = m.domain().len();
    check_len("cg: operator range vs domain", m.range().len(), n)?;
    check_len("cg: right-hand side", b.len(), n)?;
    check_len("cg: solution", x.len(), n)?;
    if let Some(p) = preconditioner {
        check_len("cg: preconditioner domain", p.domain().len(), n)?;
        check_len("cg: preconditioner range", p.range().len(), n)?;
    }
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    let space = m.domain_space();
    check_finite(space, "cg: right-hand side", b)?;
    check_finite(space, "cg: warm start", x)?;
    let scratch = m
        .scratch_len()
        .max(preconditioner.map_or(0, |p| p.scratch_len()));
    if !workspace.fits(n, scratch) {
        return Err(SolverError::invalid(
            "workspace",
            workspace.r.len(),
            format!("does not fit a system of {n} unknowns and {scratch} scratch"),
        ));
    }
    let CgWorkspace {
        r,
        z,
        p,
        mp,
        x_prev,
        scratch,
    } = workspace;
    let mut state = CgIteration {
        m,
        b,
        preconditioner,
        tol: params.tol,
        r,
        z,
        p,
        mp,
        scratch,
        b_norm: 0.0,
        rz: 0.0,
        new_direction: false,
    };
    let summary = run(&mut state, x, x_prev, params.max_iter, monitor)?;
    Ok(CgInfo {
        relative_residual: summary.primal_residual,
        summary,
    })
}

/// CG's state between iterations.
struct CgIteration<'a, T: Scalar, M: ?Sized> {
    m: &'a M,
    b: &'a [T],
    preconditioner: Option<&'a dyn LinearOperator<T>>,
    tol: f64,
    r: &'a mut [T],
    z: &'a mut [T],
    p: &'a mut [T],
    mp: &'a mut [T],
    scratch: &'a mut [T],
    b_norm: f64,
    rz: f64,
    /// Whether the next step starts by preconditioning the residual and updating the direction
    /// (deferred from the end of the previous step, so a run that stops does not pay for it).
    new_direction: bool,
}

impl<T: Scalar, M: LinearOperator<T> + ?Sized> CgIteration<'_, T, M> {
    /// `z = P r` (or `z = r`).
    fn precondition(&mut self) {
        match self.preconditioner {
            Some(p) => p.apply(self.z, self.r, &mut self.scratch[..p.scratch_len()]),
            None => self.z.copy_from_slice(self.r),
        }
    }
}

impl<T: Scalar, M: LinearOperator<T> + ?Sized> Iteration<T> for CgIteration<'_, T, M> {
    fn space(&self) -> &dyn VectorSpace {
        self.m.domain_space()
    }

    fn start(&mut self, x: &mut [T]) -> Result<Progress, SolverError> {
        let space = self.m.domain_space();
        self.m
            .apply(self.r, x, &mut self.scratch[..self.m.scratch_len()]);
        for (ri, &bi) in self.r.iter_mut().zip(self.b) {
            *ri = bi - *ri;
        }
        self.b_norm = space.norm(self.b);
        if self.b_norm == 0.0 {
            x.iter_mut().for_each(|v| *v = T::zero());
            self.r.iter_mut().for_each(|v| *v = T::zero());
            return Ok(Progress::done(0.0));
        }
        let rel = space.norm(self.r) / self.b_norm;
        if rel <= self.tol {
            return Ok(Progress::done(rel));
        }
        self.precondition();
        self.p.copy_from_slice(self.z);
        self.rz = space.real_inner(self.r, self.z);
        self.new_direction = false;
        Ok(Progress::running())
    }

    fn step(&mut self, k: usize, x: &mut [T], _x_prev: &[T]) -> Result<Progress, SolverError> {
        let space = self.m.domain_space();
        if self.new_direction {
            self.precondition();
            let rz_new = space.real_inner(self.r, self.z);
            if rz_new <= 0.0 || !rz_new.is_finite() {
                return Err(SolverError::Breakdown {
                    iteration: k - 1,
                    reason: format!(
                        "<r, P r> = {rz_new:e}: the preconditioner is not positive definite"
                    ),
                });
            }
            let beta = T::Real::from_f64_lossy(rz_new / self.rz);
            self.rz = rz_new;
            for (pi, &zi) in self.p.iter_mut().zip(self.z.iter()) {
                *pi = pi.scale_add(beta, zi);
            }
        }
        self.m
            .apply(self.mp, self.p, &mut self.scratch[..self.m.scratch_len()]);
        let pmp = space.real_inner(self.p, self.mp);
        if !pmp.is_finite() {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "<p, M p>",
                value: pmp,
            });
        }
        if pmp <= 0.0 {
            if space.norm_sq(self.p) == 0.0 {
                // No direction left: the residual is zero and x is exact.
                return Ok(Progress::done(space.norm(self.r) / self.b_norm));
            }
            return Err(SolverError::Breakdown {
                iteration: k,
                reason: format!("<p, M p> = {pmp:e} <= 0: the operator is not positive definite"),
            });
        }
        let alpha = self.rz / pmp;
        axpy(x, alpha, self.p);
        axpy(self.r, -alpha, self.mp);
        let r_norm = space.norm(self.r);
        if !r_norm.is_finite() {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "residual norm",
                value: r_norm,
            });
        }
        let rel = r_norm / self.b_norm;
        self.new_direction = true;
        Ok(Progress {
            primal_residual: rel,
            dual_residual: f64::NAN,
            converged: rel <= self.tol,
            x_norm: None,
        })
    }

    fn objective(&mut self, x: &[T]) -> Result<f64, SolverError> {
        let (xb, xr) = (real_inner_f64(x, self.b), real_inner_f64(x, self.r));
        let (xb, xr) = self.m.domain_space().sum2(xb, xr);
        Ok(-0.5 * (xb + xr))
    }
}
