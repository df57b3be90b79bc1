//! [`SyntheticRig`]: views of a checkerboard rendered from known intrinsics and poses, with
//! Gaussian corner noise, for tests, benchmarks and the built-in default of `clip calibrate`.

use clip_operators::random::SplitMix64;
use nalgebra::{Point2, Point3, Rotation3, Unit, Vector3};

use super::{checkerboard_points, CalibrationError, CalibrationView};
use crate::cameras::{check_image_size, Intrinsics, PinholeCamera, Pose};

/// Pose draws per view before a rig gives up finding one that keeps the whole board in the
/// image.
const POSE_ATTEMPTS: usize = 1000;

/// A camera and a checkerboard seen from `views` random directions.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticRig {
    /// The true intrinsics and distortion.
    pub intrinsics: Intrinsics,
    /// `(width, height)`, pixels.
    pub image_size: (usize, usize),
    /// Inner corners along the board's `X` and `Y`.
    pub board_corners: (usize, usize),
    /// Square side, metres.
    pub square_m: f64,
    /// Number of views.
    pub views: usize,
    /// Standard deviation of the Gaussian noise on each corner coordinate, pixels.
    pub noise_px: f64,
    /// Largest tilt of the board from facing the camera, degrees (each view tilts by between a
    /// third of it and all of it, about an axis in the board plane that turns from view to view).
    pub max_tilt_deg: f64,
    /// Range of the board centre's distance from the camera, metres.
    pub distance_m: (f64, f64),
}

impl Default for SyntheticRig {
    /// A 640 x 480 camera (`fx = 800, fy = 790, cx = 322, cy = 238`, `k1 = -0.25, k2 = 0.08`),
    /// 12 views of a 9 x 6 board of 30 mm squares, tilted by 15 to 45 degrees at 0.35-0.55 m (the
    /// board spans half to two thirds of the image width), 0.3 px of corner noise.
    fn default() -> Self {
        let intrinsics = Intrinsics::new(800.0, 790.0, 322.0, 238.0)
            .and_then(|k| k.with_distortion(-0.25, 0.08))
            .unwrap_or_else(|_| unreachable!("the default intrinsics are valid"));
        SyntheticRig {
            intrinsics,
            image_size: (640, 480),
            board_corners: (9, 6),
            square_m: 0.03,
            views: 12,
            noise_px: 0.3,
            max_tilt_deg: 45.0,
            distance_m: (0.35, 0.55),
        }
    }
}

impl SyntheticRig {
    /// The board's corners.
    ///
    /// # Errors
    /// As [`checkerboard_points`].
    pub fn board(&self) -> Result<Vec<Point2<f64>>, CalibrationError> {
        checkerboard_points(self.board_corners.0, self.board_corners.1, self.square_m)
    }

    /// The true board-to-camera poses of the views drawn with `seed`, each keeping every corner
    /// inside the image with a margin of 5 pixels.
    ///
    /// # Errors
    /// Invalid rig parameters, or no pose found for a view (a board too large for the image).
    pub fn poses(&self, seed: u64) -> Result<Vec<Pose>, CalibrationError> {
        self.check()?;
        let board = self.board()?;
        let (w, h) = (
            (self.board_corners.0 - 1) as f64 * self.square_m,
            (self.board_corners.1 - 1) as f64 * self.square_m,
        );
        let centre = Vector3::new(0.5 * w, 0.5 * h, 0.0);
        let mut rng = SplitMix64::new(seed);
        let camera_of = |pose: Pose| {
            PinholeCamera::new(self.intrinsics, pose, self.image_size.0, self.image_size.1)
        };
        let margin = 5.0;
        let (iw, ih) = (self.image_size.0 as f64, self.image_size.1 as f64);
        let mut poses = Vec::with_capacity(self.views);
        for v in 0..self.views {
            let found = (0..POSE_ATTEMPTS).find_map(|_| {
                let phi =
                    std::f64::consts::TAU * (v as f64 + 0.5 * rng.uniform()) / self.views as f64;
                let tilt = self.max_tilt_deg.to_radians() * (1.0 + 2.0 * rng.uniform()) / 3.0;
                let roll = 0.3 * (rng.uniform() - 0.5);
                let axis = Unit::new_normalize(Vector3::new(phi.cos(), phi.sin(), 0.0));
                let r = Rotation3::from_axis_angle(&axis, tilt)
                    * Rotation3::from_axis_angle(&Vector3::z_axis(), roll);
                let d = self.distance_m.0 + (self.distance_m.1 - self.distance_m.0) * rng.uniform();
                let offset = Vector3::new(
                    0.15 * d * (rng.uniform() - 0.5),
                    0.15 * d * (rng.uniform() - 0.5),
                    d,
                );
                let pose = Pose::new(r, offset - r * centre).ok()?;
                let camera = camera_of(pose).ok()?;
                let inside = board.iter().all(|b| {
                    camera
                        .project(&Point3::new(b.x, b.y, 0.0))
                        .is_some_and(|p| {
                            p.x >= margin
                                && p.y >= margin
                                && p.x <= iw - 1.0 - margin
                                && p.y <= ih - 1.0 - margin
                        })
                });
                inside.then_some(pose)
            });
            poses.push(found.ok_or_else(|| {
                CalibrationError::parameter(
                    "synthetic rig",
                    format!("view {v}"),
                    "no pose keeps the whole board in the image; use a smaller board or a larger distance",
                )
            })?);
        }
        Ok(poses)
    }

