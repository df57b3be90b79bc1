//! Phasor-field reconstruction by Rayleigh-Sommerfeld diffraction (RSD) from a planar virtual
//! aperture (Liu et al., Nature 572 (2019); Liu, Bauer, Velten, "Phasor field diffraction based
//! reconstruction for fast non-line-of-sight imaging systems", Nat. Commun. 11 (2020)), and the
//! CLIP paper's hybrid for arbitrary walls: the wall's field migrated to a virtual plane first.
//!
//! The phasor field at wall point `p` is the transient filtered by the [`VirtualWave`]; in the
//! frequency domain (DFT bin `j`, wavenumber `k_j` per metre of path) it is
//! `P_j(p) = w_j h_j(p) exp(-i k_j d0)` (`h_j` the DFT of the series, `w_j` the wave's Gaussian
//! weight, `d0` the path of bin 0). A voxel `v` is the magnitude of the field sent back into the
//! scene:
//!
//! ```text
//! I(v) = | sum_j exp(i k_j r_l(v)) sum_p P_j(p) exp(i kappa_j |p - v|) / |p - v| |
//! ```
//!
//! with `kappa_j = k_j` and `r_l = |l - v|` for a laser spot `l`, or `kappa_j = 2 k_j` and
//! `r_l = 0` for confocal data (the light goes out and back along `|p - v|`). On a planar
//! aperture the inner sum is, for each depth `d` and frequency, a 2-D convolution, computed by
//! FFT with the angular spectrum of the RSD kernel, `exp(i d kz) / kz`,
//! `kz = sqrt(kappa^2 - kx^2 - ky^2)` (evanescent components dropped): `O(F D N^2 log N)` for `F`
//! frequencies, `D` depths and `N^2` aperture samples.
//!
//! A wall that is not a regular plane is first migrated to a virtual plane `z = z_a` behind it,
//! frequency by frequency in `O(F N_a N_w)` (the paper's time-domain migration in `O(N^4)`):
//!
//! ```text
//! P_j(q) = sum_p P_j(p) exp(-i kappa_j |p - q|) / |p - q|
//! ```
//!
//! (the wave continued backwards through the wall; by stationary phase, the RSD from the plane
//! then puts each voxel's contribution where the direct sum over the wall would).

use std::sync::Arc;

use clip_operators::ParameterError;
use num_complex::Complex;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};

use super::{
    BandBin, Illumination, NlosError, NlosVolume, RelayWall, TimeAxis, VirtualWave, VolumeGrid,
};

/// Parameters of [`phasor_field`] and [`hybrid_phasor_field`] (the default: LIFT's wave, the
/// aperture at a quarter wavelength, depths from the time window).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PhasorFieldParams {
    /// The virtual wave.
    pub wave: VirtualWave,
    /// The sampling of the virtual aperture (hybrid) and of the volume's `x, y`, metres
    /// (`None`: a quarter of the wavelength).
    pub aperture_spacing_m: Option<f64>,
    /// The depths `z` to reconstruct, metres (`None`: from just in front of the wall to half the
    /// longest path of the time window).
    pub depth_m: Option<std::ops::Range<f64>>,
    /// The depth step, metres (`None`: the aperture spacing).
    pub depth_step_m: Option<f64>,
}

/// A planar aperture parallel to `z = 0` carrying the phasor field, frequency by frequency.
#[derive(Debug, Clone)]
pub struct ApertureField {
    /// The plane's `z`, metres.
    pub z: f64,
    /// The `[x, y]` of sample `(0, 0)`.
    pub origin: [f64; 2],
    /// The sample spacing, metres.
    pub spacing: f64,
    /// `[ny, nx]` samples.
    pub dims: [usize; 2],
    /// The kept frequencies.
    pub band: Vec<BandBin>,
    /// `field[j * ny * nx + iy * nx + ix]`.
    pub field: Vec<Complex<f64>>,
}

