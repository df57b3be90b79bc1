//! [`TotalVariation`]: the ROF prior `lambda TV(u)` on 2-D images and 3-D `(x, y, t)` cubes, with
//! its proximal operator by Chambolle's projection or by FGP (Beck-Teboulle), in f32 or f64.

use clip_operators::transforms::{Boundary, Gradient};
use clip_operators::{LinearOperator, RealScalar, Scalar, Shape};
use rayon::prelude::*;

use crate::error::{check_lengths, check_step, check_weight, real_parts};
use crate::{PriorError, Prox};

/// How the gradient components combine at each pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TvNorm {
    /// `|D u|_p = sqrt(sum_axis (D_axis u)_p^2)` (rotation-invariant).
    Isotropic,
    /// `|D u|_p = sum_axis |(D_axis u)_p|`.
    Anisotropic,
}

/// The iteration that computes the prox.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TvSolver {
    /// Chambolle's (2004) semi-implicit projection with step `1 / (2 ndim)`, exactly as
    /// scikit-image's `denoise_tv_chambolle`, including its stopping rule: stop when the energy
    /// `E = (||u - f||^2 + lambda sum_p |D u|_p) / N` changes by less than `eps E_0`
    /// (`eps = 0`: run every iteration). The result is the `u` the last iteration started from, as
    /// there.
    Chambolle {
        /// Relative energy change that stops the iteration (scikit-image's `eps`, 2e-4 there).
        eps: f64,
    },
    /// Fast gradient projection on the dual (Beck and Teboulle 2009), step `1 / (4 ndim)`; stops
    /// when the duality gap falls below `gap_tol` times the primal objective.
    Fgp {
        /// Relative duality gap at which to stop.
        gap_tol: f64,
    },
}

/// Settings of [`TotalVariation::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TvParams {
    /// The iteration and its stopping rule.
    pub solver: TvSolver,
    /// Iteration cap.
    pub max_iter: usize,
}

impl Default for TvParams {
    /// scikit-image's defaults: Chambolle, `eps = 2e-4`, at most 200 iterations (a denoiser's
    /// stop: about 5 % above the ROF minimum on typical images; see
    /// [`TvParams::duality_gap`] for a prox inside a solver).
    fn default() -> Self {
        TvParams {
            solver: TvSolver::Chambolle { eps: 2e-4 },
            max_iter: 200,
        }
    }
}

impl TvParams {
    /// Relative duality gap of the prox that [`TotalVariation::new`] sets: the ROF objective within
    /// 0.01 % of its minimum.
    pub const PROX_GAP_TOL: f64 = 1e-4;
    /// Iteration cap of that prox.
    pub const PROX_MAX_ITER: usize = 2000;

    /// FGP stopped by its duality gap: `P(u) - D(p) <= gap_tol P(u)`, so the objective is within
    /// `gap_tol` of the ROF minimum whatever the image (a stop on the change of the energy, as
    /// scikit-image's, can halt several percent above it). What a prox inside a solver needs.
    pub fn duality_gap(gap_tol: f64, max_iter: usize) -> Self {
        TvParams {
            solver: TvSolver::Fgp { gap_tol },
            max_iter,
        }
    }
}

/// What [`TotalVariation::solve`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TvInfo {
    /// Iterations run.
    pub iterations: usize,
    /// Final duality gap `P(u) - D(p) >= 0` of `min_u 1/2 ||u - f||^2 + w TV(u)`.
    pub duality_gap: f64,
    /// The primal objective `P(u)` at the returned `u`.
    pub objective: f64,
    /// Whether the stopping rule was met before the cap.
    pub converged: bool,
}

