//! [`LiftSnapshot`]: one raw LIFT streak image with its calibration, typed and checked.

use std::path::{Path, PathBuf};

use crate::io::{IoError, MatArray, MatClass, MatFile, MatValue};

use super::LiftError;

/// The relay-wall geometry of an NLOS snapshot (`Calib_Res.grid_pos`, `camera_pos`, `laser_pos`,
/// `ReceiveDelay`), in metres in the global frame whose origin is the laser spot.
#[derive(Debug, Clone, PartialEq)]
pub struct WallGeometry {
    /// `[K, P]`: the wall image's size (125 x 125 in the published files).
    pub grid_shape: [usize; 2],
    /// The wall point of image pixel `(K, P)` (0-based) at `K * grid_shape[1] + P`: MATLAB's
    /// `grid_pos(:, K+1, P+1)`. A NaN point (none in the published files) is kept: the unwarp gives
    /// it no shift, as LIFT does.
    pub grid_pos: Vec<[f64; 3]>,
    /// The LIFT camera's position.
    pub camera_pos: [f64; 3],
    /// The laser spot on the wall.
    pub laser_pos: [f64; 3],
    /// Time-zero correction of the back-projection, in time bins.
    pub receive_delay_bins: f64,
}

/// The calibration a reconstruction needs (`Calib_Res`).
#[derive(Debug, Clone, PartialEq)]
pub struct LiftCalibration {
    /// `Angle`: each lenslet's orientation, degrees.
    pub angles_deg: Vec<f64>,
    /// `sub_img_cnt`: each lenslet's sub-image centre, 1-based column of the rectified image.
    pub sub_image_centres: Vec<f64>,
    /// `cntx_depth` (light-in-flight calibrations): sub-image centres for several focal depths,
    /// `[lenslet][depth]`.
    pub centres_by_depth: Option<Vec<Vec<f64>>>,
    /// `Reg_Size`: the nominal sub-image width, columns.
    pub region_size: usize,
    /// `RESAMPLE`: whether each band is resampled to the common width.
    pub resample: bool,
    /// The wall geometry, for NLOS files.
    pub wall: Option<WallGeometry>,
}

/// A raw LIFT streak image (`image_t`: rows are time bins, columns the slit pixels) and its
/// calibration.
#[derive(Debug, Clone)]
pub struct LiftSnapshot {
    /// The file `image_t` came from.
    pub path: PathBuf,
    /// A short name (the file stem without `raw_data_`).
    pub name: String,
    /// Time bins (rows of `image_t`).
    pub rows: usize,
    /// Slit pixels (columns of `image_t`).
    pub cols: usize,
    /// `image_t`, row-major `[rows, cols]`, raw (not rectified, not normalised).
    pub image: Vec<f64>,
    /// `Calib_Res`.
    pub calibration: LiftCalibration,
}

impl LiftSnapshot {
    /// Reads `image_t` from `image_file` and `Calib_Res` from `calibration_file`, or from
    /// `image_file` when `None` (the NLOS files carry both; the light-in-flight scenes keep the
    /// calibration in a separate `Calib_Res.mat`).
    ///
    /// # Errors
    /// [`LiftError::Io`]: an unreadable file, or ([`IoError::Field`]) a missing variable or
    /// field, a wrong shape or class, or a non-finite value where a number is needed.
    pub fn read(image_file: &Path, calibration_file: Option<&Path>) -> Result<Self, LiftError> {
        let mat = MatFile::read(image_file)?;
        match calibration_file {
            Some(p) => Self::from_mat_files(&mat, Some(&MatFile::read(p)?)),
            None => Self::from_mat_files(&mat, None),
        }
    }

