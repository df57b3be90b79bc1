//! f-k (Stolt) migration for confocal NLOS data: Lindell, Wetzstein and O'Toole, "Wave-based
//! non-line-of-sight imaging using fast f-k migration", ACM Trans. Graph. 38(4) (2019).
//!
//! The confocal measurement is treated as a wave field `psi(x, y, z = 0, t)` recorded at the
//! wall and emitted by the hidden scene at `t = 0` with speed `c/2` (the exploding reflector).
//! In the Fourier domain `(kx, ky, f)` of the recording, the field at `t = 0` is its spectrum
//! re-indexed by the dispersion relation, Stolt's interpolation:
//!
//! ```text
//! Phi(kx, ky, kz) = [kz > 0] |kz| / sqrt(a^2 (kx^2 + ky^2) + kz^2) Psi(kx, ky, sqrt(a^2 (kx^2 + ky^2) + kz^2))
//! ```
//!
//! with the frequencies normalised to `[-1, 1)` and `a = N range / (4 M width)`. The steps:
//! `sqrt(z^2 data)` (`z = linspace(0, 1, M)`), zero-pad to `2M x 2N x 2N`, 3-D FFT, the
//! interpolation above (linear along `kz`, zero outside the grid), inverse FFT, `|.|^2`, crop.
//! They are those of the published code and of the peer (`../shared/peers`, workload `fk`),
//! whose output this module reproduces with [`FkMigration::with_end_taper`]`(0)`.
//!
//! **The end of the record.** The weighted data `sqrt(z^2 data)` stop abruptly at the last bin
//! `t = M - 1` (then the zero padding). On a noisy scan the noise floor is a positive ramp after
//! the clip at zero and the square root (`E[sqrt(max(0, n))] > 0` for zero-mean read noise,
//! times `z`), the same at every wall point, so the lateral-DC plane `kx = ky = 0` carries a
//! step at `t = M`. There Stolt's map is the identity, and keeping `kz > 0` only makes the
//! result the analytic signal, whose envelope `|.|^2` peaks at a step (the Hilbert transform of
//! a step has a logarithmic singularity): a bright sheet in the last depth bins. On `s_u` with
//! Poisson noise at a tenth of its counts and a read noise of 5 photons per 4 ps bin, it is the
//! brightest voxel of the volume (1.07 times the object's maximum). The published code hides
//! it by zeroing its last 11 depth bins before display; here the record ends in a raised-cosine
//! taper over its last `M / 32` bins (16 of 512), applied to the weighted data, which removes
//! the step itself: the same scan's last bin falls to 0.26 of the object's maximum and the
//! brightest voxel is the S's. On the clean scan the display-window MIP changes by a
//! correlation of 2e-5 (`imaging/tests/authors_reference.rs` measures both).

use num_complex::Complex;
use rayon::prelude::*;

use super::lct::{confocal_grid, matlab_linspace};
use super::padded_fft::PaddedFft3;
use super::{ConfocalScan, NlosError, NlosVolume, ScanGeometry};

/// f-k migration of one scan geometry, planned once (the FFT plans).
pub struct FkMigration {
    geometry: ScanGeometry,
    fft: PaddedFft3<f64>,
    end_taper_bins: usize,
}

impl std::fmt::Debug for FkMigration {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FkMigration")
            .field("geometry", &self.geometry)
            .field("end_taper_bins", &self.end_taper_bins)
            .finish()
    }
}

/// The normalised frequency of index `k` of a length-`len` DFT (`fftshift` order `-1 .. 1`):
/// `k / (len/2)` below `len/2`, `(k - len) / (len/2)` above.
fn frequency(k: usize, len: usize) -> f64 {
    let h = len / 2;
    if k < h {
        k as f64 / h as f64
    } else {
        (k as f64 - len as f64) / h as f64
    }
}

/// The raised-cosine weight of bin `j` (0-based) of a taper over `len` bins: from just below 1
/// down to 0 at the last bin, `(1 + cos(pi (j + 1) / len)) / 2`.
fn taper_weight(j: usize, len: usize) -> f64 {
    0.5 * (1.0 + (std::f64::consts::PI * (j + 1) as f64 / len as f64).cos())
}

impl FkMigration {
    /// Bins of the record-end taper for records of `m` bins: `m / 32` (16 of 512).
    pub fn default_end_taper_bins(m: usize) -> usize {
        m / 32
    }