/// `f(u) = lambda TV(u) = lambda sum_p |D u|_p` on arrays of `shape` (any rank up to 4; 2-D images
/// and `(x, y, t)` cubes), where `D` is the [`Gradient`] with Neumann boundaries: forward
/// differences `(D_a u)[i] = u[i + e_a] - u[i]`, zero on the last index of each axis
/// (scikit-image's discretisation).
///
/// The prox `prox_{tau f}(x) = argmin_u tau lambda TV(u) + 1/2 ||u - x||^2` is the ROF denoiser
/// with weight `w = tau lambda`, computed through the dual `u = x + D^T p`, `|p|_p <= w`
/// (Chambolle or FGP, see [`TvSolver`]), in the precision of the data (f32 or f64; energies and
/// gaps accumulate in f64). scikit-image's `denoise_tv_chambolle(image, weight)` solves the same
/// problem with `w = weight`. FGP and the duality gaps apply [`Gradient`] and its adjoint; the
/// Chambolle iteration fuses the same two stencils into two passes over the image.
#[derive(Debug, Clone)]
pub struct TotalVariation {
    shape: Shape,
    gradient: Gradient,
    lambda: f64,
    norm: TvNorm,
    params: TvParams,
}

impl TotalVariation {
    /// `lambda TV` on `shape` with the given norm and the default solver settings.
    pub fn new(shape: impl Into<Shape>, lambda: f64, norm: TvNorm) -> Result<Self, PriorError> {
        check_weight("lambda", lambda)?;
        let shape = shape.into();
        if shape.is_empty() {
            return Err(PriorError::invalid("shape", &shape, "has no elements"));
        }
        if shape.ndim() == 0 {
            return Err(PriorError::invalid(
                "shape",
                &shape,
                "a 0-d array (one number) has no axis to take differences along",
            ));
        }
        if shape.ndim() > 4 {
            return Err(PriorError::invalid("shape", &shape, "at most 4 axes"));
        }
        let gradient = Gradient::new(shape.clone(), Boundary::Neumann)
            .map_err(|e| PriorError::invalid("shape", &shape, e.to_string()))?;
        Ok(TotalVariation {
            shape,
            gradient,
            lambda,
            norm,
            params: TvParams::duality_gap(TvParams::PROX_GAP_TOL, TvParams::PROX_MAX_ITER),
        })
    }

    /// The same prior with other solver settings for [`Prox::prox`] (by default
    /// [`TvParams::duality_gap`] with [`TvParams::PROX_GAP_TOL`]).
    pub fn with_params(mut self, params: TvParams) -> Self {
        self.params = params;
        self
    }

    /// `sum_p |D u|_p` (without `lambda`).
    pub fn tv<R: RealScalar>(&self, u: &[R]) -> f64 {
        let mut g = vec![R::zero(); self.shape.ndim() * u.len()];
        self.gradient.apply(&mut g, u, &mut []);
        self.pointwise_norms(&g).iter().sum()
    }

    /// Solves `min_u 1/2 ||u - f||^2 + weight TV(u)` into `out` (the ROF model), reporting the
    /// iterations and the duality gap.
    ///
    /// # Errors
    /// A negative or non-finite weight, a non-finite input, mismatched lengths or bad settings.
    pub fn solve<R: RealScalar>(
        &self,
        out: &mut [R],
        f: &[R],
        weight: f64,
        params: &TvParams,
    ) -> Result<TvInfo, PriorError> {
        check_lengths(
            "TotalVariation::solve",
            out.len(),
            f.len(),
            Some(self.shape.len()),
        )?;
        check_weight("weight", weight)?;
        if let Some(v) = f.iter().find(|v| !v.is_finite_value()) {
            return Err(PriorError::invalid("input", v, "must be finite"));
        }
        if weight == 0.0 {
            out.copy_from_slice(f);
            return Ok(TvInfo {
                iterations: 0,
                duality_gap: 0.0,
                objective: 0.0,
                converged: true,
            });
        }
        match params.solver {
            TvSolver::Chambolle { eps } => {
                if !(eps.is_finite() && eps >= 0.0) {
                    return Err(PriorError::invalid("eps", eps, "must be non-negative"));
                }
                Ok(self.chambolle(out, f, weight, eps, params.max_iter))
            }
            TvSolver::Fgp { gap_tol } => {
                if !(gap_tol.is_finite() && gap_tol >= 0.0) {
                    return Err(PriorError::invalid(
                        "gap_tol",
                        gap_tol,
                        "must be non-negative",
                    ));
                }
                Ok(self.fgp(out, f, weight, gap_tol, params.max_iter))
            }
        }
    }

