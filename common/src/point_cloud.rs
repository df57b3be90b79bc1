//! [`PointCloud`]: 3-D points with optional normals and reflectance, the geometry a flash-LiDAR
//! range image becomes and an NLOS relay wall is given as.

use crate::ImagingError;

/// Points `p_i = (x, y, z)` in metres, each with an optional unit normal and an optional
/// reflectance (arbitrary units, for example the time-integrated return), all in one frame (the
/// camera's or the world's, as the producer documents).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointCloud {
    points: Vec<[f64; 3]>,
    normals: Option<Vec<[f64; 3]>>,
    reflectance: Option<Vec<f64>>,
}

impl PointCloud {
    /// A cloud of `points`, without normals or reflectance.
    ///
    /// # Errors
    /// A coordinate that is not finite (named by its index).
    pub fn new(points: Vec<[f64; 3]>) -> Result<Self, ImagingError> {
        check_finite("point", &points)?;
        Ok(PointCloud {
            points,
            normals: None,
            reflectance: None,
        })
    }

    /// The same cloud with one normal per point (each normalised to unit length).
    ///
    /// # Errors
    /// Not one normal per point, or a normal that is zero or not finite.
    pub fn with_normals(mut self, mut normals: Vec<[f64; 3]>) -> Result<Self, ImagingError> {
        check_count("normals", normals.len(), self.points.len())?;
        for (i, n) in normals.iter_mut().enumerate() {
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if !(len.is_finite() && len > 0.0) {
                return Err(ImagingError::invalid(
                    "normal",
                    format!("{n:?} (point {i})"),
                    "must be finite and non-zero",
                ));
            }
            n.iter_mut().for_each(|c| *c /= len);
        }
        self.normals = Some(normals);
        Ok(self)
    }

    /// The same cloud with one reflectance per point.
    ///
    /// # Errors
    /// Not one value per point, or a value that is not finite.
    pub fn with_reflectance(mut self, reflectance: Vec<f64>) -> Result<Self, ImagingError> {
        check_count("reflectance", reflectance.len(), self.points.len())?;
        if let Some(i) = reflectance.iter().position(|v| !v.is_finite()) {
            return Err(ImagingError::invalid(
                "reflectance",
                format!("{} (point {i})", reflectance[i]),
                "must be finite",
            ));
        }
        self.reflectance = Some(reflectance);
        Ok(self)
    }

    /// The points.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// The unit normals, when the cloud has them.
    pub fn normals(&self) -> Option<&[[f64; 3]]> {
        self.normals.as_deref()
    }

    /// The reflectance, when the cloud has it.
    pub fn reflectance(&self) -> Option<&[f64]> {
        self.reflectance.as_deref()
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the cloud has no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

fn check_count(what: &'static str, got: usize, points: usize) -> Result<(), ImagingError> {
    if got != points {
        return Err(ImagingError::invalid(
            what,
            format!("{got} values"),
            format!("must be one per point ({points})"),
        ));
    }
    Ok(())
}

fn check_finite(what: &'static str, v: &[[f64; 3]]) -> Result<(), ImagingError> {
    if let Some(i) = v.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(ImagingError::invalid(
            what,
            format!("{:?} (index {i})", v[i]),
            "must have finite coordinates",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_are_unit_and_bad_attributes_are_refused() {
        let c = PointCloud::new(vec![[0.0, 0.0, 1.0], [1.0, 2.0, 3.0]])
            .unwrap()
            .with_normals(vec![[0.0, 0.0, 2.0], [3.0, 0.0, 4.0]])
            .unwrap();
        assert_eq!(c.normals().unwrap(), &[[0.0, 0.0, 1.0], [0.6, 0.0, 0.8]]);
        assert!(PointCloud::new(vec![[0.0, f64::NAN, 1.0]]).is_err());
        assert!(c.clone().with_normals(vec![[0.0; 3]; 2]).is_err());
        assert!(c.clone().with_reflectance(vec![1.0]).is_err());
        let e = c.with_reflectance(vec![1.0, f64::INFINITY]).unwrap_err();
        assert!(e.to_string().contains("point 1"), "{e}");
    }
}