/// The band-limited spectra `P_j(p)` of the transient `data` (`[points, bins]`), `[points][band]`.
fn wall_spectra(data: &[f64], time: &TimeAxis, band: &[BandBin]) -> Vec<Complex<f64>> {
    let nt = time.bins;
    let points = data.len() / nt;
    let fft: Arc<dyn Fft<f64>> = FftPlanner::new().plan_fft_forward(nt);
    let mut per_point = vec![Complex::new(0.0, 0.0); points * band.len()];
    per_point
        .par_chunks_mut(band.len())
        .zip(data.par_chunks(nt))
        .for_each_init(
            || {
                (
                    vec![Complex::new(0.0, 0.0); nt],
                    vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()],
                )
            },
            |(buf, scratch), (out, series)| {
                for (b, &v) in buf.iter_mut().zip(series) {
                    *b = Complex::new(v, 0.0);
                }
                fft.process_with_scratch(buf, scratch);
                for (o, bb) in out.iter_mut().zip(band) {
                    *o = buf[bb.bin]
                        * bb.weight
                        * Complex::from_polar(1.0, -bb.wavenumber * time.first_path_m);
                }
            },
        );
    per_point
}

/// `[points][band]` to `[band][points]`.
fn band_major(per_point: &[Complex<f64>], bands: usize) -> Vec<Complex<f64>> {
    let points = per_point.len() / bands;
    let mut out = vec![Complex::new(0.0, 0.0); per_point.len()];
    for p in 0..points {
        for j in 0..bands {
            out[j * points + p] = per_point[p * bands + j];
        }
    }
    out
}

/// The transient cut to the bins that hold signal (any point non-zero), widened by the wave's
/// envelope (4 standard deviations) on each side and then to twice that length (zeros against
/// the DFT's wrap-around): a shorter window has fewer frequencies in the wave's band, and the
/// cut bins are zero, so nothing is lost.
fn signal_window(data: &[f64], time: &TimeAxis, wave: &VirtualWave) -> (Vec<f64>, TimeAxis) {
    let nt = time.bins;
    let mut first = nt;
    let mut last = 0;
    for series in data.chunks_exact(nt) {
        if let Some(f) = series.iter().position(|&v| v != 0.0) {
            first = first.min(f);
            last = last.max(series.iter().rposition(|&v| v != 0.0).unwrap_or(f));
        }
    }
    if first > last {
        return (data.to_vec(), *time);
    }
    let pad = (4.0 * wave.sigma_m() / time.bin_m).ceil() as usize;
    let a = first.saturating_sub(pad);
    // Twice the signal's length: the DFT is circular, and a voxel whose path falls outside a
    // tight window would see the far end of the signal wrapped round.
    let b = (a + 2 * (last + 1 + pad - a)).min(nt);
    if b - a >= nt {
        return (data.to_vec(), *time);
    }
    let mut cut = Vec::with_capacity(data.len() / nt * (b - a));
    for series in data.chunks_exact(nt) {
        cut.extend_from_slice(&series[a..b]);
    }
    let axis = TimeAxis {
        bins: b - a,
        bin_m: time.bin_m,
        first_path_m: time.first_path_m + a as f64 * time.bin_m,
    };
    (cut, axis)
}

fn propagation_factor(illumination: Illumination) -> f64 {
    match illumination {
        Illumination::Confocal => 2.0,
        Illumination::Spot { .. } => 1.0,
    }
}

/// Checks `data` and returns the wave's band of its signal window with the spectra there,
/// `[points][band]`: the first steps of both [`phasor_field`] and [`hybrid_phasor_field`].
fn band_spectra(
    data: &[f64],
    points: usize,
    time: &TimeAxis,
    wave: &VirtualWave,
) -> Result<(Vec<BandBin>, Vec<Complex<f64>>), NlosError> {
    check_data(data, points, time)?;
    let (data, cut) = signal_window(data, time, wave);
    let band = wave.band(cut.bins, cut.bin_m)?;
    let spectra = wall_spectra(&data, &cut, &band);
    Ok((band, spectra))
}