    fn ndim(&self) -> usize {
        self.shape.ndim()
    }

    /// `out = f + D^T p`.
    fn primal_from_dual<R: RealScalar>(&self, out: &mut [R], f: &[R], p: &[R]) {
        self.gradient.apply_adjoint(out, p, &mut []);
        for (o, &v) in out.iter_mut().zip(f) {
            *o += v;
        }
    }

    /// `|g|_p` for every pixel.
    fn pointwise_norms<R: RealScalar>(&self, g: &[R]) -> Vec<f64> {
        let n = g.len() / self.ndim();
        (0..n)
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| match self.norm {
                TvNorm::Isotropic => (0..self.ndim())
                    .map(|a| g[a * n + i].to_f64_lossy().powi(2))
                    .sum::<f64>()
                    .sqrt(),
                TvNorm::Anisotropic => (0..self.ndim())
                    .map(|a| g[a * n + i].to_f64_lossy().abs())
                    .sum(),
            })
            .collect()
    }

    /// Primal objective, dual objective and their gap for `u = f + D^T p`.
    fn gap<R: RealScalar>(&self, u: &[R], f: &[R], g: &mut [R], weight: f64) -> (f64, f64) {
        self.gradient.apply(g, u, &mut []);
        let tv: f64 = self.pointwise_norms(g).iter().sum();
        let fit: f64 = u
            .iter()
            .zip(f)
            .map(|(&a, &b)| (a.to_f64_lossy() - b.to_f64_lossy()).powi(2))
            .sum();
        let primal = 0.5 * fit + weight * tv;
        let sq = |x: &[R]| x.iter().map(|v| v.to_f64_lossy().powi(2)).sum::<f64>();
        let (ff, uu) = (sq(f), sq(u));
        let dual = 0.5 * (ff - uu);
        (primal, (primal - dual).max(0.0))
    }

    fn chambolle<R: RealScalar>(
        &self,
        out: &mut [R],
        f: &[R],
        w: f64,
        eps: f64,
        max_iter: usize,
    ) -> TvInfo {
        match self.ndim() {
            1 => self.chambolle_nd::<R, 1>(out, f, w, eps, max_iter),
            2 => self.chambolle_nd::<R, 2>(out, f, w, eps, max_iter),
            3 => self.chambolle_nd::<R, 3>(out, f, w, eps, max_iter),
            _ => self.chambolle_nd::<R, 4>(out, f, w, eps, max_iter),
        }
    }

    /// [`Self::chambolle`] for `ND` axes (compile-time, so the per-pixel loops unroll).
    fn chambolle_nd<R: RealScalar, const ND: usize>(
        &self,
        out: &mut [R],
        f: &[R],
        w: f64,
        eps: f64,
        max_iter: usize,
    ) -> TvInfo {
        let n = f.len();
        let nd = ND;
        let dims: [usize; ND] = std::array::from_fn(|a| self.shape.dims()[a]);
        let all_strides = self.shape.strides();
        let strides: [usize; ND] = std::array::from_fn(|a| all_strides[a]);
        let row = dims[nd - 1];
        let tau = 1.0 / (2.0 * nd as f64);
        let tau_r = R::from_f64_lossy(tau);
        // The dual, row-blocked: the block of image row r (rows along the last axis) holds its
        // nd components one after the other, component a of pixel j at p[(r nd + a) row + j].
        // Component a is zero on the last index of axis a (it starts at zero and its gradient is
        // zero there), so reads across a block edge see zeros.
        let mut p = vec![R::zero(); nd * n];
        // Rows between neighbours along each axis but the last.
        let row_step: [usize; ND] = std::array::from_fn(|a| strides[a] / row);
        let (mut e_init, mut e_prev) = (0.0, 0.0);
        let mut iterations = 0;
        let mut converged = false;
        for i in 0..max_iter {
            // Pass 1: u = f + D^T p, (D^T p)[i] = sum_a p_a[i - s_a] - p_a[i], row by row.
            let pr = &p;
            let fit: f64 = out
                .par_chunks_mut(row)
                .zip(f.par_chunks(row))
                .enumerate()
                .with_min_len(8)
                .map(|(r, (ob, fb))| {
                    let block = &pr[r * nd * row..(r + 1) * nd * row];
                    ob.copy_from_slice(fb);
                    for a in 0..nd {
                        let pa = &block[a * row..(a + 1) * row];
                        for (o, &v) in ob.iter_mut().zip(pa) {
                            *o -= v;
                        }
                        if a + 1 < nd {
                            if r >= row_step[a] {
                                let above = (r - row_step[a]) * nd + a;
                                let pb = &pr[above * row..(above + 1) * row];
                                for (o, &v) in ob.iter_mut().zip(pb) {
                                    *o += v;
                                }
                            }
                        } else {
                            for (o, &v) in ob[1..].iter_mut().zip(pa) {
                                *o += v;
                            }
                        }
                    }
                    ob.iter()
                        .zip(fb)
                        .map(|(&u, &f)| {
                            let d = (u - f).to_f64_lossy();
                            d * d
                        })
                        .sum::<f64>()
                })
                .sum();
            // Pass 2: g = D u, p <- (p - tau g) / (1 + tau |g| / w), sum of |g|, row by row.
            let u = &*out;
            let norm = self.norm;
            let tau_w = tau / w;
            let tv: f64 = p
                .par_chunks_mut(row * nd)
                .enumerate()
                .with_min_len(8)
                .map(|(r, pb)| {
                    let start = r * row;
                    let here = &u[start..start + row];
                    // The neighbour row along each axis but the last; the row itself where the
                    // row sits on that axis' last index (so its difference is zero).
                    let next: [&[R]; ND] = std::array::from_fn(|a| {
                        if a + 1 < nd && (start / strides[a]) % dims[a] + 1 < dims[a] {
                            &u[start + strides[a]..start + strides[a] + row]
                        } else {
                            here
                        }
                    });
                    let mut comps = pb[..nd * row].chunks_exact_mut(row);
                    let pa: [&mut [R]; ND] = std::array::from_fn(|_| {
                        comps.next().expect("the block holds nd components")
                    });
                    dual_update(pa, here, next, norm, tau_r, tau_w)
                })
                .sum();
            let e = (fit + w * tv) / n as f64;
            iterations = i + 1;
            if i == 0 {
                e_init = e;
                e_prev = e;
            } else if (e_prev - e).abs() < eps * e_init {
                converged = true;
                break;
            } else {
                e_prev = e;
            }
        }
        // `out` is the u the last iteration started from (scikit-image's result): u = f + D^T p
        // for the feasible p of the iteration before, so the dual value 1/2 (||f||^2 - ||u||^2)
        // and the gap are valid at it.
        let mut g = vec![R::zero(); nd * n];
        let (objective, duality_gap) = self.gap(out, f, &mut g, w);
        TvInfo {
            iterations,
            duality_gap,
            objective,
            converged,
        }
    }

    /// Projection onto `|p|_p <= w`.
    fn project<R: RealScalar>(&self, p: &mut [R], w: f64) {
        let nd = self.ndim();
        let n = p.len() / nd;
        match self.norm {
            TvNorm::Anisotropic => {
                let (lo, hi) = (R::from_f64_lossy(-w), R::from_f64_lossy(w));
                p.par_iter_mut().for_each(|v| *v = v.max(lo).min(hi));
            }
            TvNorm::Isotropic => {
                let scale: Vec<f64> = (0..n)
                    .into_par_iter()
                    .with_min_len(4096)
                    .map(|i| {
                        let m = (0..nd)
                            .map(|a| p[a * n + i].to_f64_lossy().powi(2))
                            .sum::<f64>()
                            .sqrt();
                        if m > w {
                            w / m
                        } else {
                            1.0
                        }
                    })
                    .collect();
                for pa in p.chunks_mut(n) {
                    pa.par_iter_mut()
                        .zip(scale.par_iter())
                        .with_min_len(4096)
                        .for_each(|(v, &s)| *v *= R::from_f64_lossy(s));
                }
            }
        }
    }

    fn fgp<R: RealScalar>(
        &self,
        out: &mut [R],
        f: &[R],
        w: f64,
        gap_tol: f64,
        max_iter: usize,
    ) -> TvInfo {
        let n = f.len();
        let nd = self.ndim();
        let step = R::from_f64_lossy(1.0 / (4.0 * nd as f64));
        let mut p = vec![R::zero(); nd * n];
        let mut p_prev = vec![R::zero(); nd * n];
        let mut r = vec![R::zero(); nd * n];
        let mut g = vec![R::zero(); nd * n];
        let mut t = 1.0f64;
        let mut iterations = 0;
        let mut converged = false;
        let (mut objective, mut duality_gap) = (f64::INFINITY, f64::INFINITY);
        for i in 0..max_iter {
            // p = P(r - step D (f + D^T r)): projected gradient step on 1/2 ||f + D^T p||^2.
            self.primal_from_dual(out, f, &r);
            self.gradient.apply(&mut g, out, &mut []);
            std::mem::swap(&mut p, &mut p_prev);
            p.par_iter_mut()
                .zip(r.par_iter().zip(g.par_iter()))
                .with_min_len(4096)
                .for_each(|(pv, (&rv, &gv))| *pv = rv - step * gv);
            self.project(&mut p, w);
            let t_next = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
            let mom = R::from_f64_lossy((t - 1.0) / t_next);
            r.par_iter_mut()
                .zip(p.par_iter().zip(p_prev.par_iter()))
                .with_min_len(4096)
                .for_each(|(rv, (&a, &b))| *rv = a + mom * (a - b));
            t = t_next;
            iterations = i + 1;
            // The gap of the current iterate (every 10 iterations and at the end: it costs a pass).
            if i % 10 == 9 || i + 1 == max_iter {
                self.primal_from_dual(out, f, &p);
                (objective, duality_gap) = self.gap(out, f, &mut g, w);
                if duality_gap <= gap_tol * objective.abs().max(f64::MIN_POSITIVE) {
                    converged = true;
                    break;
                }
            }
        }
        self.primal_from_dual(out, f, &p);
        if !converged {
            (objective, duality_gap) = self.gap(out, f, &mut g, w);
        }
        TvInfo {
            iterations,
            duality_gap,
            objective,
            converged,
        }
    }
}

