//! The light-cone transform (LCT) for confocal NLOS data: O'Toole, Lindell and Wetzstein,
//! "Confocal non-line-of-sight imaging based on the light-cone transform", Nature 555 (2018).
//!
//! For a confocal scan of a planar wall, with wall point `(x', y')`, round-trip time `t` and
//! `r = c t / 2`, the measurement is (up to the radiometric `1/r^4`)
//!
//! ```text
//! tau(x', y', t) = int rho(x, y, z) delta(2 sqrt((x'-x)^2 + (y'-y)^2 + z^2) - t c) / r^4 dx dy dz
//! ```
//!
//! Substituting `v = r^2` (squared time) and `u = z^2` turns this into a 3-D convolution,
//! `R_t{t^4 tau}(x', y', v) = (h * R_z{rho})(x', y', v)`, with the light cone
//! `h(x, y, v) = delta(4 s^2 (x^2 + y^2) - v)` (`s = width / range` in the normalised
//! coordinates of the code). The inverse is
//!
//! 1. scale by `z^2` (`z^4` for a diffuse object), `z = linspace(0, 1, M)` along time;
//! 2. resample time to squared time (`R_t`, an `M x M` averaging matrix, [`SquaredTimeResampling`]);
//! 3. pad to `2M x 2N x 2N`, Wiener-deconvolve with the light-cone PSF,
//!    `conj(H) / (|H|^2 + 1/snr)`, crop;
//! 4. resample squared depth back (`R_t^T`) and clamp at 0.
//!
//! Each step follows `cnlos_reconstruction.m` of the published code (`definePsf`,
//! `resamplingOperator`). The volume's depth axis is `linspace(0, range/2, M)` and its lateral
//! axes are the scan's `linspace(-width, width, N)`.

use clip_operators::physics::ROUNDED_SPEED_OF_LIGHT;
use num_complex::Complex;
use rayon::prelude::*;

use super::padded_fft::PaddedFft3;
use super::{ConfocalScan, NlosError, NlosVolume, ScanGeometry, VolumeGrid};

/// Parameters of [`LightConeTransform`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LctParams {
    /// The signal-to-noise ratio of the Wiener filter (published: 0.8; 0.08 for diffuse).
    pub snr: f64,
    /// Diffuse (Lambertian) object: scale by `z^4` instead of `z^2`.
    pub diffuse: bool,
}

impl Default for LctParams {
    fn default() -> Self {
        LctParams {
            snr: 0.8,
            diffuse: false,
        }
    }
}

/// MATLAB's `linspace(a, b, n)`: `a + i (b - a) / (n - 1)`, the last sample exactly `b`.
pub(crate) fn matlab_linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![b];
    }
    let mut v: Vec<f64> = (0..n)
        .map(|i| a + i as f64 * (b - a) / (n - 1) as f64)
        .collect();
    v[n - 1] = b;
    v
}

/// LCT's resampling of time `t` to squared time: the `M x M` matrix whose row `r` is the mean of
/// rows `r M .. (r + 1) M` of the `M^2 x M` matrix with `1 / sqrt(i)` at row `i` (1-based),
/// column `ceil(sqrt(i))` (`resamplingOperator` halves the rows `log2 M` times, which is this
/// mean when `M` is a power of two). Stored sparse, rows and columns.
#[derive(Debug, Clone)]
pub struct SquaredTimeResampling {
    m: usize,
    rows: Vec<Vec<(usize, f64)>>,
    columns: Vec<Vec<(usize, f64)>>,
}

impl SquaredTimeResampling {
    /// The resampling of `m` bins.
    pub fn new(m: usize) -> Self {
        let mut rows = vec![Vec::new(); m];
        let mut columns = vec![Vec::new(); m];
        for (r, row) in rows.iter_mut().enumerate() {
            for i in r * m + 1..=(r + 1) * m {
                let col = (i as f64).sqrt().ceil() as usize - 1;
                let w = 1.0 / (i as f64).sqrt() / m as f64;
                match row.last_mut() {
                    Some((c, acc)) if *c == col => *acc += w,
                    _ => row.push((col, w)),
                }
            }
            for &(c, w) in row.iter() {
                columns[c].push((r, w));
            }
        }
        SquaredTimeResampling { m, rows, columns }
    }

    /// `out = R x` (time to squared time) for one line of `m` samples.
    pub fn forward(&self, out: &mut [f64], x: &[f64]) {
        for (o, row) in out.iter_mut().zip(&self.rows) {
            *o = row.iter().map(|&(c, w)| w * x[c]).sum();
        }
    }

    /// `out = R^T y` (squared time back to time).
    pub fn transpose(&self, out: &mut [f64], y: &[f64]) {
        for (o, col) in out.iter_mut().zip(&self.columns) {
            *o = col.iter().map(|&(r, w)| w * y[r]).sum();
        }
    }

    /// The number of bins.
    pub fn len(&self) -> usize {
        self.m
    }

