//! Range images to point clouds: polar (a range along each pixel's ray) to rectilinear.

use nalgebra::Point2;

use clip_operators::physics::SPEED_OF_LIGHT;

use super::PinholeCamera;
use crate::point_cloud::PointCloud;
use crate::ImagingError;

/// The range of a return after a round trip of `seconds` from a co-located source and sensor
/// (a flash LiDAR): `r = c t / 2`.
pub fn round_trip_range(seconds: f64) -> f64 {
    0.5 * SPEED_OF_LIGHT * seconds
}

/// The points of a range image: pixel `(i, j)` (row-major `[height, width]`) at range `r_ij`
/// along its ray becomes `p = C + r_ij d(j, i)` in world coordinates ([`PinholeCamera::ray`]),
/// with `reflectance_ij` when given. A range that is not finite or not positive marks a pixel
/// without a return and gives no point (so does a pixel whose ray the distortion cannot invert).
/// The points come in row-major pixel order.
///
/// # Errors
/// `range` (or `reflectance`) not of `width * height` values, or a reflectance that is not finite
/// at a pixel with a return.
pub fn range_image_to_points(
    camera: &PinholeCamera,
    range: &[f64],
    reflectance: Option<&[f64]>,
) -> Result<PointCloud, ImagingError> {
    let (width, height) = camera.size();
    let n = width * height;
    for (name, len) in [
        ("range image", Some(range.len())),
        ("reflectance image", reflectance.map(<[f64]>::len)),
    ] {
        if let Some(len) = len.filter(|&l| l != n) {
            return Err(ImagingError::invalid(
                name,
                format!("{len} values"),
                format!("must be width x height = {width} x {height} = {n}"),
            ));
        }
    }
    let mut points = Vec::new();
    let mut values = Vec::new();
    for (index, &r) in range.iter().enumerate() {
        if !(r.is_finite() && r > 0.0) {
            continue;
        }
        let (i, j) = (index / width, index % width);
        let Ok((c, d)) = camera.ray(&Point2::new(j as f64, i as f64)) else {
            continue;
        };
        let p = c + d.into_inner() * r;
        points.push([p.x, p.y, p.z]);
        if let Some(refl) = reflectance {
            values.push(refl[index]);
        }
    }
    let cloud = PointCloud::new(points)?;
    if reflectance.is_some() {
        cloud.with_reflectance(values)
    } else {
        Ok(cloud)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cameras::{Intrinsics, Pose};
    use nalgebra::{Point3, Vector3};

    /// A wall `Z_w = 2.5` seen from a tilted camera: each pixel's range from the closed-form
    /// ray-plane intersection, back to points that lie on the wall and project to their pixels.
    #[test]
    fn a_plane_comes_back_as_a_plane() {
        let k = Intrinsics::from_field_of_view(40, 30, 50.0)
            .unwrap()
            .with_distortion(-0.05, 0.0)
            .unwrap();
        let pose = Pose::look_at(
            Point3::new(0.3, 0.0, 0.0),
            Point3::new(0.0, 0.2, 2.5),
            Vector3::new(0.0, -1.0, 0.0),
        )
        .unwrap();
        let cam = PinholeCamera::new(k, pose, 40, 30).unwrap();
        let mut range = vec![0.0; 1200];
        for (index, r) in range.iter_mut().enumerate() {
            let (c, d) = cam
                .ray(&Point2::new((index % 40) as f64, (index / 40) as f64))
                .unwrap();
            *r = (2.5 - c.z) / d.z;
        }
        range[7] = f64::NAN; // no return
        range[8] = 0.0;
        let refl: Vec<f64> = (0..1200).map(|i| i as f64).collect();
        let cloud = range_image_to_points(&cam, &range, Some(&refl)).unwrap();
        assert_eq!(cloud.len(), 1198);
        assert_eq!(cloud.reflectance().unwrap()[7], 9.0);
        for (q, p) in cloud.points().iter().enumerate() {
            assert!((p[2] - 2.5).abs() < 1e-12, "{p:?}");
            let index = if q < 7 { q } else { q + 2 };
            let px = cam.project(&Point3::from(*p)).unwrap();
            let (u, v) = ((index % 40) as f64, (index / 40) as f64);
            assert!(
                (px.x - u).abs() < 1e-9 && (px.y - v).abs() < 1e-9,
                "{px:?} vs {u} {v}"
            );
        }
        assert!(range_image_to_points(&cam, &range[1..], None).is_err());
        assert!(range_image_to_points(&cam, &range, Some(&refl[..5])).is_err());
        assert!((round_trip_range(1e-9) - 0.149_896_229).abs() < 1e-12);
    }
}
