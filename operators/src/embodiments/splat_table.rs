//! The discretised line-integral geometry of a set of cylindrical lenslets: which detector bins
//! (two for the linear splat, up to three for the footprint) every pixel contributes to, with which
//! weights, and the batched forward/adjoint kernels that [`LensletArray`](super::LensletArray) and
//! [`LensletProjection`](super::LensletProjection) share.

use rayon::prelude::*;

use crate::prefetch::prefetch;
use crate::{OperatorError, RealScalar, Scalar};

use super::simd_dispatch::{dispatch, KernelPath};
use super::{FieldOfView, Projector};

/// Width of a batch chunk (time bins per task): the per-task accumulator `l (n_det + 2) x CHUNK`
/// stays in L2 (7 x 179 x 64 x 8 bytes = 640 KB in f64).
const CHUNK: usize = 64;

/// How many pixels ahead the forward prefetches its input rows: consecutive pixels of a chunk sit
/// `batch` elements apart (a new page each for long batches), beyond the hardware prefetchers.
const PREFETCH_AHEAD: usize = 8;

/// Batches up to this size run the direct gather of the forward (single images, short stacks).
const SMALL_BATCH: usize = 16;

/// Image rows per task of the adjoint.
const ROWS_PER_TASK: usize = 4;

/// One pixel's contribution to one lenslet: rows `row`, `row + 1`, `row + 2` of the guarded
/// detector buffer (one zero guard bin on each side of every lenslet's `n_det` bins) with weights
/// `w[0..3]` (the linear splat leaves `w[2]` zero).
#[derive(Debug, Clone, Copy)]
struct Entry<R> {
    row: u32,
    w: [R; 3],
}

impl<R: RealScalar> Entry<R> {
    fn is_dead(&self) -> bool {
        self.w.iter().all(|&w| w == R::zero())
    }
}

/// The weights of a pixel whose centre projects to detector coordinate `u` (bins centred on the
/// integers), for bins `first, first + 1, first + 2`, for one lenslet (its constants computed
/// once, in [`LensletWeights::new`]).
///
/// - [`Projector::Linear`]: `w(m) = max(0, 1 - |m - u|)`, the two nearest bins.
/// - [`Projector::Footprint`]: the pixel's footprint (the unit square projected along the lenslet:
///   a trapezoid of unit mass, the convolution of boxes of widths `a = |cos theta|` and
///   `b = |sin theta|`) averaged over each bin, `w(m) = F(m + 1/2 - u) - F(m - 1/2 - u)` with `F`
///   the trapezoid's CDF ([`trapezoid_cdf`]); its support `1 + a + b <= 1 + sqrt 2` covers at most
///   three bins, whose four edges take four evaluations of `F`.
#[derive(Debug, Clone, Copy)]
enum LensletWeights {
    Linear,
    Footprint {
        a: f64,
        b: f64,
        /// `(1 + a + b) / 2`, the footprint's half support.
        half: f64,
    },
}

impl LensletWeights {
    fn new(projector: Projector, cos: f64, sin: f64) -> Self {
        match projector {
            Projector::Linear => LensletWeights::Linear,
            Projector::Footprint => {
                let (a, b) = (cos.abs().max(sin.abs()), cos.abs().min(sin.abs()));
                LensletWeights::Footprint {
                    a,
                    b,
                    half: (1.0 + a + b) / 2.0,
                }
            }
        }
    }

    #[inline]
    fn weights(&self, u: f64) -> (i64, [f64; 3]) {
        match *self {
            LensletWeights::Linear => {
                let u0 = u.floor();
                let f = u - u0;
                (u0 as i64, [1.0 - f, f, 0.0])
            }
            LensletWeights::Footprint { a, b, half } => {
                let first = (u - half).floor() as i64 + 1;
                // Edge k of bin first + k, at (first + k) - 1/2: the same values as
                // `m - 0.5 - u` and `m + 0.5 - u` of neighbouring bins, exactly (integers and
                // halves are exact).
                let edge = |k: i64| trapezoid_cdf((first + k) as f64 - 0.5 - u, a, b);
                let f = [edge(0), edge(1), edge(2), edge(3)];
                (
                    first,
                    [
                        (f[1] - f[0]).max(0.0),
                        (f[2] - f[1]).max(0.0),
                        (f[3] - f[2]).max(0.0),
                    ],
                )
            }
        }
    }
}

