//! [`range_image`]: the range and reflectance of every pixel of a transient cube.

use clip_operators::RealScalar;

use super::{sub_bin_peak, PeakInterpolation};
use crate::cameras::round_trip_range;
use crate::ImagingError;

/// Settings of [`range_image`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeImageParams {
    /// The width of a time bin, seconds.
    pub dt_s: f64,
    /// The time of bin 0's centre after the pulse left, seconds (the sensor's delay).
    pub t0_s: f64,
    /// A pixel whose largest bin holds less is reported without a return.
    pub min_peak: f64,
    /// How the peak is placed between bins.
    pub interpolation: PeakInterpolation,
}

impl Default for RangeImageParams {
    /// ToF-CLIP's streak camera: 2 ps bins (1016 over about 2 ns), `t0 = 0`, any positive peak,
    /// Gaussian (log-parabolic) interpolation.
    fn default() -> Self {
        RangeImageParams {
            dt_s: 2e-12,
            t0_s: 0.0,
            min_peak: 0.0,
            interpolation: PeakInterpolation::Gaussian,
        }
    }
}

/// Range and reflectance images, row-major `[height, width]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeImage {
    /// Image height (rows).
    pub height: usize,
    /// Image width (columns).
    pub width: usize,
    /// Range in metres along each pixel's ray, `r = c (t0 + p dt) / 2` at the sub-bin peak `p`;
    /// `0` where there is no return (what [`range_image_to_points`] skips).
    ///
    /// [`range_image_to_points`]: crate::cameras::range_image_to_points
    pub range_m: Vec<f64>,
    /// The return's energy, `sum_t h(t)` (the transient's units), `0` without a return.
    pub energy: Vec<f64>,
    /// The energy with the `1/r^2` fall-off compensated, `energy r^2` (the units of energy times
    /// square metres): proportional to the surface's reflectance times its cosine factor.
    pub reflectance: Vec<f64>,
    /// How many pixels have a return.
    pub returns: usize,
}

/// The range and reflectance of every pixel of `cube` (`[height, width, nt]`, time innermost).
///
/// # Errors
/// A cube that is not `height x width x nt` (or empty), a value that is not finite (its index
/// named), `dt_s` not positive and finite, `t0_s` not finite, `min_peak` negative or not finite.
pub fn range_image<T: RealScalar>(
    cube: &[T],
    shape: [usize; 3],
    params: &RangeImageParams,
) -> Result<RangeImage, ImagingError> {
    let [height, width, nt] = shape;
    let n = height
        .checked_mul(width)
        .and_then(|p| p.checked_mul(nt))
        .filter(|&n| n > 0);
    if n != Some(cube.len()) {
        return Err(ImagingError::invalid(
            "transient cube",
            format!("{} values", cube.len()),
            format!("must be height x width x bins = {height} x {width} x {nt}, not empty"),
        ));
    }
    super::check_time_axis(params.dt_s, params.t0_s)?;
    if !(params.min_peak.is_finite() && params.min_peak >= 0.0) {
        return Err(ImagingError::invalid(
            "min_peak",
            params.min_peak,
            "must be finite and non-negative",
        ));
    }
    if let Some(i) = cube.iter().position(|v| !v.to_f64_lossy().is_finite()) {
        return Err(ImagingError::invalid(
            "transient cube",
            format!("{} at index {i}", cube[i].to_f64_lossy()),
            "must be finite",
        ));
    }
    let pixels = height * width;
    let mut out = RangeImage {
        height,
        width,
        range_m: vec![0.0; pixels],
        energy: vec![0.0; pixels],
        reflectance: vec![0.0; pixels],
        returns: 0,
    };
    let mut h = vec![0.0f64; nt];
    for (p, line) in cube.chunks_exact(nt).enumerate() {
        for (o, v) in h.iter_mut().zip(line) {
            *o = v.to_f64_lossy();
        }
        let Some(peak) = sub_bin_peak(&h, params.interpolation) else {
            continue;
        };
        if peak.height < params.min_peak {
            continue;
        }
        let r = round_trip_range(params.t0_s + peak.position * params.dt_s);
        if r.is_nan() || r <= 0.0 {
            continue;
        }
        let e: f64 = h.iter().sum();
        out.range_m[p] = r;
        out.energy[p] = e;
        out.reflectance[p] = e * r * r;
        out.returns += 1;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cameras::SPEED_OF_LIGHT;

    #[test]
    fn gaussian_returns_give_their_ranges_and_compensated_reflectance() {
        let (h, w, nt) = (3usize, 4usize, 200usize);
        let params = RangeImageParams {
            dt_s: 5e-12,
            t0_s: 9.8e-9,
            min_peak: 0.05,
            ..RangeImageParams::default()
        };
        let mut cube = vec![0.0f32; h * w * nt];
        let mut truth = Vec::new();
        for p in 0..h * w {
            let r = 1.5 + 0.0011 * p as f64 * 7.0; // metres
            let albedo = 0.5 + 0.1 * p as f64;
            let t = 2.0 * r / SPEED_OF_LIGHT;
            let centre = (t - params.t0_s) / params.dt_s;
            let amp = albedo / (r * r);
            for k in 0..nt {
                let v = amp * (-0.5 * ((k as f64 - centre) / 3.0).powi(2)).exp();
                cube[p * nt + k] = v as f32;
            }
            truth.push((r, albedo));
        }
        // Pixel 5: no signal.
        cube[5 * nt..6 * nt].iter_mut().for_each(|v| *v = 0.0);
        let img = range_image(&cube, [h, w, nt], &params).unwrap();
        assert_eq!(img.returns, 11);
        assert_eq!(img.range_m[5], 0.0);
        let first = img.reflectance[0];
        for (p, &(r, albedo)) in truth.iter().enumerate().filter(|(p, _)| *p != 5) {
            // f32 samples: the peak to about 1e-4 bins, 1e-4 * c dt / 2 = 0.08 um.
            assert!(
                (img.range_m[p] - r).abs() < 1e-6,
                "pixel {p}: {} vs {r}",
                img.range_m[p]
            );
            // energy r^2 is proportional to the albedo (the pulse's sum is the same for all).
            let ratio = img.reflectance[p] / first / (albedo / truth[0].1);
            assert!((ratio - 1.0).abs() < 1e-5, "pixel {p}: {ratio}");
        }
        // Below min_peak: no return.
        let strict = RangeImageParams {
            min_peak: 1.0,
            ..params
        };
        assert_eq!(range_image(&cube, [h, w, nt], &strict).unwrap().returns, 0);
    }

    #[test]
    fn bad_cubes_and_parameters_are_errors() {
        let p = RangeImageParams::default();
        assert!(range_image(&[0.0f64; 5], [1, 2, 3], &p).is_err());
        assert!(range_image::<f64>(&[], [0, 2, 3], &p).is_err());
        let mut c = vec![0.0f64; 6];
        c[4] = f64::NAN;
        let e = range_image(&c, [1, 2, 3], &p).unwrap_err();
        assert!(e.to_string().contains("index 4"), "{e}");
        let c = vec![0.0f64; 6];
        for bad in [
            RangeImageParams { dt_s: 0.0, ..p },
            RangeImageParams {
                t0_s: f64::INFINITY,
                ..p
            },
            RangeImageParams {
                min_peak: -1.0,
                ..p
            },
        ] {
            assert!(range_image(&c, [1, 2, 3], &bad).is_err());
        }
    }
}
