//! [`PinholeCamera`]: intrinsics, pose and image size together.

use nalgebra::{Point2, Point3, Unit, Vector3};

use super::{Intrinsics, Pose};
use crate::ImagingError;

/// A pinhole camera of `width x height` pixels (see [the module](super) for the conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinholeCamera {
    intrinsics: Intrinsics,
    pose: Pose,
    width: usize,
    height: usize,
}

impl PinholeCamera {
    /// A camera of `width x height` pixels.
    ///
    /// # Errors
    /// An empty image.
    pub fn new(
        intrinsics: Intrinsics,
        pose: Pose,
        width: usize,
        height: usize,
    ) -> Result<Self, ImagingError> {
        super::check_image_size(width, height)?;
        Ok(PinholeCamera {
            intrinsics,
            pose,
            width,
            height,
        })
    }

    /// The intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// The pose.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// `(width, height)` in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The pixel coordinates of a world point, or `None` when it lies behind the camera or on
    /// its focal plane (`Z_c <= 0`); the pixel may fall outside the image
    /// ([`contains`](Self::contains) tells).
    pub fn project(&self, p_world: &Point3<f64>) -> Option<Point2<f64>> {
        let p = self.pose.to_camera(p_world);
        (p.z > 0.0).then(|| self.intrinsics.to_pixel(Point2::new(p.x / p.z, p.y / p.z)))
    }

    /// Whether pixel coordinates fall on the image (pixel centres at integers, so the image spans
    /// `[-0.5, width - 0.5) x [-0.5, height - 0.5)`).
    pub fn contains(&self, pixel: &Point2<f64>) -> bool {
        pixel.x >= -0.5
            && pixel.x < self.width as f64 - 0.5
            && pixel.y >= -0.5
            && pixel.y < self.height as f64 - 0.5
    }

    /// The ray through pixel coordinates `(u, v)`: the camera centre and the unit direction in
    /// world coordinates, `d = R^T (x, y, 1) / |(x, y, 1)|` with `(x, y)` the undistorted
    /// normalised coordinates.
    ///
    /// # Errors
    /// As [`Intrinsics::undistort`].
    pub fn ray(
        &self,
        pixel: &Point2<f64>,
    ) -> Result<(Point3<f64>, Unit<Vector3<f64>>), ImagingError> {
        let x = self.intrinsics.to_normalised(*pixel)?;
        let d = self.pose.direction_to_world(&Vector3::new(x.x, x.y, 1.0));
        Ok((self.pose.centre(), Unit::new_normalize(d)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_projected_point_lies_on_its_pixel_ray() {
        let k = Intrinsics::new(300.0, 310.0, 64.5, 60.0)
            .unwrap()
            .with_distortion(-0.12, 0.03)
            .unwrap();
        let pose = Pose::look_at(
            Point3::new(0.5, 0.2, -3.0),
            Point3::new(0.0, 0.0, 0.0),
            Vector3::new(0.0, -1.0, 0.0),
        )
        .unwrap();
        let cam = PinholeCamera::new(k, pose, 128, 120).unwrap();
        let mut seen = 0;
        for i in 0..300 {
            let t = i as f64;
            let p = Point3::new(
                0.4 * (0.7 * t).sin(),
                0.3 * (1.3 * t).cos(),
                0.5 * (0.37 * t).sin(),
            );
            let px = cam.project(&p).unwrap();
            if cam.contains(&px) {
                seen += 1;
            }
            let (c, d) = cam.ray(&px).unwrap();
            let to_p = p - c;
            let off_ray = (to_p - d.into_inner() * to_p.dot(&d)).norm();
            assert!(off_ray <= 1e-11 * to_p.norm(), "point {i}: {off_ray}");
            assert!(to_p.dot(&d) > 0.0);
        }
        assert!(seen > 250, "{seen} of 300 points in the image");
        // Behind the camera.
        assert!(cam.project(&Point3::new(0.5, 0.2, -4.0)).is_none());
        assert!(PinholeCamera::new(k, pose, 0, 5).is_err());
    }
}
