//! The Rayleigh-Sommerfeld step of the phasor-field methods: from the field on a planar
//! aperture to the hidden volume, frequency by frequency, by the angular spectrum.
//!
//! For frequency `j` (wavenumber `k_j` per metre of path, propagation wavenumber
//! `K = kappa k_j`) the aperture field `a_j` on the plane `z = z_a` reaches the slab at depth
//! `d = z - z_a` as
//!
//! ```text
//! U_j(x, y, d) = IDFT[ DFT[a_j](k) exp(i d kz) / kz ],   kz = sqrt(K^2 - |k|^2),
//! ```
//!
//! the evanescent components (`|k| >= K`) dropped and `kz` floored at `1e-3 K` (the grazing
//! components' `1 / kz` would otherwise blow up). The aperture is zero-padded to twice its size
//! (the DFT's product is then the linear convolution with the RSD kernel). A voxel is the
//! magnitude of the frequencies' sum with the laser leg's phase,
//! `I(v) = | sum_j exp(i k_j |l - v|) U_j(v) |` for a laser spot `l` (`1` for confocal data).
//!
//! The computation runs in single precision (the phases are reduced modulo `2 pi` in double
//! precision first). Frequencies are shared out among the threads, each accumulating its own
//! complex volume; depth by depth, `exp(i d kz)` and the laser leg `exp(i k_j |l - v|)` advance
//! by one multiplication (the depths are equally spaced and so are the frequencies), so no
//! sine is evaluated in the inner loops. The inverse 2-D DFTs are pruned: the first pass runs
//! only over the columns that hold propagating components, the second only over the rows of
//! the volume (the padding's half is not computed). Confocal data have no laser leg, so their
//! frequencies are summed before the inverse DFT: one transform per depth, not one per depth
//! and frequency.

use clip_operators::transforms::{FftPlan, FftPlanner};
use num_complex::Complex;
use rayon::prelude::*;

use clip_operators::ParameterError;

use super::{ApertureField, Illumination, NlosError, PhasorFieldParams, TimeAxis, VolumeGrid};

type C32 = Complex<f32>;

/// `exp(i phase)` in single precision, the phase reduced in double precision.
fn unit(phase: f64) -> C32 {
    let p = phase.rem_euclid(2.0 * std::f64::consts::PI) as f32;
    let (s, c) = p.sin_cos();
    C32::new(c, s)
}

