//! Cutting the rectified streak image into the lenslets' sub-images ("bands") and resampling each
//! to the common width, as LIFT's `fx_LIFT_ReconVOL.m` does.

use rayon::prelude::*;

use crate::polyphase_resample::{FilterDesign, PolyphaseResampler};

use super::{LiftCalibration, LiftError};

/// MATLAB's `round` (halves away from zero), which `f64::round` is.
fn matlab_round(v: f64) -> f64 {
    v.round()
}

/// One lenslet's band: columns `centre - half ..= centre + half - 1` (1-based, rectified image).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Band {
    /// The centre column, `round(sub_img_cnt_k)`, 1-based.
    pub centre: i64,
    /// Half the band width: `floor(Reg_Size / (2 cos(90 - Angle_k)))`, made even.
    pub half: usize,
}

impl Band {
    /// The first column, 1-based.
    pub fn first_column(&self) -> i64 {
        self.centre - self.half as i64
    }
}

/// The bands of every lenslet and the common width `N_img` they are resampled to.
///
/// With `theta_k = 90 - Angle_k` (LIFT's rotation angle), a lenslet at `theta_k` spreads the
/// `Reg_Size`-pixel image over `Reg_Size / cos(theta_k)` slit pixels, so its band is
/// `2 half_k` columns, `half_k = floor(Reg_Size / (2 cos theta_k))` (plus one when odd), and is
/// resampled to `N_img = 2 round(Reg_Size / 2)` samples: every lenslet's line then has the
/// image's pixel pitch.
#[derive(Debug, Clone, PartialEq)]
pub struct BandLayout {
    /// One band per lenslet.
    pub bands: Vec<Band>,
    /// `N_img`: samples per resampled band (and the reconstructed image's size).
    pub n_img: usize,
    /// Whether the bands are resampled (`RESAMPLE`); if not, each band is the `N_img + 1` columns
    /// `centre - N_img/2 ..= centre + N_img/2`, cut to `N_img` (LIFT's code keeps the extra one
    /// and would fail; this reader drops the last column).
    pub resample: bool,
}

impl BandLayout {
    /// The layout for `calibration` with sub-image centres `centres` (1-based columns; LIFT uses
    /// `sub_img_cnt`, or a column of `cntx_depth` for the light-in-flight data).
    ///
    /// # Errors
    /// [`LiftError::Parameter`] when `centres` does not have one entry per lenslet or is not finite.
    pub fn new(calibration: &LiftCalibration, centres: &[f64]) -> Result<Self, LiftError> {
        if centres.len() != calibration.angles_deg.len() {
            return Err(LiftError::parameter(
                "sub-image centres",
                centres.len(),
                format!("need one per lenslet ({})", calibration.angles_deg.len()),
            ));
        }
        let reg = calibration.region_size as f64;
        let n_img = 2 * matlab_round(reg / 2.0) as usize;
        let mut bands = Vec::with_capacity(centres.len());
        for (&c, &angle) in centres.iter().zip(&calibration.angles_deg) {
            if !c.is_finite() {
                return Err(LiftError::parameter(
                    "sub-image centre",
                    c,
                    "must be finite",
                ));
            }
            let theta = (90.0 - angle).to_radians();
            let mut half = (0.5 * reg / theta.cos()).floor() as usize;
            if half % 2 == 1 {
                half += 1;
            }
            bands.push(Band {
                centre: matlab_round(c) as i64,
                half,
            });
        }
        Ok(BandLayout {
            bands,
            n_img,
            resample: calibration.resample,
        })
    }

    /// The measurement `b[k, u, t]` (row-major `[lenslets, N_img, rows.len()]`, time innermost:
    /// the range layout of the per-time-bin lenslet model) from a rectified, normalised image
    /// `[n_rows, cols]`, over the time rows `rows`. Columns outside the image read as zero (LIFT
    /// pads 100 zero columns on each side for the same reason).
    ///
    /// # Errors
    /// [`LiftError::Parameter`] when a band's resampling filter cannot be designed.
    pub fn measure(
        &self,
        image: &[f64],
        cols: usize,
        rows: &[usize],
        design: FilterDesign,
    ) -> Result<Vec<f64>, LiftError> {
        let nt = rows.len();
        let n = self.n_img;
        let mut b = vec![0.0; self.bands.len() * n * nt];
        for (k, band) in self.bands.iter().enumerate() {
            let width = if self.resample { 2 * band.half } else { n };
            let first = if self.resample {
                band.first_column() - 1
            } else {
                band.centre - 1 - (n / 2) as i64
            };
            let resampler = if self.resample {
                Some(
                    PolyphaseResampler::between_lengths(width, n, design)
                        .map_err(|e| LiftError::parameter("band width", width, e))?,
                )
            } else {
                None
            };
            // [t][u] for this lenslet, then transposed into b[k][u][t].
            let mut lines = vec![0.0; nt * n];
            lines.par_chunks_mut(n).zip(rows.par_iter()).for_each_init(
                || vec![0.0; width],
                |cut, (line, &r)| {
                    for (i, v) in cut.iter_mut().enumerate() {
                        let c = first + i as i64;
                        *v = if c >= 0 && (c as usize) < cols {
                            image[r * cols + c as usize]
                        } else {
                            0.0
                        };
                    }
                    match &resampler {
                        Some(rs) => rs.apply(cut, line),
                        None => line.copy_from_slice(&cut[..n]),
                    }
                },
            );
            let block = &mut b[k * n * nt..(k + 1) * n * nt];
            for (t, line) in lines.chunks(n).enumerate() {
                for (u, &v) in line.iter().enumerate() {
                    block[u * nt + t] = v;
                }
            }
        }
        Ok(b)
    }
}

/// LIFT's `norm1` of the zero-padded single-precision image: the image is rounded to `f32`, then
/// `(x - min) / (max - min)` with the minimum taken over the image **and** its zero padding
/// (`min(0, min x)`).
///
/// # Errors
/// [`LiftError::Parameter`] when the image is constant (the normalisation would divide by zero).
pub fn normalise_like_lift(image: &mut [f64]) -> Result<(), LiftError> {
    let mut lo = 0.0f64;
    let mut hi = 0.0f64;
    for v in image.iter_mut() {
        *v = *v as f32 as f64;
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return Err(LiftError::parameter(
            "streak image",
            format!("min {lo}, max {hi}"),
            "is constant: nothing to reconstruct",
        ));
    }
    let s = 1.0 / (hi - lo);
    image.par_iter_mut().for_each(|v| *v = (*v - lo) * s);
    Ok(())
}
