//! [`Pose`]: where a camera is and where it looks.

use nalgebra::{Point3, Rotation3, Unit, Vector3};

use crate::ImagingError;

/// A rigid map from world to camera coordinates, `p_c = R p_w + t` (OpenCV's `rvec, tvec`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    rotation: Rotation3<f64>,
    translation: Vector3<f64>,
}

impl Default for Pose {
    /// The camera at the world origin, looking along the world's `+z`.
    fn default() -> Self {
        Pose {
            rotation: Rotation3::identity(),
            translation: Vector3::zeros(),
        }
    }
}

impl Pose {
    /// `p_c = rotation p_w + translation`.
    ///
    /// # Errors
    /// A translation that is not finite, or a rotation matrix that is not orthonormal with
    /// determinant 1 to `1e-9`.
    pub fn new(rotation: Rotation3<f64>, translation: Vector3<f64>) -> Result<Self, ImagingError> {
        if translation.iter().any(|c| !c.is_finite()) {
            return Err(ImagingError::invalid(
                "translation",
                format!("{:?}", translation.as_slice()),
                "must be finite",
            ));
        }
        let m = rotation.matrix();
        let defect = (m.transpose() * m - nalgebra::Matrix3::identity())
            .abs()
            .max();
        if !(defect <= 1e-9 && (m.determinant() - 1.0).abs() <= 1e-9) {
            return Err(ImagingError::invalid(
                "rotation",
                format!("{:?}", m.as_slice()),
                "must be orthonormal with determinant 1",
            ));
        }
        Ok(Pose {
            rotation,
            translation,
        })
    }

    /// A camera at `eye` looking at `target`, with `up` (world) appearing upwards in the image
    /// (the camera's `-y`): `z_c` along `target - eye`, `x_c = z_c x up` normalised, `y_c =
    /// z_c x x_c`.
    ///
    /// # Errors
    /// Coordinates that are not finite, `target == eye`, or `up` parallel to the viewing
    /// direction.
    pub fn look_at(
        eye: Point3<f64>,
        target: Point3<f64>,
        up: Vector3<f64>,
    ) -> Result<Self, ImagingError> {
        let forward = target - eye;
        if eye
            .iter()
            .chain(target.iter())
            .chain(up.iter())
            .any(|c| !c.is_finite())
        {
            return Err(ImagingError::invalid(
                "look_at",
                format!("eye {eye:?}, target {target:?}, up {up:?}"),
                "must be finite",
            ));
        }
        let z = Unit::try_new(forward, 1e-12).ok_or_else(|| {
            ImagingError::invalid("look_at", format!("{eye:?}"), "target equals eye")
        })?;
        let x = Unit::try_new(z.cross(&up), 1e-12 * up.norm().max(1e-300)).ok_or_else(|| {
            ImagingError::invalid("up", format!("{up:?}"), "is parallel to the view direction")
        })?;
        let y = z.cross(&x);
        // Rows of R are the camera axes in world coordinates.
        let r = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_rows(&[
            x.transpose(),
            y.transpose(),
            z.transpose(),
        ]));
        let t = -(r * eye.coords);
        Pose::new(r, t)
    }

    /// `R`.
    pub fn rotation(&self) -> &Rotation3<f64> {
        &self.rotation
    }

    /// `t`.
    pub fn translation(&self) -> &Vector3<f64> {
        &self.translation
    }

    /// The camera centre in world coordinates, `C = -R^T t`.
    pub fn centre(&self) -> Point3<f64> {
        Point3::from(-(self.rotation.inverse() * self.translation))
    }

    /// `p_c = R p_w + t`.
    pub fn to_camera(&self, p_world: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.rotation * p_world.coords + self.translation)
    }

    /// `p_w = R^T (p_c - t)`.
    pub fn to_world(&self, p_camera: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.rotation.inverse() * (p_camera.coords - self.translation))
    }

    /// A direction from camera to world coordinates, `R^T d`.
    pub fn direction_to_world(&self, d_camera: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.inverse() * d_camera
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_puts_the_target_on_the_axis_and_up_upwards() {
        let eye = Point3::new(1.0, -2.0, 0.5);
        let target = Point3::new(0.2, 3.0, 1.5);
        let p = Pose::look_at(eye, target, Vector3::z()).unwrap();
        assert!((p.centre() - eye).norm() < 1e-12);
        let t = p.to_camera(&target);
        assert!(t.x.abs() < 1e-12 && t.y.abs() < 1e-12 && t.z > 0.0, "{t:?}");
        // A point above the target (world +z) appears above it: camera -y.
        let above = p.to_camera(&(target + Vector3::new(0.0, 0.0, 0.3)));
        assert!(above.y < -0.1, "{above:?}");
        let back = p.to_world(&p.to_camera(&Point3::new(0.3, 0.1, -7.0)));
        assert!((back - Point3::new(0.3, 0.1, -7.0)).norm() < 1e-12);
        assert!(Pose::look_at(eye, eye, Vector3::z()).is_err());
        assert!(Pose::look_at(eye, eye + Vector3::z(), Vector3::z()).is_err());
        let skew = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
            1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
        ));
        assert!(Pose::new(skew, Vector3::zeros()).is_err());
        assert!(Pose::new(Rotation3::identity(), Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
    }
}
