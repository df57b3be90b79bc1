//! [`admm`]: the alternating direction method of multipliers for
//! `min_x w/2 ||A x - y||^2 + sum_i g_i(K_i x)`.

use clip_operators::algebra::Stack;
use clip_operators::{LinearOperator, RealScalar, Scalar, VectorSpace};
use clip_priors::{Prox, SeparableSum};

use crate::driver::{run, Iteration, Progress};
use crate::error::{check_iterations, check_len, check_non_negative, check_positive};
use crate::monitor::{Monitor, SolveSummary};
use crate::normal_system::NormalSystem;
use crate::split_terms::SplitTerms;
use crate::vector::{check_finite, value_or_nan};
use crate::x_update::XUpdate;
use crate::SolverError;

/// Settings of [`admm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmmParams {
    /// The penalty `rho > 0`.
    pub rho: f64,
    /// Stop when `||K x - z|| <= tol max(||K x||, ||z||)` and
    /// `rho ||K^H (z - z_prev)|| <= tol rho ||K^H u||` (Boyd et al., relative form; 0: never).
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for AdmmParams {
    /// `rho = 1`, `tol = 1e-4`, at most 200 iterations.
    fn default() -> Self {
        AdmmParams {
            rho: 1.0,
            tol: 1e-4,
            max_iter: 200,
        }
    }
}

/// What [`admm`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct AdmmInfo {
    /// Iterations, stop reason, history; the objective `w/2 ||A x - y||^2 + sum g_i(K_i x)`, the
    /// primal residual `||K x - z|| / max(||K x||, ||z||)` and the dual residual
    /// `||K^H (z - z_prev)|| / ||K^H u||`.
    pub summary: SolveSummary,
}

