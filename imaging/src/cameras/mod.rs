//! Cameras as geometry: pinhole [`Intrinsics`] with radial distortion, [`Pose`]s, the
//! [`PinholeCamera`] that projects world points to pixels and casts pixel rays, and range images
//! turned into [`PointCloud`](crate::point_cloud::PointCloud)s ([`range_image_to_points`]).
//!
//! Conventions (OpenCV's, so that calibrations carry over):
//!
//! - camera frame: `x` right, `y` down, `z` forward along the optical axis, metres;
//! - pixel coordinates `(u, v)`: `u` along columns, `v` along rows, the centre of the pixel in row
//!   `i` and column `j` at `(u, v) = (j, i)`;
//! - a pose maps world to camera, `p_c = R p_w + t`; the camera centre is `C = -R^T t`;
//! - projection:
//!
//! ```text
//! (x, y) = (X_c / Z_c, Y_c / Z_c),   r^2 = x^2 + y^2,   s = 1 + k1 r^2 + k2 r^4
//! u = fx s x + cx,                   v = fy s y + cy
//! ```
//!
//! - a range is measured along the pixel's ray from the camera centre (a flash LiDAR's
//!   co-located laser and sensor: `r = c t / 2` for a round trip of `t` seconds,
//!   [`round_trip_range`]); the point is `C + r d` with `d` the unit ray (polar to rectilinear).

mod intrinsics;
mod pinhole;
mod pose;
mod range_image;

pub use intrinsics::Intrinsics;
pub use pinhole::PinholeCamera;
pub use pose::Pose;
pub use range_image::{range_image_to_points, round_trip_range};

/// `Err` unless an image of `width x height` pixels has at least one pixel (the one check of an
/// image size, for the cameras and the calibration).
///
/// # Errors
/// A zero width or height.
pub fn check_image_size(width: usize, height: usize) -> Result<(), clip_operators::ParameterError> {
    if width == 0 || height == 0 {
        return Err(clip_operators::ParameterError::new(
            "image size",
            format!("{width} x {height}"),
            "must be at least 1 x 1",
        ));
    }
    Ok(())
}