fn check_data(data: &[f64], points: usize, time: &TimeAxis) -> Result<(), NlosError> {
    if data.len() != points * time.bins {
        return Err(NlosError::invalid(
            "transient",
            data.len(),
            format!(
                "must hold wall points x bins = {points} x {} values",
                time.bins
            ),
        ));
    }
    if let Some(i) = data.iter().position(|v| !v.is_finite()) {
        return Err(NlosError::invalid(
            "transient",
            format!("index {i}"),
            "must be finite",
        ));
    }
    Ok(())
}

/// The RSD reconstruction from a planar wall sampled on a regular grid (the planar
/// [`RelayWall`]s and confocal scans): the wall is the aperture.
///
/// # Errors
/// A wall that is not a regular grid on a plane `z = const`, data of the wrong length, a
/// wave outside the time window's band, or an empty depth range.
pub fn phasor_field(
    data: &[f64],
    wall: &RelayWall,
    illumination: Illumination,
    time: &TimeAxis,
    params: &PhasorFieldParams,
) -> Result<NlosVolume, NlosError> {
    let Some([ny, nx]) = wall.grid() else {
        return Err(NlosError::invalid(
            "wall",
            "a point list",
            "the RSD needs a regular planar grid; use the hybrid",
        ));
    };
    let pts = wall.points();
    let z = pts[0][2];
    let spacing = if nx > 1 { pts[1][0] - pts[0][0] } else { 0.0 };
    let regular = spacing > 0.0
        && pts.iter().enumerate().all(|(i, p)| {
            let (iy, ix) = (i / nx, i % nx);
            (p[2] - z).abs() < 1e-9
                && (p[0] - pts[0][0] - ix as f64 * spacing).abs() < 1e-6 * spacing
                && (p[1] - pts[0][1] - iy as f64 * spacing).abs() < 1e-6 * spacing
        });
    if !regular {
        return Err(NlosError::invalid(
            "wall",
            "not a regular plane",
            "the RSD needs a regular grid on z = const with equal spacing; use the hybrid",
        ));
    }
    let (band, spectra) = band_spectra(data, wall.len(), time, &params.wave)?;
    let field = band_major(&spectra, band.len());
    let aperture = ApertureField {
        z,
        origin: [pts[0][0], pts[0][1]],
        spacing,
        dims: [ny, nx],
        band,
        field,
    };
    reconstruct_from_aperture(&aperture, illumination, time, params)
}

/// The CLIP paper's hybrid for any wall (curved, disconnected, measured): the field migrated
/// to a virtual plane behind the wall, then the RSD.
///
/// # Errors
/// As [`phasor_field`], except that any wall is accepted.
pub fn hybrid_phasor_field(
    data: &[f64],
    wall: &RelayWall,
    illumination: Illumination,
    time: &TimeAxis,
    params: &PhasorFieldParams,
) -> Result<NlosVolume, NlosError> {
    let (band, spectra) = band_spectra(data, wall.len(), time, &params.wave)?;
    let spacing = params
        .aperture_spacing_m
        .unwrap_or(params.wave.wavelength_m / 4.0);
    ParameterError::positive("aperture spacing", spacing)?;
    let b = wall.bounds();
    let margin = 0.05;
    let z = b[2][0] - margin;
    let count = |lo: f64, hi: f64| ((hi - lo) / spacing).ceil() as usize + 1;
    let origin = [b[0][0] - margin, b[1][0] - margin];
    let dims = [
        count(origin[1], b[1][1] + margin),
        count(origin[0], b[0][1] + margin),
    ];
    if dims[0] * dims[1] > 512 * 512 {
        return Err(NlosError::invalid(
            "aperture spacing",
            spacing,
            format!("gives a {dims:?} virtual plane; use a larger spacing"),
        ));
    }
    let kappa = propagation_factor(illumination);
    let points = wall.points();
    let nq = dims[0] * dims[1];
    let nb = band.len();
    // Uniform band: k_j = k_0 + j dk, so exp(-i kappa k_j r) follows by one rotation per bin.
    let k0 = band[0].wavenumber;
    let dk = if nb > 1 { band[1].wavenumber - k0 } else { 0.0 };
    let mut plane = vec![Complex::new(0.0, 0.0); nb * nq];
    let migrated: Vec<Vec<Complex<f64>>> = (0..nq)
        .into_par_iter()
        .map(|q| {
            let (iy, ix) = (q / dims[1], q % dims[1]);
            let qp = [
                origin[0] + ix as f64 * spacing,
                origin[1] + iy as f64 * spacing,
                z,
            ];
            let mut acc = vec![Complex::new(0.0, 0.0); nb];
            for (p, pp) in points.iter().enumerate() {
                let r =
                    ((pp[0] - qp[0]).powi(2) + (pp[1] - qp[1]).powi(2) + (pp[2] - qp[2]).powi(2))
                        .sqrt()
                        .max(1e-9);
                let mut phase = Complex::from_polar(1.0 / r, -kappa * k0 * r);
                let step = Complex::from_polar(1.0, -kappa * dk * r);
                for (a, s) in acc.iter_mut().zip(&spectra[p * nb..(p + 1) * nb]) {
                    *a += s * phase;
                    phase *= step;
                }
            }
            acc
        })
        .collect();
    for (q, acc) in migrated.iter().enumerate() {
        for (j, &v) in acc.iter().enumerate() {
            plane[j * nq + q] = v;
        }
    }
    let aperture = ApertureField {
        z,
        origin,
        spacing,
        dims,
        band,
        field: plane,
    };
    let mut p = params.clone();
    // The depths default from the wall, not from the virtual plane behind it.
    if p.depth_m.is_none() {
        p.depth_m = Some(default_depths(b[2][1] + spacing, time)?);
    }
    reconstruct_from_aperture(&aperture, illumination, time, &p)
}