/// Pixels per block of [`dual_update`]: its gradients, norms and factors live in stack arrays of
/// this length, filled and used by straight loops over slices the compiler can vectorise.
const BLOCK: usize = 64;

/// Lanes of the partial sums of `|g|` in [`dual_update`] (independent accumulators, so that the
/// sum has no serial dependency).
const SUM_LANES: usize = 8;

/// Chambolle's dual step on one image row: `g = D u` (forward differences; `next[a]` is the
/// neighbour row along axis `a`, the row itself where the difference is zero; the last axis runs
/// along the row and its difference is zero at the row's end), then per pixel
/// `p_a <- (p_a - tau g_a) / (1 + tau |g| / w)` (isotropic: one denominator from `|g|_2`;
/// anisotropic: one per component from `|g_a|`). Returns `sum |g|`.
///
/// Written for the compiler's vectoriser: blocks of [`BLOCK`] pixels, each step a branch-free
/// loop over equal-length slices, the norm chosen outside the loops, and `sum |g|` in
/// [`SUM_LANES`] partial sums. Norms and denominators are computed in f64 (no underflow of `|g|^2`
/// in f32) and the update in the data's precision, with the same operations in the same order per
/// pixel as the scalar loop this replaced, so `p` is bitwise the same.
#[inline(always)]
fn dual_update<R: RealScalar, const ND: usize>(
    mut p: [&mut [R]; ND],
    here: &[R],
    next: [&[R]; ND],
    norm: TvNorm,
    tau: R,
    tau_w: f64,
) -> f64 {
    let row = here.len();
    let mut lanes = [0.0f64; SUM_LANES];
    let mut g = [[R::zero(); BLOCK]; ND];
    let mut m = [0.0f64; BLOCK];
    let mut factor = [R::zero(); BLOCK];
    for j0 in (0..row).step_by(BLOCK) {
        let len = BLOCK.min(row - j0);
        let h = &here[j0..j0 + len];
        for a in 0..ND {
            let ga = &mut g[a][..len];
            if a + 1 < ND {
                for ((gv, &x), &y) in ga.iter_mut().zip(&next[a][j0..j0 + len]).zip(h) {
                    *gv = x - y;
                }
            } else {
                // the right neighbour exists for all but the row's last pixel
                let with_right = len.min(row - 1 - j0);
                let right = &here[j0 + 1..j0 + 1 + with_right];
                for ((gv, &x), &y) in ga[..with_right].iter_mut().zip(right).zip(h) {
                    *gv = x - y;
                }
                ga[with_right..].iter_mut().for_each(|v| *v = R::zero());
            }
        }
        let m = &mut m[..len];
        match norm {
            TvNorm::Isotropic => {
                m.iter_mut().for_each(|v| *v = 0.0);
                for ga in &g {
                    for (mv, &gv) in m.iter_mut().zip(&ga[..len]) {
                        *mv += gv.to_f64_lossy().powi(2);
                    }
                }
                let factor = &mut factor[..len];
                for (fv, mv) in factor.iter_mut().zip(m.iter_mut()) {
                    *mv = mv.sqrt();
                    *fv = R::from_f64_lossy(1.0 / (1.0 + tau_w * *mv));
                }
                for (pa, ga) in p.iter_mut().zip(&g) {
                    let pa = &mut pa[j0..j0 + len];
                    for ((pv, &gv), &fv) in pa.iter_mut().zip(&ga[..len]).zip(&*factor) {
                        *pv = (*pv - tau * gv) * fv;
                    }
                }
            }
            TvNorm::Anisotropic => {
                m.iter_mut().for_each(|v| *v = 0.0);
                for (pa, ga) in p.iter_mut().zip(&g) {
                    let pa = &mut pa[j0..j0 + len];
                    for ((pv, &gv), mv) in pa.iter_mut().zip(&ga[..len]).zip(m.iter_mut()) {
                        let abs = gv.to_f64_lossy().abs();
                        *pv = (*pv - tau * gv) / R::from_f64_lossy(1.0 + tau_w * abs);
                        *mv += abs;
                    }
                }
            }
        }
        let mut chunks = m.chunks_exact(SUM_LANES);
        for c in &mut chunks {
            for (l, &v) in lanes.iter_mut().zip(c) {
                *l += v;
            }
        }
        for (l, &v) in lanes.iter_mut().zip(chunks.remainder()) {
            *l += v;
        }
    }
    lanes.iter().sum()
}

impl<T: Scalar> Prox<T> for TotalVariation {
    fn value(&self, x: &[T]) -> Result<f64, PriorError> {
        let re = real_parts(x)?;
        check_lengths(
            "TotalVariation::value",
            re.len(),
            re.len(),
            Some(self.shape.len()),
        )?;
        Ok(self.lambda * self.tv(&re))
    }
    /// The ROF denoiser with weight `tau lambda`, computed in the data's precision with the
    /// prior's settings ([`TotalVariation::with_params`]; by default a duality-gap stop). Real
    /// data only: complex input with a non-zero imaginary part is an error.
    fn prox(&self, out: &mut [T], x: &[T], tau: T::Real) -> Result<(), PriorError> {
        check_step("tau", tau.to_f64_lossy())?;
        check_lengths(
            "TotalVariation::prox",
            out.len(),
            x.len(),
            Some(self.shape.len()),
        )?;
        let f = real_parts(x)?;
        let mut u = vec![<T::Real as num_traits::Zero>::zero(); f.len()];
        self.solve(&mut u, &f, tau.to_f64_lossy() * self.lambda, &self.params)?;
        for (o, v) in out.iter_mut().zip(u) {
            *o = T::from_real(v);
        }
        Ok(())
    }
}
