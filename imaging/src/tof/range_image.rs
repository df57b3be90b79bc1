//! [`range_image`]: the range and reflectance of every pixel of a transient cube.

use clip_operators::RealScalar;
use rayon::prelude::*;

use super::{sub_bin_peak, PeakInterpolation};
use crate::cameras::round_trip_range;
use crate::time_axis::TimeAxis;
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
    let bins: Vec<usize> = (0..nt).collect();
    range_image_of_bins(cube, [height, width], &bins, params)
}

/// [`range_image`] of a cube that holds only some bins of the time axis: slice `j` of each
/// pixel's line (`[height, width, bins.len()]`, time innermost) is bin `bins[j]`, `bins`
/// ascending, and the bins between are zero (what a gated reconstruction leaves out). The result
/// equals [`range_image`] of the full cube over `bins[0] ..= bins[last]` with zeros filled in:
/// each pixel's peak is placed on the zero-filled bins around its largest bin (the interpolation
/// reads at most `2 half_width + 1` bins either side), and `t0_s` is the time of bin 0 of the
/// axis, not of `bins[0]`.
///
/// # Errors
/// As [`range_image`], and `bins` empty or not strictly ascending.
pub fn range_image_of_bins<T: RealScalar>(
    cube: &[T],
    shape: [usize; 2],
    bins: &[usize],
    params: &RangeImageParams,
) -> Result<RangeImage, ImagingError> {
    let [height, width] = shape;
    let nt = bins.len();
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
    if bins.windows(2).any(|w| w[0] >= w[1]) {
        return Err(ImagingError::invalid(
            "bins",
            format!("{} bins", bins.len()),
            "must be strictly ascending",
        ));
    }
    TimeAxis::check_seconds(params.dt_s, params.t0_s)?;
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
    // Bins either side of the largest that the interpolation may read: the centroid's second
    // pass is centred up to `half_width` away and reads `half_width` further.
    let reach = match params.interpolation {
        PeakInterpolation::Centroid { half_width } => 2 * half_width + 1,
        _ => 1,
    };
    let returns: Vec<Option<(f64, f64)>> = cube
        .par_chunks_exact(nt)
        .map_init(Vec::new, |local, line| {
            pixel_return(line, bins, reach, params, local)
        })
        .collect();
    let pixels = height * width;
    let mut out = RangeImage {
        height,
        width,
        range_m: vec![0.0; pixels],
        energy: vec![0.0; pixels],
        reflectance: vec![0.0; pixels],
        returns: 0,
    };
    for (p, ret) in returns.into_iter().enumerate() {
        if let Some((r, e)) = ret {
            out.range_m[p] = r;
            out.energy[p] = e;
            out.reflectance[p] = e * r * r;
            out.returns += 1;
        }
    }
    Ok(out)
}

/// One pixel's `(range, energy)`, or `None` without a return: the peak of the zero-filled bins
/// within `reach` of its largest bin (`local` is scratch).
fn pixel_return<T: RealScalar>(
    line: &[T],
    bins: &[usize],
    reach: usize,
    params: &RangeImageParams,
    local: &mut Vec<f64>,
) -> Option<(f64, f64)> {
    // The largest bin above zero, the first of equals (as `sub_bin_peak` picks it).
    let mut best: Option<(usize, f64)> = None;
    let mut energy = 0.0;
    for (j, v) in line.iter().enumerate() {
        let v = v.to_f64_lossy();
        energy += v;
        if v > best.map_or(0.0, |b| b.1) {
            best = Some((j, v));
        }
    }
    let (j, _) = best?;
    let (first, last) = (bins[0], bins[bins.len() - 1]);
    let t = bins[j];
    let (lo, hi) = (t.saturating_sub(reach).max(first), (t + reach).min(last));
    local.clear();
    local.resize(hi - lo + 1, 0.0);
    let mut k = j;
    while bins[k] >= lo {
        local[bins[k] - lo] = line[k].to_f64_lossy();
        if k == 0 {
            break;
        }
        k -= 1;
    }
    for k in j + 1..bins.len() {
        if bins[k] > hi {
            break;
        }
        local[bins[k] - lo] = line[k].to_f64_lossy();
    }
    let peak = sub_bin_peak(local, params.interpolation)?;
    if peak.height < params.min_peak {
        return None;
    }
    let r = round_trip_range(params.t0_s + (lo as f64 + peak.position) * params.dt_s);
    (r.is_finite() && r > 0.0).then_some((r, energy))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a cube holding only some bins, every pixel's range is the peak of its zero-filled
    /// transient over the whole span (the per-pixel `sub_bin_peak` of the full line), for each
    /// interpolation, with gaps of 1 to 3 bins next to the peaks.
    #[test]
    fn a_cube_of_some_bins_gives_the_ranges_of_its_zero_filled_span() {
        let span = 120usize;
        // Bins kept: runs with gaps of 1, 2 and 3 bins.
        let bins: Vec<usize> = (0..span)
            .filter(|t| !matches!(t, 0..=4 | 31 | 50..=51 | 70..=72 | 100..=119))
            .collect();
        let pixels = 40usize;
        let mut full = vec![0.0f64; pixels * span];
        for p in 0..pixels {
            let centre = 20.0 + 1.9 * p as f64;
            for t in 0..span {
                let v = (-0.5 * ((t as f64 - centre) / 2.5).powi(2)).exp()
                    * (1.0 + 0.3 * (p as f64 * 0.7 + t as f64).sin());
                full[p * span + t] = if bins.contains(&t) { v } else { 0.0 };
            }
        }
        let compact: Vec<f64> = full
            .chunks_exact(span)
            .flat_map(|line| bins.iter().map(move |&t| line[t]))
            .collect();
        for interpolation in [
            PeakInterpolation::Nearest,
            PeakInterpolation::Parabolic,
            PeakInterpolation::Gaussian,
            PeakInterpolation::Centroid { half_width: 3 },
        ] {
            let params = RangeImageParams {
                dt_s: 4e-12,
                t0_s: 6.5e-9,
                min_peak: 0.0,
                interpolation,
            };
            let img = range_image_of_bins(&compact, [5, 8], &bins, &params).unwrap();
            for p in 0..pixels {
                // The span starts at bin 0 of the axis here, so t0 is the same.
                let line = &full[p * span..(p + 1) * span];
                let peak = sub_bin_peak(line, interpolation).unwrap();
                let r = round_trip_range(params.t0_s + peak.position * params.dt_s);
                assert!(
                    (img.range_m[p] - r).abs() < 1e-12,
                    "{interpolation:?}, pixel {p}: {} vs {r}",
                    img.range_m[p]
                );
                let e: f64 = line.iter().sum();
                assert!((img.energy[p] - e).abs() < 1e-12 * e);
            }
        }
        assert!(range_image_of_bins(
            &compact,
            [5, 8],
            &bins[..bins.len() - 1],
            &RangeImageParams::default()
        )
        .is_err());
        let mut unsorted = bins.clone();
        unsorted.swap(3, 4);
        assert!(
            range_image_of_bins(&compact, [5, 8], &unsorted, &RangeImageParams::default()).is_err()
        );
    }
    use clip_operators::physics::SPEED_OF_LIGHT;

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