/// The weights of [`LensletWeights::weights`] computed directly from their definition, six
/// evaluations of `F` (the reference the table's weights are tested against).
#[cfg(test)]
fn pixel_weights(projector: Projector, u: f64, cos: f64, sin: f64) -> (i64, [f64; 3]) {
    match projector {
        Projector::Linear => {
            let u0 = u.floor();
            let f = u - u0;
            (u0 as i64, [1.0 - f, f, 0.0])
        }
        Projector::Footprint => {
            let (a, b) = (cos.abs().max(sin.abs()), cos.abs().min(sin.abs()));
            let half = (1.0 + a + b) / 2.0;
            let first = (u - half).floor() as i64 + 1;
            let mut w = [0.0; 3];
            for (k, w) in w.iter_mut().enumerate() {
                let m = (first + k as i64) as f64;
                *w = (trapezoid_cdf(m + 0.5 - u, a, b) - trapezoid_cdf(m - 0.5 - u, a, b)).max(0.0);
            }
            (first, w)
        }
    }
}

/// The CDF of the unit-mass trapezoid `box_a * box_b` (`a >= b >= 0`, `a > 0`), centred at 0:
///
/// ```text
/// F(t) = [R(t + s) - R(t + d) - R(t - d) + R(t - s)] / (a b),   s = (a + b)/2, d = (a - b)/2,
/// R(z) = max(z, 0)^2 / 2
/// ```
///
/// and, for `b -> 0` (an axis-aligned lenslet), the box's `clamp((t + a/2) / a, 0, 1)`: below
/// `b = 1e-7 a` the two differ by less than the formula's cancellation error (`~1e-16 / b`).
#[inline]
fn trapezoid_cdf(t: f64, a: f64, b: f64) -> f64 {
    if b < 1e-7 * a {
        return ((t + a / 2.0) / a).clamp(0.0, 1.0);
    }
    let ramp = |z: f64| z.max(0.0).powi(2) / 2.0;
    let (s, d) = ((a + b) / 2.0, (a - b) / 2.0);
    ((ramp(t + s) - ramp(t + d) - ramp(t - d) + ramp(t - s)) / (a * b)).clamp(0.0, 1.0)
}

/// Pixel-driven splatting of an `ny x nx` image onto `l` detectors of `n_det` bins.
///
/// Pixel `(i, j)` has centre `x = j - (nx - 1)/2`, `y = (ny - 1)/2 - i` (y up). Lenslet `k` integrates
/// along the direction at angle `theta_k` to the y axis, so the pixel lands at detector coordinate
/// `u = x cos(theta_k) + y sin(theta_k) + (n_det - 1)/2` and spreads its value over the (at most
/// three) bins that [`pixel_weights`] gives for the table's [`Projector`] (bins outside `0..n_det`
/// are dropped). At `theta = 0` the projection is the column sums (scikit-image `radon`'s
/// convention), for both projectors.
#[derive(Debug, Clone)]
pub(crate) struct SplatTable<R> {
    ny: usize,
    nx: usize,
    n_det: usize,
    lenslets: usize,
    /// Bins per entry the kernels visit: 2 (linear) or 3 (footprint).
    taps: usize,
    /// Pixels that contribute to at least one bin (row-major indices).
    pixels: Vec<u32>,
    /// `pixels.len() * lenslets` entries, pixel-major.
    entries: Vec<Entry<R>>,
    /// Position of every pixel in `pixels`, `u32::MAX` for pixels that contribute nothing.
    active: Vec<u32>,
    /// The transpose of `entries` (CSR by detector bin `k n_det + u`): `gather[gather_ptr[q]..
    /// gather_ptr[q + 1]]` lists `(position in pixels, weight)` of the pixels that splat into bin
    /// `q`, in increasing pixel order (zero weights left out).
    gather_ptr: Vec<u32>,
    gather: Vec<(u32, R)>,
    /// The forward's work list: runs of one pixel, or two horizontally adjacent pixels whose
    /// splats share detector rows (`(position in pixels, partner position or u32::MAX)`).
    runs: Vec<(u32, u32)>,
    /// `lenslets` stencils per run, run-major.
    stencils: Vec<Stencil<R>>,
}

/// The splats of one run (one or two adjacent pixels `p`, `q`) for one lenslet: rows
/// `row..row + rows` of the guarded buffer get `wp[j] x_p + wq[j] x_q`. Adjacent pixels move by
/// `|cos theta| <= 1` bins, so their weights (2 or 3 each) fall on at most `taps + 1 <= 4` rows: one
/// read-modify-write per row instead of one per pixel and bin.
#[derive(Debug, Clone, Copy)]
struct Stencil<R> {
    row: u32,
    rows: u8,
    wp: [R; 4],
    wq: [R; 4],
}