    /// [`read`](Self::read) from MAT-files already read: `image_t` from `mat`, `Calib_Res` from
    /// `calibration` or, when `None`, from `mat`.
    ///
    /// # Errors
    /// As [`read`](Self::read).
    pub fn from_mat_files(mat: &MatFile, calibration: Option<&MatFile>) -> Result<Self, LiftError> {
        let calib_source = calibration.unwrap_or(mat);
        let image_file = mat.path();
        let image_var = array(mat, None, "image_t")?;
        let dims = image_var.dims();
        if dims.len() != 2 || dims[0] == 0 || dims[1] == 0 {
            return Err(field(
                mat,
                "image_t",
                format!("must be a non-empty 2-D image, has size {dims:?}"),
            ));
        }
        let (rows, cols) = (dims[0], dims[1]);
        let image = image_var.to_row_major();
        if let Some(i) = image.iter().position(|v| !v.is_finite()) {
            return Err(field(
                mat,
                "image_t",
                format!(
                    "value {} at row {}, column {} (1-based) is not finite",
                    image[i],
                    i / cols + 1,
                    i % cols + 1
                ),
            ));
        }
        let calibration = read_calibration(calib_source)?;
        let stem = image_file
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("snapshot");
        Ok(LiftSnapshot {
            path: image_file.to_path_buf(),
            name: stem.strip_prefix("raw_data_").unwrap_or(stem).to_string(),
            rows,
            cols,
            image,
            calibration,
        })
    }

    /// Number of lenslets.
    pub fn lenslets(&self) -> usize {
        self.calibration.angles_deg.len()
    }
}

fn field(mat: &MatFile, name: &str, reason: String) -> LiftError {
    IoError::field(mat.path(), name, reason).into()
}

/// The numeric array `name`, a field of `Calib_Res` when `parent` is given.
fn array<'a>(
    mat: &'a MatFile,
    parent: Option<&str>,
    name: &str,
) -> Result<&'a MatArray, LiftError> {
    let full = match parent {
        Some(p) => format!("{p}.{name}"),
        None => name.to_string(),
    };
    let value = match parent {
        Some(p) => mat
            .get(p)
            .ok_or_else(|| field(mat, p, "is missing".into()))?
            .field(name),
        None => mat.get(name),
    };
    match value {
        Some(MatValue::Array(a)) => Ok(a),
        Some(other) => Err(field(
            mat,
            &full,
            format!("must be a numeric array, is a {}", other.kind()),
        )),
        None => Err(field(mat, &full, "is missing".into())),
    }
}

/// `values` checked finite.
fn finite(mat: &MatFile, name: &str, a: &MatArray) -> Result<Vec<f64>, LiftError> {
    let v = a.column_major().to_vec();
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(field(
            mat,
            name,
            format!("element {} is {}, a finite number is needed", i + 1, v[i]),
        ));
    }
    Ok(v)
}

fn vector(mat: &MatFile, name: &str, len: Option<usize>) -> Result<Vec<f64>, LiftError> {
    let a = array(mat, Some("Calib_Res"), name)?;
    let full = format!("Calib_Res.{name}");
    let dims = a.dims();
    let is_vector = dims.iter().filter(|&&d| d != 1).count() <= 1 && !a.is_empty();
    if !is_vector {
        return Err(field(
            mat,
            &full,
            format!("must be a vector, has size {dims:?}"),
        ));
    }
    if let Some(n) = len {
        if a.len() != n {
            return Err(field(
                mat,
                &full,
                format!("must have {n} elements (one per lenslet), has {}", a.len()),
            ));
        }
    }
    finite(mat, &full, a)
}

fn scalar(mat: &MatFile, name: &str) -> Result<f64, LiftError> {
    let v = vector(mat, name, Some(1))?;
    Ok(v[0])
}

fn point(mat: &MatFile, name: &str) -> Result<[f64; 3], LiftError> {
    let v = vector(mat, name, Some(3))?;
    Ok([v[0], v[1], v[2]])
}

