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
//! A wall that is not a regular plane (curved, disconnected, measured) is first migrated to a
//! virtual plane `z = z_a` at its back: by Weyl's plane-wave expansion of the spherical wave,
//! the same sum is, for every voxel beyond the wall, the RSD from that plane of the angular
//! spectrum
//!
//! ```text
//! A_j(k) = sum_p P_j(p) exp(-i k . p_xy) exp(-i kz (z_p - z_a)),
//! ```
//!
//! which the `spectral_migration` module computes straight on the RSD's padded frequency grid
//! by a non-uniform FFT, the depths of the points separated by a low-rank expansion: about
//! `O(F (N_w R w^2 + R N^2 log N))` for `N_w` wall points and rank `R` (13 for LIFT's 15 cm deep
//! wall), against `O(F N^2 N_w)` point by point on the plane (the CLIP paper's time-domain
//! migration, `O(N^4)`). The result equals the definition above to the sampling of the
//! frequency grid (the tests measure 6 % of the brightest voxel against the direct sum, 3 % for
//! the RSD on a planar wall), with `O(N^3)` memory (the complex volume per thread).
//!
//! The RSD itself, and how it is computed, is described in the `rsd` module.

use clip_operators::transforms::{FftPlan, FftPlanner};
use clip_operators::ParameterError;
use num_complex::Complex;
use rayon::prelude::*;

use super::rsd::{padded_dims, propagation, rsd_grid, rsd_volume, smooth_len};
use super::spectral_migration::{migrated_spectra, VirtualPlane};
use super::{BandBin, Illumination, NlosError, NlosVolume, RelayWall, TimeAxis, VirtualWave};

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

/// The band-limited spectra `P_j(p)` of the transient `data` (`[points, bins]`), `[points][band]`,
/// from bins `window.start..window.end` of each series zero-padded to `cut.bins`.
fn wall_spectra(
    data: &[f64],
    bins: usize,
    window: std::ops::Range<usize>,
    cut: &TimeAxis,
    band: &[BandBin],
) -> Vec<Complex<f64>> {
    let n = cut.bins;
    let points = data.len() / bins;
    let fft: FftPlan<f64> = FftPlanner::new().forward(n);
    let shift: Vec<Complex<f64>> = band
        .iter()
        .map(|bb| bb.weight * Complex::from_polar(1.0, -bb.wavenumber * cut.first_path_m()))
        .collect();
    let mut per_point = vec![Complex::new(0.0, 0.0); points * band.len()];
    per_point
        .par_chunks_mut(band.len())
        .zip(data.par_chunks(bins))
        .for_each_init(
            || {
                (
                    vec![Complex::new(0.0, 0.0); n],
                    vec![Complex::new(0.0, 0.0); fft.scratch_len()],
                )
            },
            |(buf, scratch), (out, series)| {
                buf.fill(Complex::new(0.0, 0.0));
                for (b, &v) in buf.iter_mut().zip(&series[window.clone()]) {
                    *b = Complex::new(v, 0.0);
                }
                fft.process_with_scratch(buf, scratch);
                for ((o, bb), sh) in out.iter_mut().zip(band).zip(&shift) {
                    *o = buf[bb.bin] * sh;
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

/// The bins that hold signal (any point non-zero), widened by the wave's envelope (4 standard
/// deviations) on each side and then to twice that length (zeros against the DFT's
/// wrap-around), and the time axis of that window zero-padded to a length of the form
/// `2^a 3^b`: a shorter window has fewer frequencies in the wave's band, and the cut bins are
/// zero, so nothing is lost.
fn signal_window(
    data: &[f64],
    time: &TimeAxis,
    wave: &VirtualWave,
) -> (std::ops::Range<usize>, TimeAxis) {
    let nt = time.bins;
    let mut first = nt;
    let mut last = 0;
    for series in data.chunks_exact(nt) {
        if let Some(f) = series.iter().position(|&v| v != 0.0) {
            first = first.min(f);
            last = last.max(series.iter().rposition(|&v| v != 0.0).unwrap_or(f));
        }
    }
    let (a, b) = if first > last {
        (0, nt)
    } else {
        let pad = (4.0 * wave.sigma_m() / time.bin_m()).ceil() as usize;
        let a = first.saturating_sub(pad);
        // Twice the signal's length: the DFT is circular, and a voxel whose path falls outside
        // a tight window would see the far end of the signal wrapped round.
        let b = (a + 2 * (last + 1 + pad - a)).min(nt);
        if b - a >= nt {
            (0, nt)
        } else {
            (a, b)
        }
    };
    let axis = time.window(a, smooth_len(b - a));
    (a..b, axis)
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
    let (window, cut) = signal_window(data, time, wave);
    let band = wave.band(cut.bins, cut.bin_m())?;
    let spectra = wall_spectra(data, time.bins, window, &cut, &band);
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
    // The margin keeps what the wall sends sideways (a point `delta` in front of the plane
    // spreads over about `delta` there) from wrapping round the plane's periodic spectrum.
    let margin = (2.0 * spacing).max(0.5 * (b[2][1] - b[2][0]));
    let z = b[2][0];
    let count = |lo: f64, hi: f64| smooth_len(((hi - lo) / spacing).ceil() as usize + 1);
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
    let plane = VirtualPlane { z, origin, spacing };
    let (kappa, laser) = propagation(illumination);
    let modes = migrated_spectra(
        &spectra,
        wall.points(),
        &band,
        kappa,
        &plane,
        padded_dims(dims),
    )?;
    // The plane's field is not formed: the RSD starts from its spectra.
    let aperture = ApertureField {
        z,
        origin,
        spacing,
        dims,
        band,
        field: Vec::new(),
    };
    // The depths default from the wall's far side, not from the virtual plane at its back.
    let grid = rsd_grid(&aperture, params, time, b[2][1])?;
    let values = rsd_volume(&aperture, Some(&modes), &grid, kappa, laser);
    Ok(NlosVolume::new(grid, values))
}

/// The RSD from `aperture` onto the depths of `params` (the volume's `x, y` are the aperture's;
/// the computation is described in the `rsd` module).
///
/// # Errors
/// An empty depth range or a depth step that is not positive.
pub fn reconstruct_from_aperture(
    aperture: &ApertureField,
    illumination: Illumination,
    time: &TimeAxis,
    params: &PhasorFieldParams,
) -> Result<NlosVolume, NlosError> {
    let grid = rsd_grid(aperture, params, time, aperture.z)?;
    let (kappa, laser) = propagation(illumination);
    let values = rsd_volume(aperture, None, &grid, kappa, laser);
    Ok(NlosVolume::new(grid, values))
}