impl<R: RealScalar> Stencil<R> {
    /// A stencil from rows `row..` with weights `wp`, `wq`, its row count trimmed to the last
    /// non-zero weight (at least 2, the narrowest kernel).
    fn new(row: u32, wp: [R; 4], wq: [R; 4]) -> Self {
        let last = (0..4)
            .rev()
            .find(|&j| wp[j] != R::zero() || wq[j] != R::zero())
            .unwrap_or(0);
        Stencil {
            row,
            rows: (last + 1).max(2) as u8,
            wp,
            wq,
        }
    }
}

/// Groups horizontally adjacent active pixels into pairs and builds their shared-row stencils.
fn pair_runs<R: RealScalar>(
    pixels: &[u32],
    entries: &[Entry<R>],
    lenslets: usize,
    nx: usize,
) -> (Vec<(u32, u32)>, Vec<Stencil<R>>) {
    let zero = R::zero();
    let widen = |w: [R; 3]| [w[0], w[1], w[2], zero];
    let single = |e: &Entry<R>| Stencil::new(e.row, widen(e.w), [zero; 4]);
    let mut runs = Vec::with_capacity(pixels.len() / 2 + 1);
    let mut stencils = Vec::with_capacity(entries.len());
    let mut pi = 0;
    while pi < pixels.len() {
        let p = pixels[pi] as usize;
        let ep = &entries[pi * lenslets..(pi + 1) * lenslets];
        let partner = (pi + 1 < pixels.len()
            && pixels[pi + 1] as usize == p + 1
            && !(p + 1).is_multiple_of(nx))
        .then(|| &entries[(pi + 1) * lenslets..(pi + 2) * lenslets]);
        // Entries with no weight may sit on any row: move them onto the partner's.
        let pairable = partner.map(|eq| {
            ep.iter()
                .zip(eq)
                .all(|(a, b)| a.is_dead() || b.is_dead() || a.row.abs_diff(b.row) <= 1)
        });
        match (partner, pairable) {
            (Some(eq), Some(true)) => {
                runs.push((pi as u32, pi as u32 + 1));
                for (a, b) in ep.iter().zip(eq) {
                    let (ra, rb) = match (a.is_dead(), b.is_dead()) {
                        (true, _) => (b.row, b.row),
                        (_, true) => (a.row, a.row),
                        _ => (a.row, b.row),
                    };
                    let row = ra.min(rb);
                    let (mut wp, mut wq) = ([zero; 4], [zero; 4]);
                    let (oa, ob) = ((ra - row) as usize, (rb - row) as usize);
                    wp[oa..oa + 3].copy_from_slice(&a.w);
                    wq[ob..ob + 3].copy_from_slice(&b.w);
                    stencils.push(Stencil::new(row, wp, wq));
                }
                pi += 2;
            }
            _ => {
                runs.push((pi as u32, u32::MAX));
                stencils.extend(ep.iter().map(single));
                pi += 1;
            }
        }
    }
    (runs, stencils)
}

/// The bin-major (CSR) transpose of the pixel-major `entries`: for every detector bin, the active
/// pixels that splat into it with their weights.
fn transpose_entries<R: RealScalar>(
    entries: &[Entry<R>],
    lenslets: usize,
    n_det: usize,
) -> (Vec<u32>, Vec<(u32, R)>) {
    // Entry k of a pixel sits on guarded rows k guarded + g (g = 0 ..= n_det + 1, bins at
    // g = 1 ..= n_det): weight j goes to bin k n_det + g + j - 1 where that is a bin.
    fn for_each<R: RealScalar>(
        entries: &[Entry<R>],
        lenslets: usize,
        n_det: usize,
        mut f: impl FnMut(usize, u32, R),
    ) {
        let guarded = n_det + 2;
        for (pi, pixel) in entries.chunks_exact(lenslets).enumerate() {
            for (k, e) in pixel.iter().enumerate() {
                let g = e.row as usize - k * guarded;
                for (j, &w) in e.w.iter().enumerate() {
                    let gj = g + j;
                    if w != R::zero() && (1..=n_det).contains(&gj) {
                        f(k * n_det + gj - 1, pi as u32, w);
                    }
                }
            }
        }
    }
    let bins = lenslets * n_det;
    let mut count = vec![0u32; bins + 1];
    for_each(entries, lenslets, n_det, |q, _, _| count[q + 1] += 1);
    for q in 0..bins {
        count[q + 1] += count[q];
    }
    let ptr = count.clone();
    let mut fill = count;
    let mut gather = vec![(0u32, R::zero()); ptr[bins] as usize];
    for_each(entries, lenslets, n_det, |q, pi, w| {
        gather[fill[q] as usize] = (pi, w);
        fill[q] += 1;
    });
    (ptr, gather)
}