    /// Whether there are no bins.
    pub fn is_empty(&self) -> bool {
        self.m == 0
    }
}

/// The LCT of one scan geometry (`n x n` points, `m` bins, width, bin), with its Wiener filter
/// and resampling built once, so a series of scans (a video) pays for them once.
pub struct LightConeTransform {
    geometry: ScanGeometry,
    params: LctParams,
    resampling: SquaredTimeResampling,
    fft: PaddedFft3<f64>,
    /// `conj(H) / (|H|^2 + 1/snr)`, `[2m, 2n, 2n]` (frequency of time outermost), single precision.
    inverse_filter: Vec<Complex<f32>>,
}

impl std::fmt::Debug for LightConeTransform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LightConeTransform")
            .field("geometry", &self.geometry)
            .field("params", &self.params)
            .finish()
    }
}

impl LightConeTransform {
    /// The LCT for scans like `scan` (its size, width and bin).
    ///
    /// # Errors
    /// A Wiener SNR that is not positive and finite.
    pub fn for_scan(scan: &ConfocalScan, params: LctParams) -> Result<Self, NlosError> {
        if !(params.snr > 0.0 && params.snr.is_finite()) {
            return Err(NlosError::invalid(
                "snr",
                params.snr,
                "must be positive and finite",
            ));
        }
        let (n, m) = (scan.n, scan.nt);
        let slope = scan.half_width / scan.range_m();
        Ok(LightConeTransform {
            geometry: scan.geometry(),
            params,
            resampling: SquaredTimeResampling::new(m),
            fft: PaddedFft3::new(m, n),
            inverse_filter: light_cone_inverse_filter(n, m, slope, params.snr),
        })
    }

    /// The volume's grid: `z = linspace(0, range/2, m)`, `x, y = linspace(-width, width, n)`.
    pub fn grid(&self) -> VolumeGrid {
        confocal_grid(&self.geometry)
    }

    /// Reconstructs `scan`.
    ///
    /// The deconvolution runs in the index order of the published code, which works on the
    /// file's `dim1` (our `x` reversed, see [`ConfocalScan::read_lct_mat`]) and flips the result
    /// for display. Its PSF is centred half a sample off the origin (`linspace(-1, 1, 2N)` has no
    /// sample at 0), so the order matters at the level of one voxel; keeping it makes the result
    /// equal the published code's to rounding.
    ///
    /// # Errors
    /// A scan of another size, width or bin than this transform's.
    pub fn reconstruct(&self, scan: &ConfocalScan) -> Result<NlosVolume, NlosError> {
        self.geometry.check(scan, "LCT")?;
        let (n, m) = (self.geometry.n, self.geometry.nt);
        let n2 = 2 * n;
        let power = if self.params.diffuse { 4 } else { 2 };
        let z = matlab_linspace(0.0, 1.0, m);
        let weight: Vec<f64> = z.iter().map(|z| z.powi(power)).collect();
        // Steps 1-2: scale and resample each time series, into the [m, 2n, 2n] work array.
        let mut resampled = vec![0.0; n * n * m];
        resampled
            .par_chunks_mut(m)
            .zip(scan.data.par_chunks(m))
            .for_each_init(
                || vec![0.0; m],
                |scaled, (out, series)| {
                    for ((s, &v), &w) in scaled.iter_mut().zip(series).zip(&weight) {
                        *s = v * w;
                    }
                    self.resampling.forward(out, scaled);
                },
            );
        let mut work = vec![Complex::new(0.0, 0.0); self.fft.work_len()];
        work.par_chunks_mut(n2 * n2)
            .enumerate()
            .for_each(|(t, slab)| {
                for y in 0..n {
                    for x in 0..n {
                        // The published code's index order: x reversed (see `reconstruct`).
                        slab[y * n2 + (n - 1 - x)] =
                            Complex::new(resampled[(y * n + x) * m + t], 0.0);
                    }
                }
            });
        // Step 3: Wiener deconvolution.
        let slab = n2 * n2;
        let filter = &self.inverse_filter;
        self.fft.filter(&mut work, |ky, kx, line, _| {
            let at = ky * n2 + kx;
            for (kz, v) in line.iter_mut().enumerate() {
                let h = filter[kz * slab + at];
                *v *= Complex::new(f64::from(h.re), f64::from(h.im));
            }
        });
        // Step 4: back to linear depth, clamp.
        let scale = 1.0 / self.fft.padded_len() as f64;
        resampled
            .par_chunks_mut(m)
            .enumerate()
            .for_each(|(p, line)| {
                let (y, x) = (p / n, p % n);
                for (t, v) in line.iter_mut().enumerate() {
                    *v = work[t * slab + y * n2 + (n - 1 - x)].re * scale;
                }
            });
        let grid = self.grid();
        let mut values = vec![0.0; n * n * m];
        let columns: Vec<Vec<f64>> = resampled
            .par_chunks(m)
            .map(|line| {
                let mut out = vec![0.0; m];
                self.resampling.transpose(&mut out, line);
                out
            })
            .collect();
        for (p, col) in columns.iter().enumerate() {
            for (iz, &v) in col.iter().enumerate() {
                values[iz * n * n + p] = v.max(0.0);
            }
        }
        Ok(NlosVolume::new(grid, values))
    }
}

