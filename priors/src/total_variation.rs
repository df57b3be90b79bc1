//! [`TotalVariation`]: the ROF prior `lambda TV(u)` on 2-D images and 3-D `(x, y, t)` cubes, with
//! its proximal operator by Chambolle's projection or by FGP (Beck-Teboulle), in f32 or f64.

use clip_operators::transforms::{Boundary, Gradient};
use clip_operators::{LinearOperator, RealScalar, Scalar, Shape};
use rayon::prelude::*;

use crate::error::{check_lengths, check_weight, real_parts};
use crate::{PriorError, PriorResult, Prox};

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
/// Chambolle iteration fuses the same two stencils into one pass over the image per iteration,
/// compiled for the x86-64 baseline and for AVX2 (chosen at run time; bitwise the same result).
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
        let layout = RowLayout {
            dims,
            strides,
            row,
            // Rows between neighbours along each axis but the last.
            row_step: std::array::from_fn(|a| strides[a] / row),
            chunk_rows: chunk_rows(n / row, if ND > 1 { strides[0] / row } else { 0 }),
        };
        let mut halo = vec![R::zero(); layout.halo_len(n / row)];
        let wide = wide_available();
        let (mut e_init, mut e_prev) = (0.0, 0.0);
        let mut iterations = 0;
        let mut converged = false;
        for i in 0..max_iter {
            let (fit, tv) = iteration(
                &layout,
                out,
                f,
                &mut p,
                &mut halo,
                self.norm,
                tau_r,
                tau / w,
                wide,
            );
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

/// The row-blocked grid of [`TotalVariation::chambolle_nd`]: rows along the last axis, and how
/// the iteration is cut into runs of rows.
struct RowLayout<const ND: usize> {
    dims: [usize; ND],
    strides: [usize; ND],
    row: usize,
    /// Rows between neighbours along each axis (meaningful for all but the last).
    row_step: [usize; ND],
    /// Rows per run of the fused iteration (the last run may be shorter, never below `lag`).
    chunk_rows: usize,
}

impl<const ND: usize> RowLayout<ND> {
    /// The largest row step, between a row and its neighbour along axis 0 (none in 1-D): the
    /// primal rows the dual update of a row needs ahead of it.
    fn lag(&self) -> usize {
        if ND > 1 {
            self.row_step[0]
        } else {
            0
        }
    }

    /// Values of the halo buffer: the first `lag` primal rows of every run.
    fn halo_len(&self, rows: usize) -> usize {
        rows.div_ceil(self.chunk_rows) * self.lag() * self.row
    }
}

/// Rows per run: about four runs per thread, each at least `lag` rows (so a run's dual update
/// reaches only into the next run's first `lag` rows; only the last run may be shorter, and past
/// it lies the image's edge) and at least 8 rows.
fn chunk_rows(rows: usize, lag: usize) -> usize {
    let runs = 4 * rayon::current_num_threads().max(1);
    rows.div_ceil(runs).max(lag).max(8)
}

/// One Chambolle iteration, fused: for each row `r`, the primal row `u[r + lag] = f + D^T p`
/// (from the dual before this iteration's update), then the dual update of row `r`, which needs
/// `u` on rows `r ..= r + lag`. Each array is read and written once per iteration, while its
/// rows are in cache, instead of once per pass.
///
/// Runs of rows go in parallel in two phases: first every run's first `lag` primal rows into
/// `halo` (reading the old dual only), then each run slides over its rows, taking the primal
/// rows it needs past its end from the next run's halo. The dual of a row is only updated after
/// the last primal row that reads it, so every `u` sees the old dual, as in the two-pass form;
/// per pixel the operations are the same, so `u` and `p` are bitwise those of the two passes.
/// Returns `(||u - f||^2, sum |D u|)`.
#[allow(clippy::too_many_arguments)]
fn iteration<R: RealScalar, const ND: usize>(
    layout: &RowLayout<ND>,
    u: &mut [R],
    f: &[R],
    p: &mut [R],
    halo: &mut [R],
    norm: TvNorm,
    tau: R,
    tau_w: f64,
    wide: bool,
) -> (f64, f64) {
    let (row, lag, chunk) = (layout.row, layout.lag(), layout.chunk_rows);
    let halo_run = lag * row;
    if halo_run > 0 {
        let pr = &*p;
        halo.par_chunks_mut(halo_run)
            .enumerate()
            .for_each(|(k, h)| {
                for (j, hb) in h.chunks_exact_mut(row).enumerate() {
                    let r = k * chunk + j;
                    if r * row >= f.len() {
                        break; // a last run shorter than `lag`
                    }
                    primal_row(layout, hb, &f[r * row..(r + 1) * row], pr, 0, r);
                }
            });
    }
    let halo = &*halo;
    let runs = u.len().div_ceil(chunk * row);
    let run = RunInputs {
        layout,
        f,
        halo,
        runs,
        norm,
        tau,
        tau_w,
    };
    u.par_chunks_mut(chunk * row)
        .zip(p.par_chunks_mut(chunk * row * ND))
        .enumerate()
        .map(|(k, (uc, pc))| {
            #[cfg(target_arch = "x86_64")]
            if wide {
                // SAFETY: the only precondition of a `#[target_feature]` function is that the CPU
                // has the features; `wide` is true only where AVX2 was detected (see
                // `wide_available`).
                return unsafe { run_rows_wide(&run, k, uc, pc) };
            }
            run_rows(&run, k, uc, pc)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
}

/// What every run of [`iteration`] reads.
struct RunInputs<'a, R: RealScalar, const ND: usize> {
    layout: &'a RowLayout<ND>,
    f: &'a [R],
    halo: &'a [R],
    runs: usize,
    norm: TvNorm,
    tau: R,
    tau_w: f64,
}

/// Whether this CPU runs the AVX2 build of the iteration (detected once by the standard
/// library, then cached).
pub(crate) fn wide_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`run_rows`] compiled with AVX2 (four f64 or eight f32 lanes instead of SSE2's two and four).
/// IEEE operations in the same order, and no fused multiply-adds (Rust never contracts), so the
/// result is bitwise that of the baseline build.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_rows_wide<R: RealScalar, const ND: usize>(
    run: &RunInputs<'_, R, ND>,
    k: usize,
    uc: &mut [R],
    pc: &mut [R],
) -> (f64, f64) {
    run_rows(run, k, uc, pc)
}

/// Run `k` of the fused iteration: its first `lag` primal rows from the halo, then for each row
/// the primal row `lag` ahead and the row's dual update. Returns the run's `(fit, tv)`.
#[inline(always)]
fn run_rows<R: RealScalar, const ND: usize>(
    run: &RunInputs<'_, R, ND>,
    k: usize,
    uc: &mut [R],
    pc: &mut [R],
) -> (f64, f64) {
    let RunInputs {
        layout,
        f,
        halo,
        runs,
        norm,
        tau,
        tau_w,
    } = *run;
    let (row, lag, chunk) = (layout.row, layout.lag(), layout.chunk_rows);
    let halo_run = lag * row;
    let first = k * chunk;
    let rows = uc.len() / row;
    let next_halo = (k + 1 < runs).then(|| &halo[(k + 1) * halo_run..(k + 2) * halo_run]);
    let fc = &f[first * row..(first + rows) * row];
    let sq = |a: &[R], b: &[R]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(&x, &y)| {
                let d = (x - y).to_f64_lossy();
                d * d
            })
            .sum::<f64>()
    };
    let mut fit = 0.0;
    for j in 0..lag.min(rows) {
        let ub = &mut uc[j * row..(j + 1) * row];
        ub.copy_from_slice(&halo[k * halo_run + j * row..k * halo_run + (j + 1) * row]);
        fit += sq(ub, &fc[j * row..(j + 1) * row]);
    }
    let mut tv = 0.0;
    for j in 0..rows {
        if j + lag < rows {
            let q = j + lag;
            let ub = &mut uc[q * row..(q + 1) * row];
            primal_row(
                layout,
                ub,
                &fc[q * row..(q + 1) * row],
                pc,
                first,
                first + q,
            );
            fit += sq(ub, &fc[q * row..(q + 1) * row]);
        }
        let uc = &*uc;
        let here = &uc[j * row..(j + 1) * row];
        let start = (first + j) * row;
        let next: [&[R]; ND] = std::array::from_fn(|a| {
            let s = layout.row_step[a];
            if a + 1 < ND && (start / layout.strides[a]) % layout.dims[a] + 1 < layout.dims[a] {
                let q = j + s;
                if q < rows {
                    &uc[q * row..(q + 1) * row]
                } else {
                    // Inside the image, so past this run only when a next run exists.
                    let h = next_halo.unwrap_or(&[]);
                    &h[(q - rows) * row..(q - rows + 1) * row]
                }
            } else {
                here
            }
        });
        let block = &mut pc[j * ND * row..(j + 1) * ND * row];
        let mut comps = block.chunks_exact_mut(row);
        let pa: [&mut [R]; ND] =
            std::array::from_fn(|_| comps.next().expect("the block holds ND components"));
        tv += dual_update(pa, here, next, norm, tau, tau_w);
    }
    (fit, tv)
}