/// The entry of a pixel whose weights for bins `first..first + 3` are `w`, on lenslet `k` of a
/// buffer with `guarded = n_det + 2` rows per lenslet: weights of bins outside `0..n_det` are
/// dropped and the three rows moved inside the lenslet's guarded rows (`first` clamped to
/// `-1..=n_det - 2`, which keeps every bin that still has weight). `None` when nothing is left.
fn guarded_entry<R: RealScalar>(
    k: usize,
    n_det: usize,
    first: i64,
    w: [f64; 3],
) -> Option<Entry<R>> {
    let n = n_det as i64;
    // The weight of bin m: w[m - first] inside the pixel's three bins and the detector.
    let kept = |m: i64| {
        let i = m - first;
        if (0..3).contains(&i) && (0..n).contains(&m) {
            w[i as usize]
        } else {
            0.0
        }
    };
    if kept(first) == 0.0 && kept(first + 1) == 0.0 && kept(first + 2) == 0.0 {
        return None;
    }
    let start = first.clamp(-1, n - 2);
    let guarded = n_det + 2;
    Some(Entry {
        // Bin m sits at guarded row k * guarded + m + 1.
        row: (k * guarded) as u32 + (start + 1) as u32,
        w: [
            R::from_f64_lossy(kept(start)),
            R::from_f64_lossy(kept(start + 1)),
            R::from_f64_lossy(kept(start + 2)),
        ],
    })
}

impl<R: RealScalar> SplatTable<R> {
    /// The table of an `ny x nx` image, `n_det` bins, angles `theta` in radians, over the pixels
    /// that `fov` contains, with the weights of `projector`. With `shifts` (one `[dy, dx]` per
    /// lenslet, pixels), lenslet `k` sees the image moved `dy` rows down and `dx` columns right:
    /// pixel `(i, j)` sits at `(x + dx, y - dy)` for that lenslet, and `fov` is tested there.
    pub(crate) fn new(
        ny: usize,
        nx: usize,
        n_det: usize,
        theta: &[f64],
        fov: FieldOfView,
        projector: Projector,
        shifts: Option<&[[f64; 2]]>,
    ) -> Result<Self, OperatorError> {
        if ny == 0 || nx == 0 {
            return Err(OperatorError::invalid(
                "image shape",
                format!("[{ny}, {nx}]"),
                "needs at least one pixel",
            ));
        }
        if n_det == 0 {
            return Err(OperatorError::invalid(
                "detectors",
                0,
                "needs at least one bin",
            ));
        }
        if theta.is_empty() {
            return Err(OperatorError::Empty("LensletArray"));
        }
        if let Some(t) = theta.iter().find(|t| !t.is_finite()) {
            return Err(OperatorError::invalid("angle", t, "must be finite"));
        }
        if let Some(sh) = shifts {
            if sh.len() != theta.len() {
                return Err(OperatorError::invalid(
                    "view shifts",
                    sh.len(),
                    format!("need one per lenslet ({})", theta.len()),
                ));
            }
            if let Some(v) = sh.iter().flatten().find(|v| !v.is_finite()) {
                return Err(OperatorError::invalid("view shift", v, "must be finite"));
            }
        }
        let guarded = n_det + 2;
        if theta.len() * guarded > u32::MAX as usize || ny * nx > u32::MAX as usize {
            return Err(OperatorError::invalid(
                "size",
                format!("{ny} x {nx}, {} x {n_det}", theta.len()),
                "too large for 32-bit indices",
            ));
        }
        let (cy, cx, cu) = (
            (ny as f64 - 1.0) / 2.0,
            (nx as f64 - 1.0) / 2.0,
            (n_det as f64 - 1.0) / 2.0,
        );
        let trig: Vec<(f64, f64, LensletWeights)> = theta
            .iter()
            .map(|t| {
                let (c, s) = (t.cos(), t.sin());
                (c, s, LensletWeights::new(projector, c, s))
            })
            .collect();
        let mut pixels = Vec::with_capacity(ny * nx);
        let mut entries = Vec::with_capacity(ny * nx * theta.len());
        let mut active = vec![u32::MAX; ny * nx];
        let mut row_entries = Vec::with_capacity(theta.len());
        let radius_sq = (ny.min(nx) as f64 / 2.0).powi(2);
        let (half_width, half_height) = (nx as f64 / 2.0, ny as f64 / 2.0);
        for i in 0..ny {
            let y = cy - i as f64;
            for j in 0..nx {
                let x = j as f64 - cx;
                if shifts.is_none() && !fov.contains([ny, nx], i, j) {
                    continue;
                }
                row_entries.clear();
                let mut any = false;
                for (k, &(c, s, weights)) in trig.iter().enumerate() {
                    let (xk, yk) = match shifts {
                        Some(sh) => (x + sh[k][1], y - sh[k][0]),
                        None => (x, y),
                    };
                    // The shifted pixel on the view's image (its centre within the image's
                    // extent) and inside the lenslet's field stop (the test of
                    // `FieldOfView::contains`, at the shifted centre).
                    let seen = shifts.is_none()
                        || match fov {
                            FieldOfView::Full => xk.abs() < half_width && yk.abs() < half_height,
                            FieldOfView::InscribedCircle => xk * xk + yk * yk <= radius_sq,
                        };
                    let entry = if seen {
                        let (first, w) = weights.weights(xk * c + yk * s + cu);
                        guarded_entry(k, n_det, first, w)
                    } else {
                        None
                    };
                    any |= entry.is_some();
                    row_entries.push(entry.unwrap_or(Entry {
                        row: (k * guarded) as u32,
                        w: [R::zero(); 3],
                    }));
                }
                if any {
                    active[i * nx + j] = pixels.len() as u32;
                    pixels.push((i * nx + j) as u32);
                    entries.extend_from_slice(&row_entries);
                }
            }
        }
        let (gather_ptr, gather) = transpose_entries(&entries, theta.len(), n_det);
        let (runs, stencils) = pair_runs(&pixels, &entries, theta.len(), nx);
        Ok(SplatTable {
            ny,
            nx,
            n_det,
            lenslets: theta.len(),
            taps: match projector {
                Projector::Linear => 2,
                Projector::Footprint => 3,
            },
            pixels,
            entries,
            active,
            gather_ptr,
            gather,
            runs,
            stencils,
        })
    }

