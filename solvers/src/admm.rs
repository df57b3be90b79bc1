//! [`admm`]: the alternating direction method of multipliers for
//! `min_x w/2 ||A x - y||^2 + sum_i g_i(K_i x)`.

use operators::{LinearOperator, RealScalar, Scalar};
use priors::Prox;

use crate::error::{check_iterations, check_len, check_non_negative, check_positive};
use crate::monitor::{Monitor, SolveSummary, StopReason};
use crate::normal_system::NormalSystem;
use crate::vector::{check_finite, finite_norm_or_restore, norm, norm_sq};
use crate::x_update::XUpdate;
use crate::SolverError;

/// One split term `g_i(K_i x)` of [`admm`].
#[derive(Debug, Clone, Copy)]
pub struct AdmmTerm<'a, T: Scalar> {
    /// The function `g_i` (a prior, a constraint, an [`L1Data`](crate::L1Data) term, or a
    /// [`PlugAndPlay`](crate::PlugAndPlay) denoiser).
    pub g: &'a dyn Prox<T>,
    /// The operator `K_i` (an identity, a gradient, a wavelet transform, the forward model).
    pub k: &'a dyn LinearOperator<T>,
}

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
/// split term, as for the L1 data fit `||A x - y||_1`: `AdmmTerm { g: &L1Data, k: &A }`). The
/// x-update strategy solves with `M`: [`CgXUpdate`](crate::CgXUpdate) (any operators),
/// [`FftXUpdate`](crate::FftXUpdate) (circulant `M`), [`DenseXUpdate`](crate::DenseXUpdate)
/// (small problems). `x` holds the warm start on entry (the splitting variables start at
/// `z_i = K_i x`, `u_i = 0`) and the solution on return.
///
/// # Errors
/// No terms, mismatched lengths, bad settings, a failing x-update or prox, non-finite data, or a
/// non-finite iterate (`x` then holds the last finite one).
pub fn admm<T: Scalar>(
    data: Option<(&dyn LinearOperator<T>, &[T], f64)>,
    terms: &[AdmmTerm<'_, T>],
    x_update: &mut dyn XUpdate<T>,
    x: &mut [T],
    params: &AdmmParams,
    monitor: &mut Monitor<'_, T>,
) -> Result<AdmmInfo, SolverError> {
    if terms.is_empty() {
        return Err(SolverError::invalid(
            "terms",
            0,
            "ADMM needs at least one split term",
        ));
    }
    let rho = check_positive("rho", params.rho)?;
    check_non_negative("tol", params.tol)?;
    check_iterations("max_iter", params.max_iter)?;
    let n = terms[0].k.domain().len();
    check_len("admm: solution vs K domain", x.len(), n)?;
    if let Some((a, y, w)) = data {
        check_len("admm: data operator domain", a.domain().len(), n)?;
        check_len(
            "admm: measurements vs data operator range",
            y.len(),
            a.range().len(),
        )?;
        check_positive("data weight", w)?;
        check_finite("admm: measurements", y)?;
    }
    check_finite("admm: warm start", x)?;
    let system = NormalSystem::new(
        data.map(|(a, _, w)| (a, w)),
        terms.iter().map(|t| t.k).collect(),
        rho,
    )?;
    monitor.begin(n)?;
    x_update.prepare(&system)?;

    let lens: Vec<usize> = terms.iter().map(|t| t.k.range().len()).collect();
    let total: usize = lens.iter().sum();
    let op_scratch = terms
        .iter()
        .map(|t| t.k.scratch_len())
        .chain(data.map(|d| d.0.scratch_len()))
        .max()
        .unwrap_or(0);
    let mut scratch = vec![T::zero(); op_scratch];
    let mut aty = vec![T::zero(); n];
    if let Some((a, y, w)) = data {
        a.apply_adjoint(&mut aty, y, &mut scratch[..a.scratch_len()]);
        let w = T::Real::from_f64_lossy(w);
        aty.iter_mut().for_each(|v| *v = v.scale(w));
    }
    // Stacked split variables: z, u, K x, and a work vector v = z - u (or z - z_prev).
    let mut z = vec![T::zero(); total];
    let mut u = vec![T::zero(); total];
    let mut kx = vec![T::zero(); total];
    let mut v = vec![T::zero(); total];
    let mut arg = vec![T::zero(); total];
    let mut rhs = vec![T::zero(); n];
    let mut tmp = vec![T::zero(); n];
    let mut x_prev = x.to_vec();
    let apply_k = |out: &mut [T], x: &[T], scratch: &mut [T]| {
        let mut at = 0;
        for (t, &len) in terms.iter().zip(&lens) {
            t.k.apply(&mut out[at..at + len], x, &mut scratch[..t.k.scratch_len()]);
            at += len;
        }
    };
    // out = sum_i K_i^H v_i
    let apply_kh = |out: &mut [T], v: &[T], tmp: &mut [T], scratch: &mut [T]| {
        out.iter_mut().for_each(|o| *o = T::zero());
        let mut at = 0;
        for (t, &len) in terms.iter().zip(&lens) {
            t.k.apply_adjoint(tmp, &v[at..at + len], &mut scratch[..t.k.scratch_len()]);
            for (o, &s) in out.iter_mut().zip(tmp.iter()) {
                *o += s;
            }
            at += len;
        }
    };
    apply_k(&mut z, x, &mut scratch);
    let rho_r = T::Real::from_f64_lossy(rho);
    let inv_rho = T::Real::from_f64_lossy(1.0 / rho);
    let objective = |x: &[T], kx: &mut [T], scratch: &mut [T]| -> f64 {
        apply_k(kx, x, scratch);
        let mut s = 0.0;
        let mut at = 0;
        for (t, &len) in terms.iter().zip(&lens) {
            s += t.g.value(&kx[at..at + len]);
            at += len;
        }
        if let Some((a, y, w)) = data {
            let mut r = vec![T::zero(); y.len()];
            a.apply(&mut r, x, &mut scratch[..a.scratch_len()]);
            s += 0.5
                * w
                * r.iter()
                    .zip(y)
                    .map(|(&p, &q)| (p - q).abs_sqr_f64())
                    .sum::<f64>();
        }
        s
    };
    let mut primal = f64::NAN;
    let mut stop = StopReason::IterationCap;
    let mut it = 0;
    while it < params.max_iter {
        it += 1;
        x_prev.copy_from_slice(x);
        // rhs = w A^H y + rho K^H (z - u)
        for ((vi, &zi), &ui) in v.iter_mut().zip(&z).zip(&u) {
            *vi = zi - ui;
        }
        apply_kh(&mut rhs, &v, &mut tmp, &mut scratch);
        for (r, &a) in rhs.iter_mut().zip(&aty) {
            *r = r.scale_add(rho_r, a);
        }
        x_update.solve(&system, x, &rhs)?;
        finite_norm_or_restore(x, &x_prev, it)?;
        apply_k(&mut kx, x, &mut scratch);
        // z update, keeping z_prev in v.
        v.copy_from_slice(&z);
        for ((ai, &k), &ui) in arg.iter_mut().zip(&kx).zip(&u) {
            *ai = k + ui;
        }
        let mut at = 0;
        for (t, &len) in terms.iter().zip(&lens) {
            t.g.prox(&mut z[at..at + len], &arg[at..at + len], inv_rho)?;
            at += len;
        }
        let mut r_sq = 0.0;
        for ((ui, &k), &zi) in u.iter_mut().zip(&kx).zip(&z) {
            let d = k - zi;
            r_sq += d.abs_sqr_f64();
            *ui += d;
        }
        let scale_p = norm(&kx).max(norm(&z)).max(f64::MIN_POSITIVE);
        primal = r_sq.sqrt() / scale_p;
        for (vi, &zi) in v.iter_mut().zip(&z) {
            *vi = zi - *vi;
        }
        apply_kh(&mut rhs, &v, &mut tmp, &mut scratch);
        let s_norm = norm(&rhs);
        apply_kh(&mut rhs, &u, &mut tmp, &mut scratch);
        let scale_d = norm(&rhs).max(f64::MIN_POSITIVE);
        let dual = s_norm / scale_d;
        if !(primal.is_finite() && norm_sq(&u).is_finite()) {
            x.copy_from_slice(&x_prev);
            return Err(SolverError::Diverged {
                iteration: it,
                quantity: "primal residual",
                value: primal,
            });
        }
        let flow = monitor.observe(
            it,
            x,
            || Ok(objective(x, &mut kx, &mut scratch)),
            primal,
            dual,
        )?;
        if flow.is_break() {
            stop = StopReason::Observer;
            break;
        }
        if params.tol > 0.0 && primal <= params.tol && dual <= params.tol {
            stop = StopReason::Converged;
            break;
        }
    }
    let obj = objective(x, &mut kx, &mut scratch);
    Ok(AdmmInfo {
        summary: monitor.finish(it, stop, primal, obj),
    })
}