/// `u[r] = f[r] + (D^T p)[r]` for global row `r`, `(D^T p)[i] = sum_a p_a[i - s_a] - p_a[i]`;
/// `p` holds the dual blocks from global row `origin` on (every block `r` reads lies there).
#[inline(always)]
fn primal_row<R: RealScalar, const ND: usize>(
    layout: &RowLayout<ND>,
    ub: &mut [R],
    fb: &[R],
    p: &[R],
    origin: usize,
    r: usize,
) {
    let row = layout.row;
    let block_of = |q: usize| &p[(q - origin) * ND * row..(q - origin + 1) * ND * row];
    let block = block_of(r);
    ub.copy_from_slice(fb);
    for a in 0..ND {
        let pa = &block[a * row..(a + 1) * row];
        for (o, &v) in ub.iter_mut().zip(pa) {
            *o -= v;
        }
        if a + 1 < ND {
            let step = layout.row_step[a];
            if r >= step {
                let pb = &block_of(r - step)[a * row..(a + 1) * row];
                for (o, &v) in ub.iter_mut().zip(pb) {
                    *o += v;
                }
            }
        } else {
            for (o, &v) in ub[1..].iter_mut().zip(pa) {
                *o += v;
            }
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
    /// The image's number of pixels.
    fn input_len(&self) -> Option<usize> {
        Some(self.shape.len())
    }
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        let re = real_parts(x)?;
        Ok(self.lambda * self.tv(&re))
    }
    /// The ROF denoiser with weight `tau lambda`, computed in the data's precision with the
    /// prior's settings ([`TotalVariation::with_params`]; by default a duality-gap stop). Real
    /// data only: complex input with a non-zero imaginary part is an error.
    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let f = real_parts(x)?;
        let mut u = vec![<T::Real as num_traits::Zero>::zero(); f.len()];
        self.solve(&mut u, &f, tau.to_f64_lossy() * self.lambda, &self.params)?;
        for (o, v) in out.iter_mut().zip(u) {
            *o = T::from_real(v);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 build of the fused iteration is bitwise the baseline build, on a 3-D grid cut into
    /// several runs (so the halos between runs are used) and in f32 and f64.
    #[test]
    fn wide_and_baseline_iterations_agree_bitwise() {
        // Without AVX2 both runs would be the baseline: nothing compared.
        if clip_operators::testing::skip_without_instructions(wide_available(), "AVX2") {
            return;
        }
        fn case<R: RealScalar>() {
            let dims = [6usize, 10, 13];
            let n: usize = dims.iter().product();
            let strides = [130, 13, 1];
            let row = 13;
            let layout = RowLayout {
                dims,
                strides,
                row,
                row_step: std::array::from_fn(|a| strides[a] / row),
                chunk_rows: chunk_rows(n / row, strides[0] / row),
            };
            assert!(
                n / row > 2 * layout.chunk_rows,
                "the case must span several runs"
            );
            let f: Vec<R> = (0..n)
                .map(|i| R::from_f64_lossy(((i * 7919 % 1013) as f64 / 101.3).sin()))
                .collect();
            let results: Vec<(Vec<R>, Vec<R>, f64, f64)> = [false, true]
                .into_iter()
                .map(|wide| {
                    let (mut u, mut p) = (vec![R::zero(); n], vec![R::zero(); 3 * n]);
                    let mut halo = vec![R::zero(); layout.halo_len(n / row)];
                    let mut last = (0.0, 0.0);
                    for _ in 0..20 {
                        last = iteration(
                            &layout,
                            &mut u,
                            &f,
                            &mut p,
                            &mut halo,
                            TvNorm::Isotropic,
                            R::from_f64_lossy(1.0 / 6.0),
                            0.5,
                            wide && wide_available(),
                        );
                    }
                    (u, p, last.0, last.1)
                })
                .collect();
            let (a, b) = (&results[0], &results[1]);
            assert!(a
                .0
                .iter()
                .zip(&b.0)
                .all(|(x, y)| x.to_f64_lossy().to_bits() == y.to_f64_lossy().to_bits()));
            assert!(a
                .1
                .iter()
                .zip(&b.1)
                .all(|(x, y)| x.to_f64_lossy().to_bits() == y.to_f64_lossy().to_bits()));
            assert_eq!(
                (a.2.to_bits(), a.3.to_bits()),
                (b.2.to_bits(), b.3.to_bits())
            );
            assert!(a.1.iter().any(|v| *v != R::zero()), "the dual moved");
        }
        case::<f64>();
        case::<f32>();
    }
}