    fn guarded_rows(&self) -> usize {
        self.lenslets * (self.n_det + 2)
    }

    /// Scratch of a batched call of either direction.
    pub(crate) fn scratch_len(&self, batch: usize) -> usize {
        // Forward: one guarded accumulator per chunk (all chunks together cover the batch).
        // Adjoint: one guarded copy of the measurements.
        self.guarded_rows() * batch.max(1)
    }

    /// `out[(k n_det + u) batch + b] = sum_p w_k(p, u) x[p batch + b]`.
    pub(crate) fn forward<T: Scalar<Real = R>>(
        &self,
        path: KernelPath,
        out: &mut [T],
        x: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        if batch == 0 {
            return;
        }
        if batch <= SMALL_BATCH {
            // Small batches (single images): the input is cache-resident, so gather straight from
            // it through the transposed table, one detector bin per task (no accumulator, parallel).
            out.par_chunks_mut(batch)
                .enumerate()
                .with_min_len((256 / batch).max(1))
                .for_each(|(q, o)| {
                    let range = self.gather_ptr[q] as usize..self.gather_ptr[q + 1] as usize;
                    if batch == 1 {
                        o[0] = self.gather[range]
                            .iter()
                            .map(|&(pi, w)| x[self.pixels[pi as usize] as usize].scale(w))
                            .sum();
                        return;
                    }
                    o.fill(T::zero());
                    for &(pi, w) in &self.gather[range] {
                        let start = self.pixels[pi as usize] as usize * batch;
                        for (o, &v) in o.iter_mut().zip(&x[start..start + batch]) {
                            *o += v.scale(w);
                        }
                    }
                });
            return;
        }
        let rows = self.guarded_rows();
        let acc = &mut scratch[..rows * batch];
        // Chunk c covers batch columns [c CHUNK, min((c + 1) CHUNK, batch)) and owns the block
        // acc[rows * c CHUNK ..][.. rows * width] (row-major rows x width).
        acc.par_chunks_mut(rows * CHUNK)
            .enumerate()
            .for_each(|(c, block)| {
                dispatch!(
                    path,
                    self.forward_chunk / forward_chunk_wide(block, x, batch, c * CHUNK)
                )
            });
        // Gather the chunks into out, dropping the guard bins.
        let acc = &*acc;
        let n_det = self.n_det;
        out.par_chunks_mut(batch)
            .enumerate()
            .with_min_len((4096 / batch).max(1))
            .for_each(|(q, o)| {
                let (k, u) = (q / n_det, q % n_det);
                let row = k * (n_det + 2) + u + 1;
                for (c, block) in acc.chunks(rows * CHUNK).enumerate() {
                    let (t0, width) = (c * CHUNK, block.len() / rows);
                    o[t0..t0 + width].copy_from_slice(&block[row * width..(row + 1) * width]);
                }
            });
    }

