//! [`TotalVariation`]: the ROF prior `lambda TV(u)` on 2-D images and 3-D `(x, y, t)` cubes, with
//! its proximal operator by Chambolle's projection or by FGP (Beck-Teboulle).

use operators::{RealScalar, Scalar, Shape};
use rayon::prelude::*;

use crate::error::{check_lengths, check_step, check_weight};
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
    /// scikit-image's defaults: Chambolle, `eps = 2e-4`, at most 200 iterations.
    fn default() -> Self {
        TvParams {
            solver: TvSolver::Chambolle { eps: 2e-4 },
            max_iter: 200,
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

/// `f(u) = lambda TV(u) = lambda sum_p |D u|_p` on arrays of `shape` (any rank; 2-D images and
/// `(x, y, t)` cubes), with forward differences `(D_a u)[i] = u[i + e_a] - u[i]` and zero on the
/// last index of each axis (Neumann boundary, scikit-image's discretisation).
///
/// The prox `prox_{tau f}(x) = argmin_u tau lambda TV(u) + 1/2 ||u - x||^2` is the ROF denoiser
/// with weight `w = tau lambda`, computed through the dual `u = x + D^T p`, `|p|_p <= w`
/// (Chambolle or FGP, see [`TvSolver`]). scikit-image's `denoise_tv_chambolle(image, weight)`
/// solves the same problem with `w = weight`.
#[derive(Debug, Clone)]
pub struct TotalVariation {
    shape: Shape,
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
        if shape.ndim() > 4 {
            return Err(PriorError::invalid("shape", &shape, "at most 4 axes"));
        }
        Ok(TotalVariation {
            shape,
            lambda,
            norm,
            params: TvParams::default(),
        })
    }

    /// The same prior with other solver settings for [`Prox::prox`].
    pub fn with_params(mut self, params: TvParams) -> Self {
        self.params = params;
        self
    }

    /// `sum_p |D u|_p` (without `lambda`).
    pub fn tv(&self, u: &[f64]) -> f64 {
        let mut g = vec![0.0; self.shape.ndim() * u.len()];
        self.gradient(&mut g, u);
        self.pointwise_norms(&g).iter().sum()
    }

    /// Solves `min_u 1/2 ||u - f||^2 + weight TV(u)` into `out` (the ROF model), reporting the
    /// iterations and the duality gap.
    ///
    /// # Errors
    /// A negative or non-finite weight, a non-finite input, mismatched lengths or bad settings.
    pub fn solve(
        &self,
        out: &mut [f64],
        f: &[f64],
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
        if let Some(v) = f.iter().find(|v| !v.is_finite()) {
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

    /// `g[a * N + i] = (D_a u)[i]`.
    fn gradient(&self, g: &mut [f64], u: &[f64]) {
        let n = u.len();
        for (a, ga) in g.chunks_mut(n).enumerate() {
            let (_, len, inner) = self.shape.split_at_axis(a);
            let block = len * inner;
            ga.par_chunks_mut(block)
                .zip(u.par_chunks(block))
                .for_each(|(gb, ub)| {
                    let split = (len - 1) * inner;
                    for ((o, &next), &cur) in gb[..split].iter_mut().zip(&ub[inner..]).zip(ub) {
                        *o = next - cur;
                    }
                    gb[split..].fill(0.0);
                });
        }
    }

    /// `out = f + D^T p` (with `p[a]` zero on the last index of axis `a`).
    fn primal_from_dual(&self, out: &mut [f64], f: &[f64], p: &[f64]) {
        let n = f.len();
        out.copy_from_slice(f);
        for (a, pa) in p.chunks(n).enumerate() {
            let (_, len, inner) = self.shape.split_at_axis(a);
            let block = len * inner;
            out.par_chunks_mut(block)
                .zip(pa.par_chunks(block))
                .for_each(|(ob, pb)| {
                    // (D^T q)[i] = q[i - e_a] [i >= e_a] - q[i] [i < last]
                    let split = (len - 1) * inner;
                    for (o, &q) in ob[..split].iter_mut().zip(&pb[..split]) {
                        *o -= q;
                    }
                    for (o, &q) in ob[inner..].iter_mut().zip(&pb[..split]) {
                        *o += q;
                    }
                });
        }
    }

    /// `|g|_p` for every pixel.
    fn pointwise_norms(&self, g: &[f64]) -> Vec<f64> {
        let n = g.len() / self.ndim();
        (0..n)
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| match self.norm {
                TvNorm::Isotropic => (0..self.ndim())
                    .map(|a| g[a * n + i].powi(2))
                    .sum::<f64>()
                    .sqrt(),
                TvNorm::Anisotropic => (0..self.ndim()).map(|a| g[a * n + i].abs()).sum(),
            })
            .collect()
    }

    /// Primal objective, dual objective and their gap for `u = f + D^T p`.
    fn gap(&self, u: &[f64], f: &[f64], g: &mut [f64], weight: f64) -> (f64, f64) {
        self.gradient(g, u);
        let tv: f64 = self.pointwise_norms(g).iter().sum();
        let fit: f64 = u.iter().zip(f).map(|(a, b)| (a - b).powi(2)).sum();
        let primal = 0.5 * fit + weight * tv;
        let (ff, uu): (f64, f64) = (f.iter().map(|v| v * v).sum(), u.iter().map(|v| v * v).sum());
        let dual = 0.5 * (ff - uu);
        (primal, (primal - dual).max(0.0))
    }

    fn chambolle(&self, out: &mut [f64], f: &[f64], w: f64, eps: f64, max_iter: usize) -> TvInfo {
        match self.ndim() {
            1 => self.chambolle_nd::<1>(out, f, w, eps, max_iter),
            2 => self.chambolle_nd::<2>(out, f, w, eps, max_iter),
            3 => self.chambolle_nd::<3>(out, f, w, eps, max_iter),
            _ => self.chambolle_nd::<4>(out, f, w, eps, max_iter),
        }
    }

    /// [`Self::chambolle`] for `ND` axes (compile-time, so the per-pixel loops unroll).
    fn chambolle_nd<const ND: usize>(
        &self,
        out: &mut [f64],
        f: &[f64],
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
        // The dual, row-blocked: the block of image row r (rows along the last axis) holds its
        // nd components one after the other, component a of pixel j at p[(r nd + a) row + j].
        // Component a is zero on the last index of axis a (it starts at zero and its gradient is
        // zero there), so reads across a block edge see zeros.
        let mut p = vec![0.0; nd * n];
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
                        .map(|(u, f)| (u - f) * (u - f))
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
                    let next: [&[f64]; ND] = std::array::from_fn(|a| {
                        if a + 1 < nd && (start / strides[a]) % dims[a] + 1 < dims[a] {
                            &u[start + strides[a]..start + strides[a] + row]
                        } else {
                            here
                        }
                    });
                    let mut acc = 0.0;
                    let pb = &mut pb[..nd * row];
                    for j in 0..row {
                        let uc = here[j];
                        let g: [f64; ND] = std::array::from_fn(|a| {
                            if a + 1 < nd {
                                next[a][j] - uc
                            } else if j + 1 < row {
                                here[j + 1] - uc
                            } else {
                                0.0
                            }
                        });
                        match norm {
                            TvNorm::Isotropic => {
                                let m = g.iter().map(|v| v * v).sum::<f64>().sqrt();
                                let inv = 1.0 / (1.0 + tau_w * m);
                                for (a, &ga) in g.iter().enumerate() {
                                    let pv = &mut pb[a * row + j];
                                    *pv = (*pv - tau * ga) * inv;
                                }
                                acc += m;
                            }
                            TvNorm::Anisotropic => {
                                for (a, &ga) in g.iter().enumerate() {
                                    let pv = &mut pb[a * row + j];
                                    *pv = (*pv - tau * ga) / (1.0 + tau_w * ga.abs());
                                    acc += ga.abs();
                                }
                            }
                        }
                    }
                    acc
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
        let mut g = vec![0.0; nd * n];
        let (objective, duality_gap) = self.gap(out, f, &mut g, w);
        TvInfo {
            iterations,
            duality_gap,
            objective,
            converged,
        }
    }

    /// Projection onto `|p|_p <= w`.
    fn project(&self, p: &mut [f64], w: f64) {
        let nd = self.ndim();
        let n = p.len() / nd;
        match self.norm {
            TvNorm::Anisotropic => p.par_iter_mut().for_each(|v| *v = v.clamp(-w, w)),
            TvNorm::Isotropic => {
                let scale: Vec<f64> = (0..n)
                    .into_par_iter()
                    .with_min_len(4096)
                    .map(|i| {
                        let m = (0..nd).map(|a| p[a * n + i].powi(2)).sum::<f64>().sqrt();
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
                        .for_each(|(v, &s)| *v *= s);
                }
            }
        }
    }

    fn fgp(&self, out: &mut [f64], f: &[f64], w: f64, gap_tol: f64, max_iter: usize) -> TvInfo {
        let n = f.len();
        let nd = self.ndim();
        let step = 1.0 / (4.0 * nd as f64);
        let mut p = vec![0.0; nd * n];
        let mut p_prev = vec![0.0; nd * n];
        let mut r = vec![0.0; nd * n];
        let mut g = vec![0.0; nd * n];
        let mut t = 1.0f64;
        let mut iterations = 0;
        let mut converged = false;
        let (mut objective, mut duality_gap) = (f64::INFINITY, f64::INFINITY);
        for i in 0..max_iter {
            // p = P(r - step D (f + D^T r)): projected gradient step on 1/2 ||f + D^T p||^2.
            self.primal_from_dual(out, f, &r);
            self.gradient(&mut g, out);
            std::mem::swap(&mut p, &mut p_prev);
            p.par_iter_mut()
                .zip(r.par_iter().zip(g.par_iter()))
                .with_min_len(4096)
                .for_each(|(pv, (&rv, &gv))| *pv = rv - step * gv);
            self.project(&mut p, w);
            let t_next = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
            let mom = (t - 1.0) / t_next;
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

impl<T: Scalar> Prox<T> for TotalVariation {
    fn value(&self, x: &[T]) -> f64 {
        let re: Vec<f64> = x.iter().map(|v| v.re().to_f64_lossy()).collect();
        if x.iter().any(|v| v.im().to_f64_lossy() != 0.0) {
            return f64::NAN;
        }
        self.lambda * self.tv(&re)
    }
    /// The ROF denoiser with weight `tau lambda`, computed in f64 with the prior's settings
    /// ([`TotalVariation::with_params`]). Real data only: complex input with a non-zero imaginary
    /// part is an error.
    fn prox(&self, out: &mut [T], x: &[T], tau: T::Real) -> Result<(), PriorError> {
        check_step("tau", tau.to_f64_lossy())?;
        check_lengths(
            "TotalVariation::prox",
            out.len(),
            x.len(),
            Some(self.shape.len()),
        )?;
        if T::IS_COMPLEX && x.iter().any(|v| v.im().to_f64_lossy() != 0.0) {
            return Err(PriorError::invalid(
                "input",
                "complex",
                "TV acts on real images",
            ));
        }
        let f: Vec<f64> = x.iter().map(|v| v.re().to_f64_lossy()).collect();
        let mut u = vec![0.0; f.len()];
        self.solve(&mut u, &f, tau.to_f64_lossy() * self.lambda, &self.params)?;
        for (o, v) in out.iter_mut().zip(u) {
            *o = T::from_real(T::Real::from_f64_lossy(v));
        }
        Ok(())
    }
}
