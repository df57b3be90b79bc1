//! [`TofClipCamera`]: the ToF-CLIP prototype as geometry (a row of pinhole views, each behind a
//! cylindrical lenslet at its own angle, onto one streak-camera slit) and as operators.

use std::sync::Arc;

use clip_operators::embodiments::{
    measured_thetas_deg, FieldOfView, LensletArray, LensletProjection, Projector, ShearKind,
    ViewGeometry,
};
use clip_operators::{RealScalar, SharedOperator};
use nalgebra::{Point3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use clip_operators::physics::SPEED_OF_LIGHT;

use crate::cameras::{Intrinsics, PinholeCamera, Pose};
use crate::clip_camera::{ClipCamera, DEMO_VIEW_ORDER};
use crate::time_axis::TimeAxis;
use crate::ImagingError;

/// The ToF-CLIP camera: `l` pinhole views in a row along `x` (the lenslet array), view `k`
/// centred at `(b_k, 0, 0)` metres with `b_k` evenly spaced over `baseline_m` and centred on the
/// reference viewpoint at the origin, all looking along `+z`; each view's `n x n` image is
/// integrated by a cylindrical lenslet at angle `theta_k` onto its own `n` pixels of the streak
/// camera's slit (the [`LensletProjection`] geometry, inscribed-circle field stop), and the slit
/// is swept in time by the streak camera ([`TimeAxis`]); a flash laser pulse of standard deviation
/// `pulse_sigma_s` (with the streak camera's temporal response folded in) leaves from the
/// camera.
///
/// The views share the intrinsics `fx = fy = focal_length_m / pixel_pitch_m` and are aligned at
/// `focus_m`: view `k`'s principal point sits at `(c + fx b_k / focus_m, c)`, `c = (n - 1) / 2`,
/// so a point at depth `Z` lands `delta_k = -fx b_k (1/Z - 1/focus_m)` pixels from where the
/// reference view sees it: the shear of [`ViewGeometry`], which the refocus model applies.
///
/// The snapshot is `[views, n, bins]`, time innermost: `y[k, u, t]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TofClipCamera {
    /// The side of each view's image and the number of slit pixels per lenslet.
    pub n: usize,
    /// The lenslet angles `theta_k` along the row, left to right, degrees.
    pub thetas_deg: Vec<f64>,
    /// From the first view's centre to the last's, metres.
    pub baseline_m: f64,
    /// Lens to sensor, metres.
    pub focal_length_m: f64,
    /// The image's pixel pitch, metres.
    pub pixel_pitch_m: f64,
    /// The depth at which the views are aligned, metres.
    pub focus_m: f64,
    /// The streak camera's time axis.
    pub time: TimeAxis,
    /// The laser pulse convolved with the temporal response, one Gaussian's standard deviation,
    /// seconds.
    pub pulse_sigma_s: f64,
}

/// The prototype's baseline, metres (7 lenslets over 15 mm).
pub const PROTOTYPE_BASELINE_M: f64 = 15e-3;
/// Its focal length, metres.
pub const PROTOTYPE_FOCAL_LENGTH_M: f64 = 25e-3;
/// Its image side, pixels.
pub const PROTOTYPE_IMAGE_SIDE: usize = 125;
/// Its streak camera's bins.
pub const PROTOTYPE_BINS: usize = 1016;

impl TofClipCamera {
    /// The ToF-CLIP prototype: 7 lenslets at the measured angles ([`measured_thetas_deg`], in
    /// the demo camera's row order, which keeps depth observable), a 15 mm baseline, f = 25 mm,
    /// `n x n` views with the pitch that gives the demo camera's field of view (20 um at 128:
    /// `fx = 1250 n / 128` pixels, 5.7 degrees across), aligned at 1 m, 1016 bins of 4 ps from a
    /// range of 0.75 m, and a 10 ps pulse.
    ///
    /// # Errors
    /// `n = 0`.
    pub fn prototype(n: usize) -> Result<Self, ImagingError> {
        let measured = measured_thetas_deg();
        let camera = TofClipCamera {
            n,
            thetas_deg: DEMO_VIEW_ORDER.iter().map(|&i| measured[i]).collect(),
            baseline_m: PROTOTYPE_BASELINE_M,
            focal_length_m: PROTOTYPE_FOCAL_LENGTH_M,
            pixel_pitch_m: 20e-6 * 128.0 / n.max(1) as f64,
            focus_m: 1.0,
            time: TimeAxis {
                bins: PROTOTYPE_BINS,
                dt_s: 4e-12,
                t0_s: 2.0 * 0.75 / SPEED_OF_LIGHT,
                speed_of_light: SPEED_OF_LIGHT,
            },
            pulse_sigma_s: 10e-12,
        };
        camera.validate()?;
        Ok(camera)
    }