    /// `out[p batch + b] = sum_{k,u} w_k(p, u) y[(k n_det + u) batch + b]`.
    pub(crate) fn adjoint<T: Scalar<Real = R>>(
        &self,
        path: KernelPath,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        if batch == 0 {
            return;
        }
        let n_det = self.n_det;
        let guarded = &mut scratch[..self.guarded_rows() * batch];
        guarded
            .par_chunks_mut((n_det + 2) * batch)
            .zip(y.par_chunks(n_det * batch))
            .for_each(|(g, yk)| {
                g[..batch].fill(T::zero());
                g[batch..(n_det + 1) * batch].copy_from_slice(yk);
                g[(n_det + 1) * batch..].fill(T::zero());
            });
        let guarded = &*guarded;
        let band = ROWS_PER_TASK * self.nx * batch;
        out.par_chunks_mut(band).enumerate().for_each(|(task, o)| {
            dispatch!(
                path,
                self.adjoint_band
                    / adjoint_band_wide(o, guarded, batch, task * ROWS_PER_TASK * self.nx)
            )
        });
    }

    /// One chunk of the forward: `block` (`rows x width`, guarded) accumulates columns
    /// `t0..t0 + width` of every active pixel.
    #[inline(always)]
    fn forward_chunk<T: Scalar<Real = R>>(
        &self,
        block: &mut [T],
        x: &[T],
        batch: usize,
        t0: usize,
    ) {
        self.forward_chunk_with::<T, false>(block, x, batch, t0)
    }

    /// [`Self::forward_chunk`] with fused multiply-adds when `FUSED` (only inside FMA kernels).
    #[inline(always)]
    fn forward_chunk_with<T: Scalar<Real = R>, const FUSED: bool>(
        &self,
        block: &mut [T],
        x: &[T],
        batch: usize,
        t0: usize,
    ) {
        let l = self.lenslets;
        let width = block.len() / self.guarded_rows();
        block.fill(T::zero());
        let madd = |v: T, w: R, acc: T| {
            if FUSED {
                v.fused_scale_add(w, acc)
            } else {
                acc + v.scale(w)
            }
        };
        for (ri, &(pi, qi)) in self.runs.iter().enumerate() {
            if let Some(&(ahead, _)) = self.runs.get(ri + PREFETCH_AHEAD) {
                // The run's first pixel and its right neighbour (the partner, when paired).
                let a = self.pixels[ahead as usize] as usize * batch + t0;
                prefetch(&x[a..a + width]);
                let b = (a + batch).min(x.len());
                prefetch(&x[b..(b + width).min(x.len())]);
            }
            let start = self.pixels[pi as usize] as usize * batch + t0;
            let xp = &x[start..start + width];
            let stencils = &self.stencils[ri * l..(ri + 1) * l];
            if qi == u32::MAX {
                for st in stencils {
                    let r = st.row as usize * width;
                    let wp = st.wp;
                    if st.rows == 2 {
                        let (a, b) = block[r..r + 2 * width].split_at_mut(width);
                        for ((a, b), &u) in a.iter_mut().zip(b.iter_mut()).zip(xp) {
                            *a = madd(u, wp[0], *a);
                            *b = madd(u, wp[1], *b);
                        }
                    } else {
                        let (a, rest) = block[r..r + 3 * width].split_at_mut(width);
                        let (b, c) = rest.split_at_mut(width);
                        for (((a, b), c), &u) in
                            a.iter_mut().zip(b.iter_mut()).zip(c.iter_mut()).zip(xp)
                        {
                            *a = madd(u, wp[0], *a);
                            *b = madd(u, wp[1], *b);
                            *c = madd(u, wp[2], *c);
                        }
                    }
                }
                continue;
            }
            let start = self.pixels[qi as usize] as usize * batch + t0;
            let xq = &x[start..start + width];
            for st in stencils {
                let r = st.row as usize * width;
                let (wp, wq) = (st.wp, st.wq);
                match st.rows {
                    2 => {
                        let (a, b) = block[r..r + 2 * width].split_at_mut(width);
                        for (((a, b), &u), &v) in a.iter_mut().zip(b.iter_mut()).zip(xp).zip(xq) {
                            *a = madd(v, wq[0], madd(u, wp[0], *a));
                            *b = madd(v, wq[1], madd(u, wp[1], *b));
                        }
                    }
                    3 => {
                        let (a, rest) = block[r..r + 3 * width].split_at_mut(width);
                        let (b, c) = rest.split_at_mut(width);
                        for ((((a, b), c), &u), &v) in a
                            .iter_mut()
                            .zip(b.iter_mut())
                            .zip(c.iter_mut())
                            .zip(xp)
                            .zip(xq)
                        {
                            *a = madd(v, wq[0], madd(u, wp[0], *a));
                            *b = madd(v, wq[1], madd(u, wp[1], *b));
                            *c = madd(v, wq[2], madd(u, wp[2], *c));
                        }
                    }
                    _ => {
                        let (a, rest) = block[r..r + 4 * width].split_at_mut(width);
                        let (b, rest) = rest.split_at_mut(width);
                        let (c, d) = rest.split_at_mut(width);
                        for (((((a, b), c), d), &u), &v) in a
                            .iter_mut()
                            .zip(b.iter_mut())
                            .zip(c.iter_mut())
                            .zip(d.iter_mut())
                            .zip(xp)
                            .zip(xq)
                        {
                            *a = madd(v, wq[0], madd(u, wp[0], *a));
                            *b = madd(v, wq[1], madd(u, wp[1], *b));
                            *c = madd(v, wq[2], madd(u, wp[2], *c));
                            *d = madd(v, wq[3], madd(u, wp[3], *d));
                        }
                    }
                }
            }
        }
    }