    /// The views seen from `poses`, each corner displaced by Gaussian noise of `noise_px` drawn
    /// with `seed`.
    ///
    /// # Errors
    /// Invalid rig parameters, or a board point behind a camera.
    pub fn views_from(
        &self,
        poses: &[Pose],
        seed: u64,
    ) -> Result<Vec<CalibrationView>, CalibrationError> {
        self.check()?;
        let board = self.board()?;
        let mut rng = SplitMix64::new(seed ^ 0x5eed_0fc0_4ee5);
        poses
            .iter()
            .enumerate()
            .map(|(v, pose)| {
                let camera = PinholeCamera::new(
                    self.intrinsics,
                    *pose,
                    self.image_size.0,
                    self.image_size.1,
                )
                .map_err(|e| CalibrationError::parameter("synthetic rig", v, e.to_string()))?;
                let image = board
                    .iter()
                    .map(|b| {
                        let p = camera.project(&Point3::new(b.x, b.y, 0.0)).ok_or_else(|| {
                            CalibrationError::parameter(
                                "synthetic rig",
                                v,
                                "a board point is behind the camera",
                            )
                        })?;
                        Ok(Point2::new(
                            p.x + self.noise_px * rng.normal(),
                            p.y + self.noise_px * rng.normal(),
                        ))
                    })
                    .collect::<Result<Vec<_>, CalibrationError>>()?;
                CalibrationView::new(v, board.clone(), image)
            })
            .collect()
    }

    /// The views of the poses drawn with `seed`, with noise drawn from the same seed.
    ///
    /// # Errors
    /// As [`poses`](Self::poses) and [`views_from`](Self::views_from).
    pub fn views(&self, seed: u64) -> Result<Vec<CalibrationView>, CalibrationError> {
        let poses = self.poses(seed)?;
        self.views_from(&poses, seed)
    }

    fn check(&self) -> Result<(), CalibrationError> {
        if self.views == 0 {
            return Err(CalibrationError::parameter(
                "views",
                0,
                "must be at least 1",
            ));
        }
        if !(self.noise_px.is_finite() && self.noise_px >= 0.0) {
            return Err(CalibrationError::parameter(
                "noise",
                self.noise_px,
                "must be finite and non-negative",
            ));
        }
        if !(self.max_tilt_deg.is_finite() && self.max_tilt_deg >= 0.0 && self.max_tilt_deg < 85.0)
        {
            return Err(CalibrationError::parameter(
                "max tilt",
                self.max_tilt_deg,
                "must be in [0, 85) degrees",
            ));
        }
        let (near, far) = self.distance_m;
        if !(near.is_finite() && far.is_finite() && near > 0.0 && far >= near) {
            return Err(CalibrationError::parameter(
                "distance",
                format!("{near}..{far}"),
                "must be a positive, finite, increasing range",
            ));
        }
        check_image_size(self.image_size.0, self.image_size.1)?;
        Ok(())
    }
}
