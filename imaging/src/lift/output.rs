//! The wall cube on disk: `.npy` cube, JSON sidecar (schema [`WALL_CUBE_SCHEMA`]), and figures
//! (maximum-intensity projection, frame strip, animated PNG).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::io::{write_atomically, write_npy, write_png, ArrayData, ElementType, IoError};

use super::WallGeometry;
use crate::map_figure::map_figure;
use crate::plot::Figure;
use crate::ImagingError;

/// The schema of [`WallCubeSidecar`].
pub const WALL_CUBE_SCHEMA: &str = "clip-wall-cube/1";

/// Everything the NLOS step needs to use a wall cube, written as `wall_cube.json` beside
/// `wall_cube.npy`.
///
/// The cube is float32, C order, shape `[K, P, nt]`: pixel `(K, P)` (0-based) is MATLAB's
/// `nlos_data(K+1, P+1, :)` and sits at `grid_pos[K * P_count + P]` (MATLAB's
/// `grid_pos(:, K+1, P+1)`); time is the last, contiguous axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WallCubeSidecar {
    /// [`WALL_CUBE_SCHEMA`].
    pub schema: String,
    /// The raw file it was reconstructed from.
    pub source: String,
    /// The cube file, relative to the sidecar.
    pub cube_file: String,
    /// `[K, P, nt]`.
    pub shape: [usize; 3],
    /// The meaning of each axis.
    pub axes: [String; 3],
    /// `"float32"`.
    pub dtype: String,
    /// Values: LIFT's min/max normalisation of the cropped cube, in `[0, 1]`.
    pub values: String,
    /// The time-bin width, seconds (`None` when the data do not state it).
    pub dt_s: Option<f64>,
    /// `c dt`, metres per bin (LIFT's `DeltaT`), with `c = 3e8` m/s ([`clip_operators::physics::ROUNDED_SPEED_OF_LIGHT`]).
    pub c_dt_m: Option<f64>,
    /// Whether time is referenced to the wall (unwarped) or to the camera.
    pub time_reference: String,
    /// The rows of `image_t` (0-based) that are the cube's bins, `[first, step, count]`.
    pub time_rows: [usize; 3],
    /// The bins that were reconstructed, `[first, end)`, before the unwarp; the rest are zero.
    pub bins_solved: [usize; 2],
    /// Wall points `[x, y, z]` in metres, K-major (`grid_pos[K * P_count + P]`), when the file has
    /// a wall.
    pub grid_pos: Option<Vec<[f64; 3]>>,
    /// The camera position, metres.
    pub camera_pos: Option<[f64; 3]>,
    /// The laser spot on the wall, metres.
    pub laser_pos: Option<[f64; 3]>,
    /// LIFT's time-zero correction of the back-projection, bins.
    pub receive_delay_bins: Option<f64>,
    /// The unwarp's shift of each pixel (bins earlier), K-major, when unwarped.
    pub unwarp_shift_bins: Option<Vec<i64>>,
}

impl WallCubeSidecar {
    /// The sidecar of a `[side, side, nt]` cube written as `cube_file` beside it.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        source: &Path,
        cube_file: &str,
        side: usize,
        nt: usize,
        dt_s: Option<f64>,
        time_rows: [usize; 3],
        bins_solved: std::ops::Range<usize>,
        wall: Option<&WallGeometry>,
        unwarp_shift_bins: Option<Vec<i64>>,
    ) -> Self {
        WallCubeSidecar {
            schema: WALL_CUBE_SCHEMA.into(),
            source: source.display().to_string(),
            cube_file: cube_file.into(),
            shape: [side, side, nt],
            axes: [
                "K: wall image row (MATLAB's first index; grid_pos(:, K, P))".into(),
                "P: wall image column (MATLAB's second index)".into(),
                "t: time bin".into(),
            ],
            dtype: "float32".into(),
            values: "min/max normalised to [0, 1] over the cropped cube (LIFT norm1)".into(),
            dt_s,
            c_dt_m: dt_s.map(|d| d * clip_operators::physics::ROUNDED_SPEED_OF_LIGHT),
            time_reference: if unwarp_shift_bins.is_some() {
                "wall (unwarped: the camera-side path removed)".into()
            } else {
                "camera".into()
            },
            time_rows,
            bins_solved: [bins_solved.start, bins_solved.end],
            grid_pos: wall.map(|w| w.grid_pos.clone()),
            camera_pos: wall.map(|w| w.camera_pos),
            laser_pos: wall.map(|w| w.laser_pos),
            receive_delay_bins: wall.map(|w| w.receive_delay_bins),
            unwarp_shift_bins,
        }
    }
}