    /// One band of the adjoint: pixels `p0..` (all of `o`, `batch` values each), one whole pixel
    /// row at a time (it stays in L1 while the lenslets accumulate; neighbouring pixels read
    /// nearly the same measurement rows, so those stay in L2).
    #[inline(always)]
    fn adjoint_band<T: Scalar<Real = R>>(
        &self,
        o: &mut [T],
        guarded: &[T],
        batch: usize,
        p0: usize,
    ) {
        self.adjoint_band_with::<T, false>(o, guarded, batch, p0)
    }

    /// [`Self::adjoint_band`] with fused multiply-adds when `FUSED` (only inside FMA kernels).
    #[inline(always)]
    fn adjoint_band_with<T: Scalar<Real = R>, const FUSED: bool>(
        &self,
        o: &mut [T],
        guarded: &[T],
        batch: usize,
        p0: usize,
    ) {
        if self.taps == 2 {
            self.adjoint_band_taps::<T, FUSED, 2>(o, guarded, batch, p0)
        } else {
            self.adjoint_band_taps::<T, FUSED, 3>(o, guarded, batch, p0)
        }
    }

    /// [`Self::adjoint_band_with`] for entries of `TAPS` (2 or 3) bins.
    #[inline(always)]
    fn adjoint_band_taps<T: Scalar<Real = R>, const FUSED: bool, const TAPS: usize>(
        &self,
        o: &mut [T],
        guarded: &[T],
        batch: usize,
        p0: usize,
    ) {
        let l = self.lenslets;
        for (dp, os) in o.chunks_mut(batch).enumerate() {
            os.fill(T::zero());
            let a = self.active[p0 + dp];
            if a == u32::MAX {
                continue;
            }
            let pi = a as usize;
            for e in &self.entries[pi * l..(pi + 1) * l] {
                let r = e.row as usize * batch;
                let g0 = &guarded[r..r + batch];
                let g1 = &guarded[r + batch..r + 2 * batch];
                let [w0, w1, w2] = e.w;
                if TAPS == 2 {
                    for ((o, &a), &b) in os.iter_mut().zip(g0).zip(g1) {
                        if FUSED {
                            *o = b.fused_scale_add(w1, a.fused_scale_add(w0, *o));
                        } else {
                            *o += a.scale(w0) + b.scale(w1);
                        }
                    }
                } else {
                    let g2 = &guarded[r + 2 * batch..r + 3 * batch];
                    for (((o, &a), &b), &c) in os.iter_mut().zip(g0).zip(g1).zip(g2) {
                        if FUSED {
                            *o = c.fused_scale_add(
                                w2,
                                b.fused_scale_add(w1, a.fused_scale_add(w0, *o)),
                            );
                        } else {
                            *o += a.scale(w0) + b.scale(w1) + c.scale(w2);
                        }
                    }
                }
            }
        }
    }