/// The grid of a confocal reconstruction: `z = linspace(0, range/2, m)`, `x, y =
/// linspace(-width, width, n)`.
pub(crate) fn confocal_grid(g: &ScanGeometry) -> VolumeGrid {
    let (n, m, half_width) = (g.n, g.nt, g.half_width);
    let range = m as f64 * ROUNDED_SPEED_OF_LIGHT * g.bin_s;
    let dxy = 2.0 * half_width / (n - 1) as f64;
    let dz = if m > 1 {
        0.5 * range / (m - 1) as f64
    } else {
        0.5 * range
    };
    VolumeGrid {
        dims: [m, n, n],
        origin: [-half_width, -half_width, 0.0],
        spacing: [dxy, dxy, dz],
    }
}

/// LCT with `params` on `scan` (builds the transform and applies it once).
///
/// # Errors
/// As [`LightConeTransform::for_scan`].
pub fn lct(scan: &ConfocalScan, params: LctParams) -> Result<NlosVolume, NlosError> {
    LightConeTransform::for_scan(scan, params)?.reconstruct(scan)
}

/// `conj(H) / (|H|^2 + 1/snr)` of LCT's light-cone PSF (`definePsf`) on `[2m, 2n, 2n]`:
/// `psf(z, y, x) = 1` where `|(4 s)^2 (x^2 + y^2) - z|` is smallest over `z` for each `(y, x)`,
/// with `z = linspace(0, 2, 2m)`, `x, y = linspace(-1, 1, 2n)`, normalised to unit 2-norm (so each
/// one becomes `1 / sqrt(count)`), circularly shifted by `n` along `x` and `y`.
///
/// The PSF has one (rarely two) non-zero per `(y, x)` column, so its transform along time is a
/// sum of a few phasors, computed directly; the `y, x` transforms follow slab by slab.
fn light_cone_inverse_filter(n: usize, m: usize, slope: f64, snr: f64) -> Vec<Complex<f32>> {
    let (n2, m2) = (2 * n, 2 * m);
    let zs = matlab_linspace(0.0, 2.0, m2);
    let xs = matlab_linspace(-1.0, 1.0, n2);
    let a = (4.0 * slope).powi(2);
    // Non-zeros of each shifted column: (shifted y, shifted x) -> z indices.
    let mut ones: Vec<Vec<usize>> = vec![Vec::new(); n2 * n2];
    let mut total = 0usize;
    for (y, &yv) in xs.iter().enumerate() {
        for (x, &xv) in xs.iter().enumerate() {
            let target = a * (xv * xv + yv * yv);
            let dist = |z: f64| (target - z).abs();
            let best = zs.iter().map(|&z| dist(z)).fold(f64::INFINITY, f64::min);
            let hits: Vec<usize> = (0..m2).filter(|&k| dist(zs[k]) == best).collect();
            total += hits.len();
            ones[((y + n) % n2) * n2 + (x + n) % n2] = hits;
        }
    }
    let value = 1.0 / (total as f64).sqrt();
    let twiddle: Vec<Complex<f64>> = (0..m2)
        .map(|k| Complex::from_polar(1.0, -2.0 * std::f64::consts::PI * k as f64 / m2 as f64))
        .collect();
    let mut planner = clip_operators::transforms::FftPlanner::<f64>::new();
    let fft = planner.forward(n2);
    let inv_snr = 1.0 / snr;
    let mut filter = vec![Complex::new(0.0f32, 0.0); m2 * n2 * n2];
    filter.par_chunks_mut(n2 * n2).enumerate().for_each_init(
        || {
            (
                vec![Complex::new(0.0, 0.0); n2 * n2],
                vec![Complex::new(0.0, 0.0); fft.scratch_len().max(n2)],
                vec![Complex::new(0.0, 0.0); n2 * n2],
            )
        },
        |(slab, scratch, columns), (kz, out)| {
            for (v, hits) in slab.iter_mut().zip(&ones) {
                *v = hits
                    .iter()
                    .map(|&z| twiddle[(kz * z) % m2] * value)
                    .sum::<Complex<f64>>();
            }
            fft.process_with_scratch(slab, scratch);
            for y in 0..n2 {
                for x in 0..n2 {
                    columns[x * n2 + y] = slab[y * n2 + x];
                }
            }
            fft.process_with_scratch(columns, scratch);
            for y in 0..n2 {
                for x in 0..n2 {
                    let h = columns[x * n2 + y];
                    let w = h.conj() / (h.norm_sqr() + inv_snr);
                    out[y * n2 + x] = Complex::new(w.re as f32, w.im as f32);
                }
            }
        },
    );
    filter
}