/// The smallest `m >= n` of the form `2^a 3^b`: the lengths the planned FFTs transform fastest.
pub(super) fn smooth_len(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// `dst[c * rows + i] = src[offset + i * stride + cols[c]]` for `i < rows`: the columns `cols`
/// of a row-major array, gathered into contiguous lines. Eight rows at a time, so that the
/// cache lines of those rows serve every column before they are evicted.
pub(super) fn gather_columns<T: Copy>(
    src: &[T],
    offset: usize,
    stride: usize,
    rows: usize,
    cols: &[usize],
    dst: &mut [T],
) {
    const BLOCK: usize = 8;
    for r0 in (0..rows).step_by(BLOCK) {
        let r1 = (r0 + BLOCK).min(rows);
        for (c, &col) in cols.iter().enumerate() {
            let line = &mut dst[c * rows..(c + 1) * rows];
            for i in r0..r1 {
                line[i] = src[offset + i * stride + col];
            }
        }
    }
}

/// The wavenumbers `2 pi signed(i) / (n s)` of the DFT of `n` samples `s` metres apart, rad/m.
pub(super) fn wavenumbers(n: usize, s: f64) -> Vec<f64> {
    let two_pi = 2.0 * std::f64::consts::PI;
    (0..n)
        .map(|i| two_pi * signed(i, n) as f64 / (n as f64 * s))
        .collect()
}

/// The signed frequency of DFT index `i` of `n`: `i` below `n/2`, `i - n` from it.
pub(super) fn signed(i: usize, n: usize) -> i64 {
    if i < n.div_ceil(2) {
        i as i64
    } else {
        i as i64 - n as i64
    }
}

/// The padded transform size `[my, mx]` of an aperture of `[ny, nx]` samples.
pub(super) fn padded_dims([ny, nx]: [usize; 2]) -> [usize; 2] {
    [smooth_len(2 * ny), smooth_len(2 * nx)]
}

/// The RSD from `aperture` onto `grid` (its `x, y` the aperture's samples, its depths beyond
/// the aperture), for `kappa = 2` (confocal) or `1` with the laser at `laser`. With `modes`
/// (`[band][my * mx]`, the padded grid of [`padded_dims`]), those are the aperture's spectra and
/// its `field` is not read.
pub(super) fn rsd_volume(
    aperture: &ApertureField,
    modes: Option<&[C32]>,
    grid: &VolumeGrid,
    kappa: f64,
    laser: Option<[f64; 3]>,
) -> Vec<f64> {
    let [nz, ny, nx] = grid.dims;
    let [my, mx] = padded_dims([ny, nx]);
    let s = aperture.spacing;
    let step = grid.spacing[2];
    let first = grid.origin[2] - aperture.z;
    let nb = aperture.band.len();
    let mut planner = FftPlanner::<f32>::new();
    let fwd: [FftPlan<f32>; 2] = [planner.forward(mx), planner.forward(my)];
    let inv: [FftPlan<f32>; 2] = [planner.inverse(mx), planner.inverse(my)];
    let scratch_len = fwd
        .iter()
        .chain(&inv)
        .map(|f| f.scratch_len())
        .max()
        .unwrap_or(0);
    // The inverse DFT's 1 / (my mx) (the planned inverse is unnormalised).
    let norm = (my * mx) as f64;
    let (kxs, kys) = (wavenumbers(mx, s), wavenumbers(my, s));
    let Some(l) = laser else {
        return confocal_volume(
            aperture,
            modes,
            grid,
            kappa,
            &kxs,
            &kys,
            &fwd,
            &inv,
            scratch_len,
        );
    };
    // The laser leg's distance per voxel.
    let laser_leg: Vec<f64> = (0..grid.len())
        .into_par_iter()
        .map(|i| {
            let v = grid.position(i / (ny * nx), (i / nx) % ny, i % nx);
            ((v[0] - l[0]).powi(2) + (v[1] - l[1]).powi(2) + (v[2] - l[2]).powi(2)).sqrt()
        })
        .collect();
    // The frequencies in contiguous runs, one per task (the laser leg advances by one
    // multiplication from one frequency to the next).
    let tasks = rayon::current_num_threads().clamp(1, nb.max(1));
    let runs: Vec<std::ops::Range<usize>> = (0..tasks)
        .map(|t| t * nb / tasks..(t + 1) * nb / tasks)
        .filter(|r| !r.is_empty())
        .collect();
    let sums: Vec<Vec<C32>> = runs
        .into_par_iter()
        .map(|run| {
            // sum_j exp(i k_j r) U_j = exp(i k_first r) sum_j z^(j - first) U_j with
            // z = exp(i dk r): Horner's scheme, the run's frequencies taken from the last.
            let mut acc = vec![C32::new(0.0, 0.0); grid.len()];
            let dk = if run.len() > 1 {
                aperture.band[run.start + 1].wavenumber - aperture.band[run.start].wavenumber
            } else {
                0.0
            };
            let z: Vec<C32> = laser_leg.iter().map(|&d| unit(dk * d)).collect();
            let mut w = Work::new(my, mx, ny, scratch_len);
            for j in run.clone().rev() {
                let k = kappa * aperture.band[j].wavenumber;
                w.spectrum_of(aperture, modes, j, [my, mx], [ny, nx], &fwd);
                // Transposed `[ix][iy]`: (spectrum / kz) exp(i d kz) at the first depth and its
                // per-depth step, over each column's propagating rows `0..p` and `my - q..my`.
                w.columns = circle_columns(&kxs, &kys, k);
                w.half.fill(C32::new(0.0, 0.0));
                for &(ix, p, q) in &w.columns {
                    for iy in (0..p).chain(my - q..my) {
                        let kz = (k * k - kxs[ix] * kxs[ix] - kys[iy] * kys[iy])
                            .sqrt()
                            .max(1e-3 * k);
                        let t = ix * my + iy;
                        let a = w.padded[iy * mx + ix] / (kz * norm) as f32;
                        w.propagated[t] = a * unit(first * kz);
                        w.phase_step[t] = unit(step * kz);
                    }
                }
                for iz in 0..nz {
                    w.propagate_slab(my, mx, ny, &inv);
                    let slab = iz * ny * nx..(iz + 1) * ny * nx;
                    for ((a, o), z) in acc[slab.clone()].iter_mut().zip(&w.slab).zip(&z[slab]) {
                        *a = *a * z + o;
                    }
                }
            }
            let k0 = aperture.band[run.start].wavenumber;
            for (a, &d) in acc.iter_mut().zip(&laser_leg) {
                *a *= unit(k0 * d);
            }
            acc
        })
        .collect();
    let mut total = vec![0.0; grid.len()];
    total.par_iter_mut().enumerate().for_each(|(i, t)| {
        let sum: C32 = sums.iter().map(|s| s[i]).sum();
        *t = f64::from(sum.norm());
    });
    total
}

/// The columns of the padded grid that hold modes inside the circle `|k| < k`, with the counts
/// of their propagating rows at the start (`0..p`) and end (`my - q..my`).
fn circle_columns(kxs: &[f64], kys: &[f64], k: f64) -> Vec<(usize, usize, usize)> {
    let my = kys.len();
    let half = my.div_ceil(2);
    kxs.iter()
        .enumerate()
        .filter_map(|(ix, kx)| {
            let room = k * k - kx * kx;
            if room <= 0.0 {
                return None;
            }
            let p = kys[..half].iter().take_while(|ky| *ky * *ky < room).count();
            let q = kys[half..]
                .iter()
                .rev()
                .take_while(|ky| *ky * *ky < room)
                .count();
            Some((ix, p, q))
        })
        .collect()
}

/// Confocal data have no laser leg, so the frequencies' fields sum before the inverse DFT:
/// `sum_j IDFT[X_j] = IDFT[sum_j X_j]`, one transform per depth instead of one per depth and
/// frequency. Depths are shared out in runs; each run holds, per frequency and propagating
/// mode, the running `(spectrum / kz) exp(i d kz)` and its step.
#[allow(clippy::too_many_arguments)]
fn confocal_volume(
    aperture: &ApertureField,
    modes: Option<&[C32]>,
    grid: &VolumeGrid,
    kappa: f64,
    kxs: &[f64],
    kys: &[f64],
    fwd: &[FftPlan<f32>; 2],
    inv: &[FftPlan<f32>; 2],
    scratch_len: usize,
) -> Vec<f64> {
    let [nz, ny, nx] = grid.dims;
    let [my, mx] = [kys.len(), kxs.len()];
    let norm = (my * mx) as f64;
    let step = grid.spacing[2];
    let first = grid.origin[2] - aperture.z;
    // Per frequency: (transposed index, spectrum / (kz norm), kz, exp(i step kz)) of the
    // propagating modes.
    let entries: Vec<Vec<(usize, C32, f64, C32)>> = (0..aperture.band.len())
        .into_par_iter()
        .map_init(
            || Work::new(my, mx, ny, scratch_len),
            |w, j| {
                w.spectrum_of(aperture, modes, j, [my, mx], [ny, nx], fwd);
                let k = kappa * aperture.band[j].wavenumber;
                let mut e = Vec::new();
                for (ix, p, q) in circle_columns(kxs, kys, k) {
                    for iy in (0..p).chain(my - q..my) {
                        let kz = (k * k - kxs[ix] * kxs[ix] - kys[iy] * kys[iy])
                            .sqrt()
                            .max(1e-3 * k);
                        let a = w.padded[iy * mx + ix] / (kz * norm) as f32;
                        e.push((ix * my + iy, a, kz, unit(step * kz)));
                    }
                }
                e
            },
        )
        .collect();
    let k_max = kappa
        * aperture
            .band
            .iter()
            .map(|b| b.wavenumber)
            .fold(0.0, f64::max);
    let columns = circle_columns(kxs, kys, k_max);
    let runs = (2 * rayon::current_num_threads()).clamp(1, nz);
    let per_run = nz.div_ceil(runs);
    let mut values = vec![0.0; grid.len()];
    values
        .par_chunks_mut(per_run * ny * nx)
        .enumerate()
        .for_each(|(run, out)| {
            let d0 = first + (run * per_run) as f64 * step;
            let mut running: Vec<Vec<C32>> = entries
                .iter()
                .map(|e| e.iter().map(|&(_, a, kz, _)| a * unit(d0 * kz)).collect())
                .collect();
            let mut w = Work::new(my, mx, ny, scratch_len);
            w.nx = nx;
            w.slab.resize(ny * nx, C32::new(0.0, 0.0));
            w.columns.clone_from(&columns);
            w.phase_step.fill(C32::new(1.0, 0.0));
            for slab in out.chunks_mut(ny * nx) {
                w.propagated.fill(C32::new(0.0, 0.0));
                for (e, r) in entries.iter().zip(&mut running) {
                    for (&(t, _, _, s), u) in e.iter().zip(r.iter_mut()) {
                        w.propagated[t] += *u;
                        *u *= s;
                    }
                }
                w.propagate_slab(my, mx, ny, inv);
                for (o, v) in slab.iter_mut().zip(&w.slab) {
                    *o = f64::from(v.norm());
                }
            }
        });
    values
}

/// One task's buffers, sized once.
struct Work {
    /// The padded aperture's spectrum, `[iy][ix]`.
    padded: Vec<C32>,
    /// The propagating modes, transposed `[ix][iy]`: the running
    /// `(spectrum / kz) exp(i d kz)` and its per-depth step `exp(i step kz)`.
    propagated: Vec<C32>,
    phase_step: Vec<C32>,
    /// The columns holding propagating modes: `ix` and the counts of propagating rows at the
    /// start (`0..p`) and end (`my - q..my`) of the column.
    columns: Vec<(usize, usize, usize)>,
    /// The first pass's output, `[ix][iy < ny]`.
    half: Vec<C32>,
    /// The same, `[iy][ix]`, for the second pass.
    rows_major: Vec<C32>,
    /// `0..ny`.
    rows: Vec<usize>,
    line: Vec<C32>,
    /// One slab of the volume, `[iy][ix]` for `ix < nx`.
    slab: Vec<C32>,
    scratch: Vec<C32>,
    /// The volume's `nx`.
    nx: usize,
}

impl Work {
    fn new(my: usize, mx: usize, ny: usize, scratch: usize) -> Self {
        let zero = C32::new(0.0, 0.0);
        Work {
            padded: vec![zero; my * mx],
            propagated: vec![zero; my * mx],
            phase_step: vec![zero; my * mx],
            columns: Vec::new(),
            half: vec![zero; mx * ny],
            rows_major: vec![zero; mx * ny],
            rows: (0..ny).collect(),
            line: vec![zero; my.max(mx)],
            slab: Vec::new(),
            scratch: vec![zero; scratch],
            nx: 0,
        }
    }

    /// The padded spectrum of frequency `j`: `modes`' slice, or the DFT of the aperture field.
    fn spectrum_of(
        &mut self,
        aperture: &ApertureField,
        modes: Option<&[C32]>,
        j: usize,
        [my, mx]: [usize; 2],
        [ny, nx]: [usize; 2],
        fwd: &[FftPlan<f32>; 2],
    ) {
        match modes {
            Some(m) => {
                self.nx = nx;
                self.padded
                    .copy_from_slice(&m[j * my * mx..(j + 1) * my * mx]);
            }
            None => self.load_spectrum(aperture, j, [my, mx], fwd),
        }
        self.slab.resize(ny * nx, C32::new(0.0, 0.0));
    }

    /// The 2-D DFT of aperture frequency `j`, zero-padded to `[my, mx]`.
    fn load_spectrum(
        &mut self,
        aperture: &ApertureField,
        j: usize,
        [my, mx]: [usize; 2],
        fwd: &[FftPlan<f32>; 2],
    ) {
        let [ny, nx] = aperture.dims;
        self.nx = nx;
        self.slab.resize(ny * nx, C32::new(0.0, 0.0));
        self.padded.fill(C32::new(0.0, 0.0));
        let field = &aperture.field[j * ny * nx..(j + 1) * ny * nx];
        for (row, src) in self.padded.chunks_exact_mut(mx).zip(field.chunks_exact(nx)) {
            for (d, s) in row.iter_mut().zip(src) {
                *d = C32::new(s.re as f32, s.im as f32);
            }
            fwd[0].process_with_scratch(row, &mut self.scratch);
        }
        for ix in 0..mx {
            for iy in 0..my {
                self.line[iy] = self.padded[iy * mx + ix];
            }
            fwd[1].process_with_scratch(&mut self.line[..my], &mut self.scratch);
            for iy in 0..my {
                self.padded[iy * mx + ix] = self.line[iy];
            }
        }
    }

    /// One depth: `slab = IDFT[spectrum exp(i d kz)]` on the volume's rows and columns, then
    /// the phase advanced to the next depth.
    fn propagate_slab(&mut self, my: usize, mx: usize, ny: usize, inv: &[FftPlan<f32>; 2]) {
        let nx = self.nx;
        for &(ix, p, q) in &self.columns {
            let line = &mut self.line[..my];
            line.fill(C32::new(0.0, 0.0));
            for range in [ix * my..ix * my + p, (ix + 1) * my - q..(ix + 1) * my] {
                let first = range.start - ix * my;
                for ((l, u), st) in line[first..first + range.len()]
                    .iter_mut()
                    .zip(&mut self.propagated[range.clone()])
                    .zip(&self.phase_step[range])
                {
                    *l = *u;
                    *u *= st;
                }
            }
            inv[1].process_with_scratch(line, &mut self.scratch);
            self.half[ix * ny..(ix + 1) * ny].copy_from_slice(&line[..ny]);
        }
        gather_columns(&self.half, 0, ny, mx, &self.rows, &mut self.rows_major);
        for (iy, row) in self.rows_major.chunks_exact_mut(mx).enumerate() {
            inv[0].process_with_scratch(row, &mut self.scratch);
            self.slab[iy * nx..(iy + 1) * nx].copy_from_slice(&row[..nx]);
        }
    }
}

/// The volume's grid for the RSD from `aperture`: its `x, y` the aperture's, its depths those
/// of `params` (default: from one step beyond `nearest_z`, the wall's far side, to half the
/// longest path of `time`).
pub(super) fn rsd_grid(
    aperture: &ApertureField,
    params: &PhasorFieldParams,
    time: &TimeAxis,
    nearest_z: f64,
) -> Result<VolumeGrid, NlosError> {
    let [ny, nx] = aperture.dims;
    let step = params.depth_step_m.unwrap_or(aperture.spacing);
    ParameterError::positive("depth step", step)?;
    let depths = match &params.depth_m {
        Some(r) => r.clone(),
        None => {
            let (z0, z1) = (nearest_z + step, 0.5 * time.path_window().end);
            if z1 <= z0 {
                return Err(NlosError::invalid(
                    "time window",
                    format!("{:?} m", time.path_window()),
                    "no path in the window reaches beyond the wall",
                ));
            }
            z0..z1
        }
    };
    if !(depths.end > depths.start && depths.start > aperture.z) {
        return Err(NlosError::invalid(
            "depth range",
            format!("{depths:?} m"),
            format!(
                "must be non-empty and beyond the aperture at z = {} m",
                aperture.z
            ),
        ));
    }
    let nz = ((depths.end - depths.start) / step).floor() as usize + 1;
    VolumeGrid::new(
        [nz, ny, nx],
        [aperture.origin[0], aperture.origin[1], depths.start],
        [aperture.spacing, aperture.spacing, step],
    )
}

/// `kappa` and the laser of `illumination`.
pub(super) fn propagation(illumination: Illumination) -> (f64, Option<[f64; 3]>) {
    match illumination {
        Illumination::Confocal => (2.0, None),
        Illumination::Spot { position, .. } => (1.0, Some(position)),
    }
}