    /// [`Self::forward_chunk`] compiled for AVX2 + FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn forward_chunk_wide<T: Scalar<Real = R>>(
        &self,
        block: &mut [T],
        x: &[T],
        batch: usize,
        t0: usize,
    ) {
        self.forward_chunk_with::<T, true>(block, x, batch, t0)
    }

    /// [`Self::adjoint_band`] compiled for AVX2 + FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn adjoint_band_wide<T: Scalar<Real = R>>(
        &self,
        o: &mut [T],
        guarded: &[T],
        batch: usize,
        p0: usize,
    ) {
        self.adjoint_band_with::<T, true>(o, guarded, batch, p0)
    }

    /// Image shape `[ny, nx]`.
    pub(crate) fn image(&self) -> [usize; 2] {
        [self.ny, self.nx]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{random_vector, seeded_rng};

    /// The baseline kernels (what CPUs without AVX2 + FMA run) and the wide ones, each asked for
    /// by name, agree on long batches in both directions, for both projectors.
    #[test]
    fn baseline_and_wide_kernels_agree() {
        if crate::testing::skip_without_instructions(KernelPath::wide_available(), "AVX2 + FMA") {
            return;
        }
        let thetas: Vec<f64> = [44.1f64, 0.0, 90.0, -37.7, 133.0]
            .iter()
            .map(|t| t.to_radians())
            .collect();
        for projector in [Projector::Linear, Projector::Footprint] {
            let table =
                SplatTable::<f64>::new(13, 11, 12, &thetas, FieldOfView::Full, projector, None)
                    .unwrap();
            let batch = 70;
            let x: Vec<f64> = random_vector(13 * 11 * batch, &mut seeded_rng(1));
            let y: Vec<f64> = random_vector(5 * 12 * batch, &mut seeded_rng(2));
            let mut scratch = vec![0.0; table.scratch_len(batch)];
            let mut run = |path: KernelPath| {
                let mut fwd = vec![0.0; y.len()];
                let mut adj = vec![0.0; x.len()];
                table.forward(path, &mut fwd, &x, batch, &mut scratch);
                table.adjoint(path, &mut adj, &y, batch, &mut scratch);
                (fwd, adj)
            };
            let wide = run(KernelPath::Wide);
            let baseline = run(KernelPath::Baseline);
            let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(u, v)| (u - v).abs() < 1e-12);
            assert!(
                close(&wide.0, &baseline.0),
                "{projector:?}: forward kernels differ"
            );
            assert!(
                close(&wide.1, &baseline.1),
                "{projector:?}: adjoint kernels differ"
            );
            assert!(wide.0.iter().any(|&v| v != 0.0));
        }
    }

    /// The table's per-lenslet weights equal the definition's, bit for bit, at angles from
    /// axis-aligned to beyond 45 degrees and at detector coordinates over many bins.
    #[test]
    fn lenslet_weights_equal_their_definition() {
        for deg in [0.0f64, 1e-9, 3.0, 20.0, 44.0, 45.0, 60.0, 97.0, -133.0] {
            let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
            for projector in [Projector::Linear, Projector::Footprint] {
                let weights = LensletWeights::new(projector, c, s);
                for i in 0..5000 {
                    let u = -3.0 + i as f64 * 0.013_7;
                    assert_eq!(
                        weights.weights(u),
                        pixel_weights(projector, u, c, s),
                        "{deg} deg, {projector:?}, u {u}"
                    );
                }
            }
        }
    }

    /// The trapezoid CDF against a midpoint-rule integral of the trapezoid's density (the
    /// normalised overlap of two centred boxes), at angles from axis-aligned to 45 degrees.
    #[test]
    fn trapezoid_cdf_integrates_its_density() {
        for deg in [0.0f64, 1e-9, 3.0, 20.0, 44.0, 45.0] {
            let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
            let (a, b) = (c.max(s), c.min(s));
            let density = |t: f64| {
                if b < 1e-7 * a {
                    return if t.abs() < a / 2.0 { 1.0 / a } else { 0.0 };
                }
                let overlap = ((t + b / 2.0).min(a / 2.0) - (t - b / 2.0).max(-a / 2.0)).max(0.0);
                overlap / (a * b)
            };
            let steps = 200_000;
            let (lo, hi) = (-1.0, 1.0);
            let h = (hi - lo) / steps as f64;
            let mut acc = 0.0;
            for k in 0..steps {
                let t = lo + (k as f64 + 0.5) * h;
                acc += density(t) * h;
                if k % 20_000 == 19_999 {
                    let f = trapezoid_cdf(t + h / 2.0, a, b);
                    assert!((f - acc).abs() < 1e-6, "{deg} deg at {t}: {f} vs {acc}");
                }
            }
        }
    }
}