fn read_calibration(mat: &MatFile) -> Result<LiftCalibration, LiftError> {
    match mat.get("Calib_Res") {
        Some(MatValue::Struct(_)) => {}
        Some(other) => {
            return Err(field(
                mat,
                "Calib_Res",
                format!("must be a scalar struct, is a {}", other.kind()),
            ))
        }
        None => return Err(field(mat, "Calib_Res", "is missing".into())),
    }
    let angles_deg = vector(mat, "Angle", None)?;
    let n = angles_deg.len();
    for (k, &a) in angles_deg.iter().enumerate() {
        // The band of lenslet k is Reg_Size / cos(90 - Angle) wide: near 0 or 180 degrees it
        // would span the whole sensor.
        if (90.0 - a).to_radians().cos() < 0.2 {
            return Err(field(
                mat,
                "Calib_Res.Angle",
                format!(
                    "lenslet {} at {a} degrees: the band width Reg_Size / cos(90 - Angle) is not finite; expected angles within 11.5 ... 168.5 degrees",
                    k + 1
                ),
            ));
        }
    }
    let sub_image_centres = vector(mat, "sub_img_cnt", Some(n))?;
    let region = scalar(mat, "Reg_Size")?;
    if !((2.0..=1e5).contains(&region) && region.fract() == 0.0) {
        return Err(field(
            mat,
            "Calib_Res.Reg_Size",
            format!("{region} is not a positive whole number of columns"),
        ));
    }
    let resample = match mat.get("Calib_Res").and_then(|c| c.field("RESAMPLE")) {
        Some(MatValue::Array(a)) if a.len() == 1 => a.column_major()[0] != 0.0,
        Some(_) => {
            return Err(field(
                mat,
                "Calib_Res.RESAMPLE",
                "must be a logical scalar".into(),
            ))
        }
        None => true,
    };
    let centres_by_depth = match mat.get("Calib_Res").and_then(|c| c.field("cntx_depth")) {
        Some(MatValue::Array(a)) => {
            let dims = a.dims();
            if dims.len() != 2 || dims[0] != n {
                return Err(field(
                    mat,
                    "Calib_Res.cntx_depth",
                    format!("must be {n} x depths, has size {dims:?}"),
                ));
            }
            let v = finite(mat, "Calib_Res.cntx_depth", a)?;
            Some(
                (0..n)
                    .map(|k| (0..dims[1]).map(|d| v[k + d * n]).collect())
                    .collect(),
            )
        }
        _ => None,
    };
    let wall = match mat.get("Calib_Res").and_then(|c| c.field("grid_pos")) {
        None => None,
        Some(_) => Some(read_wall(mat)?),
    };
    Ok(LiftCalibration {
        angles_deg,
        sub_image_centres,
        centres_by_depth,
        region_size: region as usize,
        resample,
        wall,
    })
}

fn read_wall(mat: &MatFile) -> Result<WallGeometry, LiftError> {
    let g = array(mat, Some("Calib_Res"), "grid_pos")?;
    let dims = g.dims();
    if dims.len() != 3 || dims[0] != 3 || dims[1] == 0 || dims[2] == 0 {
        return Err(field(
            mat,
            "Calib_Res.grid_pos",
            format!("must be 3 x K x P (a point per wall pixel), has size {dims:?}"),
        ));
    }
    if g.class() == MatClass::Logical {
        return Err(field(mat, "Calib_Res.grid_pos", "must be numeric".into()));
    }
    let (k, p) = (dims[1], dims[2]);
    let cm = g.column_major();
    // Column-major 3 x K x P: grid_pos(c, K, P) at c + 3 (K + k P).
    let mut grid_pos = vec![[0.0; 3]; k * p];
    for kk in 0..k {
        for pp in 0..p {
            let base = 3 * (kk + k * pp);
            grid_pos[kk * p + pp] = [cm[base], cm[base + 1], cm[base + 2]];
        }
    }
    if let Some(i) = cm.iter().position(|v| v.is_infinite()) {
        return Err(field(
            mat,
            "Calib_Res.grid_pos",
            format!("element {} is infinite", i + 1),
        ));
    }
    Ok(WallGeometry {
        grid_shape: [k, p],
        grid_pos,
        camera_pos: point(mat, "camera_pos")?,
        laser_pos: point(mat, "laser_pos")?,
        receive_delay_bins: scalar(mat, "ReceiveDelay")?,
    })
}