    /// `Err` naming the first field that cannot describe a camera.
    pub fn validate(&self) -> Result<(), ImagingError> {
        let positive = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ImagingError::invalid(
                    name,
                    v,
                    "must be positive and finite",
                ))
            }
        };
        if self.n == 0 || self.thetas_deg.is_empty() {
            return Err(ImagingError::invalid(
                "camera",
                format!("n = {}, {} lenslets", self.n, self.thetas_deg.len()),
                "needs n >= 1 and at least one lenslet",
            ));
        }
        if let Some(t) = self.thetas_deg.iter().find(|t| !t.is_finite()) {
            return Err(ImagingError::invalid("lenslet angle", t, "must be finite"));
        }
        if !(self.baseline_m.is_finite() && self.baseline_m >= 0.0) {
            return Err(ImagingError::invalid(
                "baseline_m",
                self.baseline_m,
                "must be non-negative and finite",
            ));
        }
        positive("focal_length_m", self.focal_length_m)?;
        positive("pixel_pitch_m", self.pixel_pitch_m)?;
        positive("focus_m", self.focus_m)?;
        positive("pulse_sigma_s", self.pulse_sigma_s)?;
        self.time.check()?;
        // The snapshot and a cube of every bin must be addressable.
        let per_bin = self.n.checked_mul(self.views().max(self.n));
        if per_bin
            .and_then(|p| p.checked_mul(self.time.bins))
            .is_none()
        {
            return Err(ImagingError::invalid(
                "camera size",
                format!(
                    "{} views of {} x {} over {} bins",
                    self.views(),
                    self.n,
                    self.n,
                    self.time.bins
                ),
                "too large to address",
            ));
        }
        Ok(())
    }

    /// Number of views.
    pub fn views(&self) -> usize {
        self.thetas_deg.len()
    }

    /// `fx = fy` in pixels.
    pub fn focal_px(&self) -> f64 {
        self.focal_length_m / self.pixel_pitch_m
    }

    /// The views' offsets `b_k` along `x`, metres.
    pub fn view_offsets(&self) -> Vec<f64> {
        let l = self.views();
        let spacing = if l > 1 {
            self.baseline_m / (l - 1) as f64
        } else {
            0.0
        };
        (0..l)
            .map(|k| (k as f64 - (l as f64 - 1.0) / 2.0) * spacing)
            .collect()
    }

    /// The views' centres, world coordinates (the flash's source samples too).
    pub fn view_centres(&self) -> Vec<Point3<f64>> {
        self.view_offsets()
            .into_iter()
            .map(|b| Point3::new(b, 0.0, 0.0))
            .collect()
    }

    /// The [`ViewGeometry`] of the shears.
    ///
    /// # Errors
    /// An invalid camera.
    pub fn view_geometry(&self) -> Result<ViewGeometry, ImagingError> {
        self.validate()?;
        let offsets = self.view_offsets();
        Ok(ViewGeometry::new(
            self.focal_length_m,
            self.pixel_pitch_m,
            self.focus_m,
            offsets.into_iter().map(|b| [0.0, b]).collect(),
        )?)
    }

    /// The pinhole camera at the reference viewpoint (the origin, principal point at the image
    /// centre): the camera whose image the reconstruction recovers.
    ///
    /// # Errors
    /// An invalid camera.
    pub fn reference_camera(&self) -> Result<PinholeCamera, ImagingError> {
        self.pinhole_at(0.0)
    }

    /// View `k`'s pinhole camera.
    ///
    /// # Errors
    /// An invalid camera or `k` out of range.
    pub fn view_camera(&self, k: usize) -> Result<PinholeCamera, ImagingError> {
        let b = *self.view_offsets().get(k).ok_or_else(|| {
            ImagingError::invalid("view", k, format!("the camera has {} views", self.views()))
        })?;
        self.pinhole_at(b)
    }

    fn pinhole_at(&self, b: f64) -> Result<PinholeCamera, ImagingError> {
        self.validate()?;
        let f = self.focal_px();
        let c = (self.n as f64 - 1.0) / 2.0;
        let intrinsics = Intrinsics::new(f, f, c + f * b / self.focus_m, c)?;
        let pose = Pose::new(Rotation3::identity(), Vector3::new(-b, 0.0, 0.0))?;
        PinholeCamera::new(intrinsics, pose, self.n, self.n)
    }

    /// Whether view pixel coordinates `(u, v)` lie inside the lenslets' field stop (the
    /// inscribed circle of [`FieldOfView::InscribedCircle`], for continuous coordinates).
    pub fn in_field_stop(&self, u: f64, v: f64) -> bool {
        let c = (self.n as f64 - 1.0) / 2.0;
        let (x, y) = (u - c, c - v);
        x * x + y * y <= (self.n as f64 / 2.0).powi(2)
    }

    /// Where view pixel coordinates `(u, v)` land on lenslet `k`'s slit segment:
    /// `x cos theta_k + y sin theta_k + (n - 1) / 2` with `x = u - c`, `y = c - v` (the
    /// [`LensletProjection`] convention).
    pub fn slit_coordinate(&self, k: usize, u: f64, v: f64) -> f64 {
        let c = (self.n as f64 - 1.0) / 2.0;
        let (s, co) = self.thetas_deg[k].to_radians().sin_cos();
        (u - c) * co + (c - v) * s + c
    }

    /// The camera's operators (footprint lenslets over each view's image, bilinear shears), for
    /// the refocus models `F(d)`.
    ///
    /// # Errors
    /// An invalid camera.
    pub fn clip_camera<T: RealScalar>(&self) -> Result<ClipCamera<T>, ImagingError> {
        let geometry = self.view_geometry()?;
        let views = self
            .thetas_deg
            .iter()
            .map(|&t| -> Result<SharedOperator<T>, ImagingError> {
                Ok(Arc::new(LensletProjection::with_projector(
                    [self.n, self.n],
                    t,
                    self.n,
                    FieldOfView::InscribedCircle,
                    Projector::Footprint,
                )?))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ClipCamera {
            views,
            thetas_deg: self.thetas_deg.clone(),
            geometry,
            image: [self.n, self.n],
            shear: ShearKind::Bilinear,
            field_of_view: FieldOfView::InscribedCircle,
        })
    }

    /// The refocus model `F(d)` of one reference image at `depth` metres as one lenslet table:
    /// lenslet `k` integrates the reference image moved by view `k`'s shear `delta_k(d)`
    /// ([`LensletArray::with_view_shifts`], footprint weights, inscribed-circle field stop). It
    /// is `blockdiag(A_k) [B_1(d); ..; B_l(d)]` with the shear moved onto the detector: no
    /// sub-aperture image is formed and no interpolation blurs, so it is both faster (one pass
    /// over the image for all views) and closer to the continuous line integrals than the
    /// composed [`ClipCamera::model`]. Range `[views, n]`, domain `[n, n]`.
    ///
    /// # Errors
    /// An invalid camera or depth.
    pub fn refocus_model<T: RealScalar>(
        &self,
        depth: f64,
    ) -> Result<LensletArray<T>, ImagingError> {
        let geometry = self.view_geometry()?;
        let shifts = (0..self.views())
            .map(|k| geometry.shear(k, depth))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(LensletArray::with_view_shifts(
            [self.n, self.n],
            &self.thetas_deg,
            self.n,
            FieldOfView::InscribedCircle,
            Projector::Footprint,
            &shifts,
        )?)
    }

    /// The snapshot's compression per time bin: `l n` measurements against the `n^2` pixels of
    /// one sub-aperture image (`n / l`: 17.9x for the prototype) and the `l n^2` of the light
    /// field (`n`: 125x).
    pub fn compression(&self) -> (f64, f64) {
        let (n, l) = (self.n as f64, self.views() as f64);
        (n * n / (l * n), l * n * n / (l * n))
    }

    /// Values in one snapshot, `views * n * bins`.
    pub fn snapshot_len(&self) -> usize {
        self.views() * self.n * self.time.bins
    }
}
