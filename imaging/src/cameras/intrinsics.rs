//! [`Intrinsics`]: focal lengths, principal point and radial distortion of a pinhole camera.

use nalgebra::{Matrix3, Point2};

use crate::ImagingError;

/// The pinhole intrinsics `fx, fy, cx, cy` (pixels) and the radial distortion `k1, k2` of
/// OpenCV's model (its `k3`, tangential and thin-prism terms are zero):
///
/// ```text
/// K = [fx 0 cx; 0 fy cy; 0 0 1],    x_d = (1 + k1 r^2 + k2 r^4) x,    r = |x|
/// ```
///
/// mapping normalised image coordinates `x = (X/Z, Y/Z)` to pixels `K (x_d, 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    k1: f64,
    k2: f64,
}

/// Newton steps of [`Intrinsics::undistort`] before it gives up (it converges in 3-6 where the
/// distortion is invertible).
const UNDISTORT_MAX_STEPS: usize = 50;

impl Intrinsics {
    /// Focal lengths `fx, fy > 0` and principal point `(cx, cy)`, in pixels, without distortion.
    ///
    /// # Errors
    /// A focal length not positive and finite, or a principal point not finite.
    pub fn new(fx: f64, fy: f64, cx: f64, cy: f64) -> Result<Self, ImagingError> {
        for (name, v) in [("fx", fx), ("fy", fy)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ImagingError::invalid(
                    name,
                    v,
                    "must be positive and finite",
                ));
            }
        }
        for (name, v) in [("cx", cx), ("cy", cy)] {
            if !v.is_finite() {
                return Err(ImagingError::invalid(name, v, "must be finite"));
            }
        }
        Ok(Intrinsics {
            fx,
            fy,
            cx,
            cy,
            k1: 0.0,
            k2: 0.0,
        })
    }

    /// Square pixels (`fx = fy`) giving a horizontal field of view of `fov_x_deg` degrees over
    /// `width` pixels, principal point at the image centre `((width - 1) / 2, (height - 1) / 2)`:
    /// `fx = (width / 2) / tan(fov_x / 2)`.
    ///
    /// # Errors
    /// An empty image, or a field of view outside `(0, 180)` degrees.
    pub fn from_field_of_view(
        width: usize,
        height: usize,
        fov_x_deg: f64,
    ) -> Result<Self, ImagingError> {
        super::check_image_size(width, height)?;
        if !(fov_x_deg > 0.0 && fov_x_deg < 180.0) {
            return Err(ImagingError::invalid(
                "field of view",
                fov_x_deg,
                "must be in (0, 180) degrees",
            ));
        }
        let f = 0.5 * width as f64 / (0.5 * fov_x_deg.to_radians()).tan();
        Intrinsics::new(
            f,
            f,
            0.5 * (width as f64 - 1.0),
            0.5 * (height as f64 - 1.0),
        )
    }

    /// The same intrinsics with radial distortion `k1, k2`.
    ///
    /// # Errors
    /// A coefficient that is not finite.
    pub fn with_distortion(mut self, k1: f64, k2: f64) -> Result<Self, ImagingError> {
        for (name, v) in [("k1", k1), ("k2", k2)] {
            if !v.is_finite() {
                return Err(ImagingError::invalid(name, v, "must be finite"));
            }
        }
        self.k1 = k1;
        self.k2 = k2;
        Ok(self)
    }

    /// `(fx, fy)`.
    pub fn focal(&self) -> (f64, f64) {
        (self.fx, self.fy)
    }

    /// `(cx, cy)`.
    pub fn principal_point(&self) -> (f64, f64) {
        (self.cx, self.cy)
    }

    /// `(k1, k2)`.
    pub fn distortion(&self) -> (f64, f64) {
        (self.k1, self.k2)
    }

    /// The camera matrix `K`.
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0)
    }

    /// The radial factor `s(r^2) = 1 + k1 r^2 + k2 r^4`.
    fn radial(&self, r2: f64) -> f64 {
        1.0 + r2 * (self.k1 + self.k2 * r2)
    }

    /// Distorts normalised coordinates: `x_d = s(|x|^2) x`.
    pub fn distort(&self, x: Point2<f64>) -> Point2<f64> {
        let s = self.radial(x.coords.norm_squared());
        Point2::new(s * x.x, s * x.y)
    }

    /// Inverts [`distort`](Self::distort). Radial distortion keeps the direction, so only the
    /// radius is solved for, by Newton's method on `r (1 + k1 r^2 + k2 r^4) = r_d` from `r = r_d`,
    /// to a relative change of `1e-15`.
    ///
    /// # Errors
    /// When `x_d` lies beyond the radius where the distortion stops increasing (strong barrel
    /// distortion folds back on itself there, so no unique undistorted point exists).
    pub fn undistort(&self, x_d: Point2<f64>) -> Result<Point2<f64>, ImagingError> {
        let rd = x_d.coords.norm();
        if rd == 0.0 || (self.k1 == 0.0 && self.k2 == 0.0) {
            return Ok(x_d);
        }
        let mut r = rd;
        for _ in 0..UNDISTORT_MAX_STEPS {
            let r2 = r * r;
            let f = r * self.radial(r2) - rd;
            let df = 1.0 + r2 * (3.0 * self.k1 + 5.0 * self.k2 * r2);
            if df.is_nan() || df <= 0.0 {
                break;
            }
            let step = f / df;
            r -= step;
            if r.is_nan() || r <= 0.0 {
                break;
            }
            if step.abs() <= 1e-15 * r {
                let scale = r / rd;
                return Ok(Point2::new(scale * x_d.x, scale * x_d.y));
            }
        }
        Err(ImagingError::invalid(
            "distorted point",
            format!("({}, {})", x_d.x, x_d.y),
            format!(
                "lies where the radial distortion (k1 {}, k2 {}) is not invertible",
                self.k1, self.k2
            ),
        ))
    }

    /// Pixel coordinates of normalised (undistorted) coordinates: `K (distort(x), 1)`.
    pub fn to_pixel(&self, x: Point2<f64>) -> Point2<f64> {
        let d = self.distort(x);
        Point2::new(self.fx * d.x + self.cx, self.fy * d.y + self.cy)
    }

    /// Normalised (undistorted) coordinates of a pixel: `undistort(K^-1 (u, v, 1))`.
    ///
    /// # Errors
    /// As [`undistort`](Self::undistort).
    pub fn to_normalised(&self, pixel: Point2<f64>) -> Result<Point2<f64>, ImagingError> {
        self.undistort(Point2::new(
            (pixel.x - self.cx) / self.fx,
            (pixel.y - self.cy) / self.fy,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undistort_inverts_distort_and_refuses_the_fold() {
        let k = Intrinsics::new(500.0, 480.0, 320.0, 240.0)
            .unwrap()
            .with_distortion(-0.28, 0.09)
            .unwrap();
        for i in 0..200 {
            let t = i as f64 * 0.61;
            let x = Point2::new(0.6 * t.cos() * (i as f64 / 200.0), 0.45 * t.sin());
            let back = k.undistort(k.distort(x)).unwrap();
            assert!((back - x).norm() <= 1e-13, "{x:?} -> {back:?}");
            let px = k.to_pixel(x);
            assert!((k.to_normalised(px).unwrap() - x).norm() <= 1e-12);
        }
        // k1 = -0.5, k2 = 0: r (1 - r^2 / 2) peaks at r = sqrt(2/3), r_d = 0.544.
        let barrel = Intrinsics::new(1.0, 1.0, 0.0, 0.0)
            .unwrap()
            .with_distortion(-0.5, 0.0)
            .unwrap();
        assert!(barrel.undistort(Point2::new(0.5, 0.0)).is_ok());
        assert!(barrel.undistort(Point2::new(0.6, 0.0)).is_err());
    }

    #[test]
    fn field_of_view_and_bad_parameters() {
        let k = Intrinsics::from_field_of_view(125, 125, 90.0).unwrap();
        assert!((k.focal().0 - 62.5).abs() < 1e-12);
        assert_eq!(k.principal_point(), (62.0, 62.0));
        // The image's left edge (u = -0.5) sees 45 degrees.
        let edge = k.to_normalised(Point2::new(-0.5, 62.0)).unwrap();
        assert!((edge.x + 1.0).abs() < 1e-12);
        assert!(Intrinsics::new(0.0, 1.0, 0.0, 0.0).is_err());
        assert!(Intrinsics::new(1.0, f64::NAN, 0.0, 0.0).is_err());
        assert!(Intrinsics::new(1.0, 1.0, f64::INFINITY, 0.0).is_err());
        assert!(Intrinsics::from_field_of_view(10, 10, 180.0).is_err());
        assert!(Intrinsics::from_field_of_view(0, 10, 60.0).is_err());
        assert!(k.with_distortion(f64::NAN, 0.0).is_err());
    }
}
