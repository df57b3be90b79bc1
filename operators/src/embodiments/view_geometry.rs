//! [`ViewGeometry`]: from scene depth to the per-view disparity that the shears `B_k(d)` apply.

use crate::OperatorError;

/// The geometry of an `l`-view light-field camera: view `k` sits at baseline offset
/// `b_k = (b_y, b_x)` metres from the reference viewpoint, all views share the focal length `f`
/// (lens to sensor, metres) and the pixel pitch `p` (metres), and the camera is focused at
/// distance `d_f` (metres; `f64::INFINITY` for a rig aligned at infinity).
///
/// A point at depth `d` projects through a pinhole at lateral offset `b` to sensor position
/// `f (X - b) / d`, so relative to the reference view its image moves by `-f b / d`; the views are
/// aligned (zero disparity) at the focus distance. The shear of view `k` for refocusing at `d`, in
/// pixels (row, column):
///
/// ```text
/// delta_k(d) = -(f / p) b_k (1/d - 1/d_f)
/// ```
///
/// It vanishes at `d = d_f`, is linear in `1/d` (the slope is the view's disparity per dioptre
/// `-(f/p) b_k`), and tends to `(f/p) b_k / d_f` as `d -> inf`. Near depths give shears larger than
/// the image; the shear operators then see no overlap and return zero, which is the right model.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewGeometry {
    focal_length: f64,
    pixel_pitch: f64,
    focus_distance: f64,
    baselines: Vec<[f64; 2]>,
}

fn positive(name: &'static str, v: f64) -> Result<f64, OperatorError> {
    if v > 0.0 && !v.is_nan() {
        Ok(v)
    } else {
        Err(OperatorError::invalid(name, v, "must be positive"))
    }
}

fn positive_finite(name: &'static str, v: f64) -> Result<f64, OperatorError> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(OperatorError::invalid(
            name,
            v,
            "must be positive and finite",
        ))
    }
}

impl ViewGeometry {
    /// Views at `baselines` (metres, `(b_y, b_x)` each), focal length and pixel pitch in metres, focus
    /// distance in metres (positive, infinity allowed).
    pub fn new(
        focal_length: f64,
        pixel_pitch: f64,
        focus_distance: f64,
        baselines: Vec<[f64; 2]>,
    ) -> Result<Self, OperatorError> {
        if baselines.is_empty() {
            return Err(OperatorError::Empty("ViewGeometry"));
        }
        if let Some(b) = baselines.iter().flatten().find(|b| !b.is_finite()) {
            return Err(OperatorError::invalid("baseline", b, "must be finite"));
        }
        Ok(ViewGeometry {
            focal_length: positive_finite("focal length", focal_length)?,
            pixel_pitch: positive_finite("pixel pitch", pixel_pitch)?,
            focus_distance: positive("focus distance", focus_distance)?,
            baselines,
        })
    }

    /// `l` views evenly spaced along x, `spacing` metres apart and centred on the reference view
    /// (the lenslet row of the ToF-CLIP camera: 7 views, 15 mm baseline in total).
    pub fn linear(
        views: usize,
        spacing: f64,
        focal_length: f64,
        pixel_pitch: f64,
        focus_distance: f64,
    ) -> Result<Self, OperatorError> {
        if !spacing.is_finite() {
            return Err(OperatorError::invalid("spacing", spacing, "must be finite"));
        }
        let c = (views as f64 - 1.0) / 2.0;
        let baselines = (0..views)
            .map(|k| [0.0, (k as f64 - c) * spacing])
            .collect();
        ViewGeometry::new(focal_length, pixel_pitch, focus_distance, baselines)
    }

    /// Number of views.
    pub fn views(&self) -> usize {
        self.baselines.len()
    }

    /// The baseline offsets `(b_y, b_x)` in metres.
    pub fn baselines(&self) -> &[[f64; 2]] {
        &self.baselines
    }

    /// The shear `delta_k(d)` of view `k` in pixels `(rows, columns)` for refocusing at `depth`
    /// metres (positive; infinity allowed).
    ///
    /// # Errors
    /// A depth that is not positive, or a view index out of range.
    pub fn shear(&self, view: usize, depth: f64) -> Result<[f64; 2], OperatorError> {
        let depth = positive("depth", depth)?;
        let b = self.baselines.get(view).ok_or_else(|| {
            OperatorError::invalid("view", view, format!("only {} views", self.views()))
        })?;
        let dioptre = 1.0 / depth - 1.0 / self.focus_distance;
        let k = -(self.focal_length / self.pixel_pitch) * dioptre;
        Ok([k * b[0], k * b[1]])
    }

    /// The depth at which view `k`'s shear along its baseline equals `pixels` (the inverse of
    /// [`shear`](Self::shear) along the baseline direction); `None` when no positive depth gives it.
    pub fn depth_for_shear(&self, view: usize, pixels: f64) -> Option<f64> {
        let b = self.baselines.get(view)?;
        let norm = (b[0] * b[0] + b[1] * b[1]).sqrt();
        if norm == 0.0 {
            return None;
        }
        // pixels = -(f/p) |b| (1/d - 1/d_f) along the unit baseline direction.
        let inv_d =
            1.0 / self.focus_distance - pixels * self.pixel_pitch / (self.focal_length * norm);
        (inv_d > 0.0).then(|| 1.0 / inv_d)
    }
}