    /// The migration for scans like `scan`, with the default record-end taper (see the module
    /// documentation).
    pub fn for_scan(scan: &ConfocalScan) -> Self {
        FkMigration {
            geometry: scan.geometry(),
            fft: PaddedFft3::new(scan.nt, scan.n),
            end_taper_bins: Self::default_end_taper_bins(scan.nt),
        }
    }

    /// The same migration with the record's last `bins` bins tapered (at most the record); `0`
    /// is the published code's abrupt end, which reproduces it and the peer exactly.
    #[must_use]
    pub fn with_end_taper(mut self, bins: usize) -> Self {
        self.end_taper_bins = bins.min(self.geometry.nt);
        self
    }

    /// Bins of the record-end taper.
    pub fn end_taper_bins(&self) -> usize {
        self.end_taper_bins
    }

    /// Migrates `scan`; the volume is on the LCT grid (`z = linspace(0, range/2, m)`).
    ///
    /// # Errors
    /// A scan of another geometry than this migration's.
    pub fn reconstruct(&self, scan: &ConfocalScan) -> Result<NlosVolume, NlosError> {
        self.geometry.check(scan, "migration")?;
        let (n, m) = (self.geometry.n, self.geometry.nt);
        let (n2, m2) = (2 * n, 2 * m);
        let z = matlab_linspace(0.0, 1.0, m);
        let taper_start = m - self.end_taper_bins;
        let weight = |t: usize| {
            let w = z[t] * z[t];
            if t < taper_start {
                w
            } else {
                let r = taper_weight(t - taper_start, self.end_taper_bins);
                w * r * r
            }
        };
        let mut work = vec![Complex::new(0.0, 0.0); self.fft.work_len()];
        work.par_chunks_mut(n2 * n2)
            .enumerate()
            .for_each(|(t, slab)| {
                let w = weight(t);
                for y in 0..n {
                    for x in 0..n {
                        let v = scan.data[(y * n + x) * m + t].max(0.0);
                        slab[y * n2 + x] = Complex::new((v * w).sqrt(), 0.0);
                    }
                }
            });
        let range = scan.range_m();
        let a = n as f64 * range / (m as f64 * self.geometry.half_width * 4.0);
        let a2 = a * a;
        self.fft.filter(&mut work, |ky, kx, line, source| {
            source.copy_from_slice(line);
            let (fy, fx) = (frequency(ky, n2), frequency(kx, n2));
            let lateral = a2 * (fx * fx + fy * fy);
            for (kz, v) in line.iter_mut().enumerate() {
                let fz = frequency(kz, m2);
                if fz <= 0.0 {
                    *v = Complex::new(0.0, 0.0);
                    continue;
                }
                let zq = (lateral + fz * fz).sqrt();
                // Fractional index on the fftshift-ed grid (-M .. M-1)/M, then back to DFT order:
                // shifted index s is DFT index s - M (zq > 0, so s > M).
                let zi = (zq + 1.0) * m as f64;
                let i0 = zi.floor() as usize;
                let value = if i0 + 1 < m2 {
                    let w = zi - i0 as f64;
                    source[i0 - m] * (1.0 - w) + source[i0 + 1 - m] * w
                } else if zi == (m2 - 1) as f64 {
                    source[m2 - 1 - m]
                } else {
                    Complex::new(0.0, 0.0)
                };
                *v = value * (fz.abs() / zq.max(1e-6));
            }
        });
        let scale = 1.0 / self.fft.padded_len() as f64;
        let slab = n2 * n2;
        let mut values = vec![0.0; m * n * n];
        values
            .par_chunks_mut(n * n)
            .enumerate()
            .for_each(|(t, out)| {
                for y in 0..n {
                    for x in 0..n {
                        out[y * n + x] = (work[t * slab + y * n2 + x] * scale).norm_sqr();
                    }
                }
            });
        Ok(NlosVolume::new(confocal_grid(&self.geometry), values))
    }
}

/// f-k migration of `scan` with the default record-end taper (plans and applies once).
///
/// # Errors
/// As [`FkMigration::reconstruct`].
pub fn fk_migration(scan: &ConfocalScan) -> Result<NlosVolume, NlosError> {
    FkMigration::for_scan(scan).reconstruct(scan)
}