/// Minimises `w/2 ||A x - y||^2 + sum_i g_i(K_i x)` by scaled-form ADMM (Boyd et al. 2011) with
/// the splitting `z_i = K_i x`:
///
/// ```text
/// x_{k+1}   = argmin_x w/2 ||A x - y||^2 + rho/2 sum_i ||K_i x - z_i + u_i||^2
///           = M^-1 (w A^H y + rho sum_i K_i^H (z_i - u_i)),   M = w A^H A + rho sum_i K_i^H K_i
/// z_i       = prox_{g_i / rho}(K_i x_{k+1} + u_i)
/// u_i      += K_i x_{k+1} - z_i
/// ```
///
/// `data = Some((A, y, w))` is the least-squares term; `None` drops it (then every data term is a
/// split term, as for the L1 data fit `||A x - y||_1`: a term `(L1Data, A)`). The terms
/// `g_i(K_i x)` are [`SplitTerms`], as for [`pdhg`](crate::pdhg). The x-update strategy solves
/// with `M`: [`CgXUpdate`](crate::CgXUpdate) (any operators), [`FftXUpdate`](crate::FftXUpdate)
/// (circulant `M`), [`DenseXUpdate`](crate::DenseXUpdate) (small problems). `x` holds the warm
/// start on entry and the solution on return; `dual`, when given, holds the scaled dual `u` of the
/// stacked split (length `sum_i |range K_i|`, zeros for a cold start) on entry and receives the
/// final `u`, so a restart from a solution `(x, u)` stays at it. The split variables start at
/// `z = K x`. A scaled dual belongs to its penalty: rescale it by `rho_old / rho_new` when `rho`
/// changes between warm starts.
///
/// # Errors
/// No terms, mismatched lengths, bad settings, a failing x-update or prox, non-finite data, or a
/// non-finite iterate (`x` then holds the last finite one).
pub fn admm<T: Scalar>(
    data: Option<(&dyn LinearOperator<T>, &[T], f64)>,
    terms: &SplitTerms<'_, T>,
    x_update: &mut dyn XUpdate<T>,
    x: &mut [T],
    dual: Option<&mut [T]>,
    params: &AdmmParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<AdmmInfo, SolverError> {
    let rho = check_positive("rho", params.rho)?;
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    let n = terms.domain_len();
    check_len("admm: solution vs K domain", x.len(), n)?;
    if let Some((a, y, w)) = data {
        check_len("admm: data operator domain", a.domain().len(), n)?;
        check_len(
            "admm: measurements vs data operator range",
            y.len(),
            a.range().len(),
        )?;
        check_positive("data weight", w)?;
        check_finite(a.range_space(), "admm: measurements", y)?;
    }
    let (domain, range) = (
        terms.operator().domain_space(),
        terms.operator().range_space(),
    );
    check_finite(domain, "admm: warm start", x)?;
    let total = terms.range_len();
    let mut u = vec![T::zero(); total];
    if let Some(d) = dual.as_deref() {
        check_len("admm: dual warm start vs stacked K range", d.len(), total)?;
        check_finite(range, "admm: dual warm start", d)?;
        u.copy_from_slice(d);
    }
    let parts: Vec<&dyn LinearOperator<T>> = terms.parts().iter().map(|k| k.as_ref()).collect();
    let system = NormalSystem::new(data.map(|(a, _, w)| (a, w)), parts, rho)?;
    x_update.prepare(&system)?;
    let k_op = terms.operator();
    let op_scratch = k_op
        .scratch_len()
        .max(data.map_or(0, |d| d.0.scratch_len()));
    let mut state = AdmmIteration {
        data,
        k_op,
        g: terms.function(),
        system: &system,
        x_update,
        rho,
        tol: params.tol,
        scratch: vec![T::zero(); op_scratch],
        aty: vec![T::zero(); n],
        z: vec![T::zero(); total],
        u,
        kx: vec![T::zero(); total],
        v: vec![T::zero(); total],
        arg: vec![T::zero(); total],
        rhs: vec![T::zero(); n],
        residual: vec![T::zero(); data.map_or(0, |d| d.1.len())],
    };
    let mut x_prev = vec![T::zero(); n];
    let summary = run(&mut state, x, &mut x_prev, params.max_iter, monitor)?;
    if let Some(d) = dual {
        d.copy_from_slice(&state.u);
    }
    Ok(AdmmInfo { summary })
}

/// ADMM's state between iterations: the stacked split variables `z`, `u`, `K x` and work
/// vectors, sized once.
struct AdmmIteration<'a, 'x, T: Scalar> {
    data: Option<(&'a dyn LinearOperator<T>, &'a [T], f64)>,
    k_op: &'a Stack<T>,
    g: &'a SeparableSum<'a, T>,
    system: &'a NormalSystem<'a, T>,
    x_update: &'x mut dyn XUpdate<T>,
    rho: f64,
    tol: f64,
    scratch: Vec<T>,
    /// `w A^H y`.
    aty: Vec<T>,
    z: Vec<T>,
    u: Vec<T>,
    kx: Vec<T>,
    /// `z - u`, then `z_prev`, then `z - z_prev`.
    v: Vec<T>,
    arg: Vec<T>,
    rhs: Vec<T>,
    /// `A x - y` for the objective.
    residual: Vec<T>,
}

impl<T: Scalar> Iteration<T> for AdmmIteration<'_, '_, T> {
    fn space(&self) -> &dyn VectorSpace {
        self.k_op.domain_space()
    }

    fn start(&mut self, x: &mut [T]) -> Result<Progress, SolverError> {
        if let Some((a, y, w)) = self.data {
            a.apply_adjoint(&mut self.aty, y, &mut self.scratch[..a.scratch_len()]);
            let w = T::Real::from_f64_lossy(w);
            self.aty.iter_mut().for_each(|v| *v = v.scale(w));
        }
        self.k_op.apply(&mut self.z, x, &mut self.scratch);
        Ok(Progress::running())
    }

    fn step(&mut self, k: usize, x: &mut [T], _x_prev: &[T]) -> Result<Progress, SolverError> {
        let (domain, range) = (self.k_op.domain_space(), self.k_op.range_space());
        let rho_r = T::Real::from_f64_lossy(self.rho);
        let inv_rho = T::Real::from_f64_lossy(1.0 / self.rho);
        // rhs = w A^H y + rho K^H (z - u)
        for ((vi, &zi), &ui) in self.v.iter_mut().zip(&self.z).zip(&self.u) {
            *vi = zi - ui;
        }
        self.k_op
            .apply_adjoint(&mut self.rhs, &self.v, &mut self.scratch);
        for (r, &a) in self.rhs.iter_mut().zip(&self.aty) {
            *r = r.scale_add(rho_r, a);
        }
        self.x_update.solve(self.system, x, &self.rhs)?;
        let x_norm = domain.norm(x);
        if !x_norm.is_finite() {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "||x||",
                value: x_norm,
            });
        }
        self.k_op.apply(&mut self.kx, x, &mut self.scratch);
        // z update, keeping z_prev in v.
        self.v.copy_from_slice(&self.z);
        for ((ai, &kx), &ui) in self.arg.iter_mut().zip(&self.kx).zip(&self.u) {
            *ai = kx + ui;
        }
        self.g.prox(&mut self.z, &self.arg, inv_rho)?;
        let mut r_sq = 0.0;
        for ((ui, &kx), &zi) in self.u.iter_mut().zip(&self.kx).zip(&self.z) {
            let d = kx - zi;
            r_sq += d.abs_sqr_f64();
            *ui += d;
        }
        let r_sq = range.sum(r_sq);
        let scale_p = range
            .norm(&self.kx)
            .max(range.norm(&self.z))
            .max(f64::MIN_POSITIVE);
        let primal = r_sq.sqrt() / scale_p;
        for (vi, &zi) in self.v.iter_mut().zip(&self.z) {
            *vi = zi - *vi;
        }
        self.k_op
            .apply_adjoint(&mut self.rhs, &self.v, &mut self.scratch);
        let s_norm = domain.norm(&self.rhs);
        self.k_op
            .apply_adjoint(&mut self.rhs, &self.u, &mut self.scratch);
        let scale_d = domain.norm(&self.rhs).max(f64::MIN_POSITIVE);
        let dual = s_norm / scale_d;
        if !(primal.is_finite() && range.norm_sq(&self.u).is_finite()) {
            return Err(SolverError::Diverged {
                iteration: k,
                quantity: "primal residual",
                value: primal,
            });
        }
        Ok(Progress {
            primal_residual: primal,
            dual_residual: dual,
            converged: self.tol > 0.0 && primal <= self.tol && dual <= self.tol,
            x_norm: Some(x_norm),
        })
    }

    fn objective(&mut self, x: &[T]) -> Result<f64, SolverError> {
        self.k_op.apply(&mut self.kx, x, &mut self.scratch);
        let mut s = value_or_nan(self.k_op.range_space(), self.g, &self.kx)?;
        if let Some((a, y, w)) = self.data {
            a.apply(&mut self.residual, x, &mut self.scratch[..a.scratch_len()]);
            let fit: f64 = self
                .residual
                .iter()
                .zip(y)
                .map(|(&p, &q)| (p - q).abs_sqr_f64())
                .sum();
            s += 0.5 * w * a.range_space().sum(fit);
        }
        Ok(s)
    }
}