fn default_depths(z0: f64, time: &TimeAxis) -> Result<std::ops::Range<f64>, NlosError> {
    let z1 = 0.5 * time.path_window().end;
    if z1 <= z0 {
        return Err(NlosError::invalid(
            "time window",
            format!("{:?} m", time.path_window()),
            "no path in the window reaches beyond the wall",
        ));
    }
    Ok(z0..z1)
}

/// The RSD from `aperture` onto the depths of `params` (the volume's `x, y` are the aperture's).
///
/// # Errors
/// An empty depth range or a depth step that is not positive.
pub fn reconstruct_from_aperture(
    aperture: &ApertureField,
    illumination: Illumination,
    time: &TimeAxis,
    params: &PhasorFieldParams,
) -> Result<NlosVolume, NlosError> {
    let [ny, nx] = aperture.dims;
    let step = params.depth_step_m.unwrap_or(aperture.spacing);
    ParameterError::positive("depth step", step)?;
    let depths = match &params.depth_m {
        Some(r) => r.clone(),
        None => default_depths(aperture.z + step, time)?,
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
    let grid = VolumeGrid::new(
        [nz, ny, nx],
        [aperture.origin[0], aperture.origin[1], depths.start],
        [aperture.spacing, aperture.spacing, step],
    )?;
    let (my, mx) = (
        clip_operators::transforms::fast_len(2 * ny),
        clip_operators::transforms::fast_len(2 * nx),
    );
    let mut planner = FftPlanner::<f64>::new();
    let (fy, fx) = (planner.plan_fft_forward(my), planner.plan_fft_forward(mx));
    let (iy_, ix_) = (planner.plan_fft_inverse(my), planner.plan_fft_inverse(mx));
    let kappa = propagation_factor(illumination);
    let nb = aperture.band.len();
    // The aperture's 2-D spectra, one per frequency.
    let spectra: Vec<Vec<Complex<f64>>> = (0..nb)
        .into_par_iter()
        .map(|j| {
            let mut buf = vec![Complex::new(0.0, 0.0); my * mx];
            for y in 0..ny {
                buf[y * mx..y * mx + nx].copy_from_slice(
                    &aperture.field[j * ny * nx + y * nx..j * ny * nx + (y + 1) * nx],
                );
            }
            Fft2Work::new(my, fy.as_ref(), fx.as_ref()).transform(
                &mut buf,
                my,
                mx,
                fy.as_ref(),
                fx.as_ref(),
            );
            buf
        })
        .collect();
    let two_pi = 2.0 * std::f64::consts::PI;
    let kxs: Vec<f64> = (0..mx)
        .map(|i| two_pi * signed(i, mx) / (mx as f64 * aperture.spacing))
        .collect();
    let kys: Vec<f64> = (0..my)
        .map(|i| two_pi * signed(i, my) / (my as f64 * aperture.spacing))
        .collect();
    let laser = match illumination {
        Illumination::Spot { position, .. } => Some(position),
        Illumination::Confocal => None,
    };
    let mut values = vec![0.0; grid.len()];
    values
        .par_chunks_mut(ny * nx)
        .enumerate()
        .for_each(|(iz, slab)| {
            let zv = grid.origin[2] + iz as f64 * step;
            let d = zv - aperture.z;
            let mut acc = vec![Complex::new(0.0, 0.0); ny * nx];
            let mut buf = vec![Complex::new(0.0, 0.0); my * mx];
            let mut work = Fft2Work::new(my, iy_.as_ref(), ix_.as_ref());
            // The laser leg of each voxel of the slab: the same for every frequency.
            let laser_leg: Option<Vec<f64>> = laser.map(|l| {
                (0..ny * nx)
                    .map(|i| {
                        let v = grid.position(iz, i / nx, i % nx);
                        ((v[0] - l[0]).powi(2) + (v[1] - l[1]).powi(2) + (v[2] - l[2]).powi(2))
                            .sqrt()
                    })
                    .collect()
            });
            for (j, spec) in spectra.iter().enumerate() {
                let k = kappa * aperture.band[j].wavenumber;
                for (y, ky) in kys.iter().enumerate() {
                    for (x, kx) in kxs.iter().enumerate() {
                        let kz2 = k * k - kx * kx - ky * ky;
                        buf[y * mx + x] = if kz2 > 0.0 {
                            let kz = kz2.sqrt().max(1e-3 * k);
                            spec[y * mx + x] * Complex::from_polar(1.0 / kz, d * kz)
                        } else {
                            Complex::new(0.0, 0.0)
                        };
                    }
                }
                work.transform(&mut buf, my, mx, iy_.as_ref(), ix_.as_ref());
                let kl = aperture.band[j].wavenumber;
                for y in 0..ny {
                    for x in 0..nx {
                        let phase = match &laser_leg {
                            Some(rl) => Complex::from_polar(1.0, kl * rl[y * nx + x]),
                            None => Complex::new(1.0, 0.0),
                        };
                        acc[y * nx + x] += buf[y * mx + x] * phase;
                    }
                }
            }
            for (o, a) in slab.iter_mut().zip(&acc) {
                *o = a.norm();
            }
        });
    Ok(NlosVolume::new(grid, values))
}

/// The signed index of DFT bin `i` of `n`: `i` below `n/2`, `i - n` from it.
fn signed(i: usize, n: usize) -> f64 {
    if i < n.div_ceil(2) {
        i as f64
    } else {
        i as f64 - n as f64
    }
}

/// The scratch of in-place 2-D transforms of `[my, mx]` arrays, sized once per task.
struct Fft2Work {
    scratch: Vec<Complex<f64>>,
    column: Vec<Complex<f64>>,
}

impl Fft2Work {
    fn new(my: usize, fy: &dyn Fft<f64>, fx: &dyn Fft<f64>) -> Self {
        let len = fx
            .get_inplace_scratch_len()
            .max(fy.get_inplace_scratch_len());
        Fft2Work {
            scratch: vec![Complex::new(0.0, 0.0); len],
            column: vec![Complex::new(0.0, 0.0); my],
        }
    }

    /// Transforms `buf` in place (rows, then columns).
    fn transform(
        &mut self,
        buf: &mut [Complex<f64>],
        my: usize,
        mx: usize,
        fy: &dyn Fft<f64>,
        fx: &dyn Fft<f64>,
    ) {
        fx.process_with_scratch(buf, &mut self.scratch);
        for x in 0..mx {
            for y in 0..my {
                self.column[y] = buf[y * mx + x];
            }
            fy.process_with_scratch(&mut self.column, &mut self.scratch);
            for y in 0..my {
                buf[y * mx + x] = self.column[y];
            }
        }
    }
}