/// Writes a `[side, side, nt]` cube and its figures into a folder.
#[derive(Debug, Clone, Copy)]
pub struct WallCubeFiles<'a> {
    /// The cube, C order, time innermost.
    pub cube: &'a [f32],
    /// `K = P = side`.
    pub side: usize,
    /// Time bins.
    pub nt: usize,
}

impl WallCubeFiles<'_> {
    /// The maximum over time of each pixel, `[side, side]`.
    pub fn max_intensity_projection(&self) -> Vec<f64> {
        self.cube
            .chunks(self.nt)
            .map(|s| s.iter().fold(0.0f32, |a, &v| a.max(v)) as f64)
            .collect()
    }

    /// The total intensity of each bin.
    pub fn bin_energy(&self) -> Vec<f64> {
        let mut e = vec![0.0; self.nt];
        for s in self.cube.chunks(self.nt) {
            for (a, &v) in e.iter_mut().zip(s) {
                *a += v as f64;
            }
        }
        e
    }

    /// `count` bins evenly spread over the bins that hold 99 % of the energy (the 0.5 % and
    /// 99.5 % quantiles of the energy over time).
    pub fn frame_bins(&self, count: usize) -> Vec<usize> {
        let e = self.bin_energy();
        let total: f64 = e.iter().sum();
        let (mut lo, mut hi) = (0, self.nt.saturating_sub(1));
        if total > 0.0 {
            let mut acc = 0.0;
            let mut found_lo = false;
            for (t, &v) in e.iter().enumerate() {
                acc += v;
                if !found_lo && acc >= 0.005 * total {
                    lo = t;
                    found_lo = true;
                }
                if acc >= 0.995 * total {
                    hi = t;
                    break;
                }
            }
        }
        let count = count.max(1);
        (0..count)
            .map(|i| {
                if count == 1 {
                    (lo + hi) / 2
                } else {
                    lo + (hi - lo) * i / (count - 1)
                }
            })
            .collect()
    }

    /// Frame `t` as a `[side, side]` image.
    pub fn frame(&self, t: usize) -> Vec<f64> {
        self.cube
            .chunks(self.nt)
            .map(|s| s[t.min(self.nt - 1)] as f64)
            .collect()
    }

    /// Writes the cube as float32 `.npy` `[side, side, nt]`.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_cube(&self, path: &Path) -> Result<(), IoError> {
        let data = ArrayData::new(
            vec![self.side, self.side, self.nt],
            self.cube.iter().map(|&v| v as f64).collect(),
            ElementType::F32,
        )
        .ok_or_else(|| IoError::InvalidData {
            path: path.to_path_buf(),
            reason: "cube length does not match its shape".into(),
        })?;
        write_npy(path, &data)
    }

    /// Writes the maximum-intensity projection over time as an 8-bit PNG, scaled to its maximum.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_mip(&self, path: &Path) -> Result<(), IoError> {
        let mip = scaled(self.max_intensity_projection());
        write_png(
            path,
            &ArrayData::new(vec![self.side, self.side], mip, ElementType::U8).ok_or_else(|| {
                IoError::InvalidData {
                    path: path.to_path_buf(),
                    reason: "bad projection shape".into(),
                }
            })?,
        )
    }

    /// The scale of [`write_strip`](Self::write_strip): the 99.5th percentile of the values of
    /// `bins` (the largest when that is zero, 1 when all are): the brightest half percent of the
    /// pixels saturate, so that light spread over the wall is not drawn dark beside one hot
    /// pixel.
    pub fn strip_scale(&self, bins: &[usize]) -> f64 {
        let mut values: Vec<f64> = bins.iter().flat_map(|&t| self.frame(t)).collect();
        if values.is_empty() {
            return 1.0;
        }
        let k = ((values.len() - 1) as f64 * 0.995).round() as usize;
        let (_, &mut at, _) = values.select_nth_unstable_by(k, f64::total_cmp);
        let largest = values.iter().fold(0.0f64, |m, &v| m.max(v));
        if at > 0.0 {
            at
        } else if largest > 0.0 {
            largest
        } else {
            1.0
        }
    }

    /// Writes `bins` side by side as one figure: each frame a viridis panel with a colour bar, all
    /// on one scale from 0 to [`strip_scale`](Self::strip_scale), titled with its time after bin
    /// 0 (`dt_s` seconds per bin; the bin number when the time step is not known).
    ///
    /// # Errors
    /// `bins` is empty, the figure cannot be drawn, or the file cannot be written.
    pub fn write_strip(
        &self,
        path: &Path,
        bins: &[usize],
        dt_s: Option<f64>,
    ) -> Result<(), ImagingError> {
        let scale = self.strip_scale(bins);
        let panels = bins
            .iter()
            .map(|&t| {
                let title = match dt_s {
                    Some(dt) => format!("t = {:.0} ps (bin {t})", t as f64 * dt * 1e12),
                    None => format!("bin {t} (time step not given)"),
                };
                map_figure(
                    &self.frame(t),
                    None,
                    self.side,
                    self.side,
                    [0.0, scale],
                    &title,
                    "",
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Figure::side_by_side(&panels)?.write_png(path)?)
    }

    /// Writes bins `bins` as an animated PNG (APNG; a still image in viewers without APNG), each
    /// frame shown for `delay_ms`, looping, all on one scale, 8-bit grayscale.
    ///
    /// # Errors
    /// The file cannot be written, or `bins` is empty.
    pub fn write_animation(
        &self,
        path: &Path,
        bins: &[usize],
        delay_ms: u16,
    ) -> Result<(), IoError> {
        if bins.is_empty() {
            return Err(IoError::InvalidData {
                path: path.to_path_buf(),
                reason: "an animation needs at least one frame".into(),
            });
        }
        let frames: Vec<Vec<f64>> = bins.iter().map(|&t| self.frame(t)).collect();
        let peak = frames
            .iter()
            .flatten()
            .fold(0.0f64, |a, &v| a.max(v))
            .max(f64::MIN_POSITIVE);
        let side = u32::try_from(self.side).map_err(|_| IoError::InvalidData {
            path: path.to_path_buf(),
            reason: "too large".into(),
        })?;
        let frames: Vec<Vec<u8>> = frames
            .iter()
            .map(|f| {
                f.iter()
                    .map(|&v| ((v / peak).clamp(0.0, 1.0) * 255.0).round() as u8)
                    .collect()
            })
            .collect();
        write_atomically(path, |out| {
            let mut encoder = png::Encoder::new(out, side, side);
            encoder.set_color(png::ColorType::Grayscale);
            encoder.set_depth(png::BitDepth::Eight);
            let err = std::io::Error::other;
            encoder.set_animated(frames.len() as u32, 0).map_err(err)?;
            encoder.set_frame_delay(delay_ms, 1000).map_err(err)?;
            let mut writer = encoder.write_header().map_err(err)?;
            for f in &frames {
                writer.write_image_data(f).map_err(err)?;
            }
            writer.finish().map_err(err)
        })
    }

    /// Writes the sidecar as pretty JSON.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_sidecar(path: &Path, sidecar: &WallCubeSidecar) -> Result<(), IoError> {
        let text = serde_json::to_string_pretty(sidecar).map_err(|e| IoError::InvalidData {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        write_atomically(path, |out| out.write_all(text.as_bytes()))
    }
}

/// `v / max(v)` (zeros stay zeros).
fn scaled(v: Vec<f64>) -> Vec<f64> {
    let peak = v.iter().fold(0.0f64, |a, &x| a.max(x));
    if peak > 0.0 {
        v.into_iter().map(|x| x / peak).collect()
    } else {
        v
    }
}
