//! The streak camera's distortion model, read from the `*.streak_tform.json` sidecar (schema
//! `lift-streak-tform/1`) that carries the numbers of LIFT's MATLAB `streak_tform` object.
//!
//! Both kinds map an **output (rectified) pixel** `(x, y)` to the **input (raw) location**
//! `(u, v)` that it samples, in MATLAB's 1-based intrinsic coordinates (`x` = column, `y` = row,
//! the centre of pixel `[i, j]` (0-based) is `x = j + 1`, `y = i + 1`):
//!
//! * [`StreakTransform::Polynomial`] (`images.geotrans.PolynomialTransformation2D`, degree 2, the
//!   NLOS files): `[xn yn 1] = [x y 1] inv(T_xy)`, `m = [1, xn, yn, xn yn, xn^2, yn^2]`,
//!   `un = A . m`, `vn = B . m`, `[u v 1] = [un vn 1] T_uv` (`A` gives the column `u`, `B` the
//!   row `v`);
//! * [`StreakTransform::Projective`] (`projective2d`, the light-in-flight files): MATLAB's forward
//!   map is `[x y w] = [u v 1] T`; `imwarp` evaluates the inverse, `[u' v' w] = [x y 1] inv(T)`,
//!   `u = u'/w`, `v = v'/w`.
//!
//! The 3 x 3 matrices follow MATLAB's row-vector convention (translation in the last row).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::LiftError;

/// The schema this reader understands.
pub const STREAK_TFORM_SCHEMA: &str = "lift-streak-tform/1";

/// How far (pixels) a sidecar's worked check point may be from this implementation's value.
pub const CHECK_POINT_TOLERANCE_PX: f64 = 1e-9;

/// A 3 x 3 matrix in MATLAB's row-vector convention, `[x' y' w'] = [x y 1] * T`.
type Matrix3 = [[f64; 3]; 3];

/// The distortion model: output (rectified) pixel to input (raw) location.
#[derive(Debug, Clone, PartialEq)]
pub enum StreakTransform {
    /// Degree-2 inverse polynomial with input and output normalisations.
    Polynomial {
        /// Coefficients of `u` over `[1, xn, yn, xn yn, xn^2, yn^2]`.
        a: [f64; 6],
        /// Coefficients of `v`.
        b: [f64; 6],
        /// The normalisation of the output coordinates, `normTransformXY.T`.
        norm_xy: Matrix3,
        /// The de-normalisation to input coordinates, `normTransformUV.T`.
        norm_uv: Matrix3,
        /// `inv(norm_xy)`, computed once.
        norm_xy_inverse: Matrix3,
    },
    /// A projective map; `inverse` is `inv(T)`, what `imwarp` evaluates.
    Projective {
        /// MATLAB's forward matrix `T` (input to output).
        forward: Matrix3,
        /// `inv(T)` (output to input).
        inverse: Matrix3,
    },
}

impl StreakTransform {
    /// The degree-2 polynomial inverse map from its MATLAB fields.
    ///
    /// # Errors
    /// A non-finite coefficient or a singular normalisation.
    pub fn polynomial(
        a: [f64; 6],
        b: [f64; 6],
        norm_xy: Matrix3,
        norm_uv: Matrix3,
    ) -> Result<Self, String> {
        check_finite(a.iter().chain(&b).chain(norm_xy.iter().flatten()))?;
        check_finite(norm_uv.iter().flatten())?;
        let norm_xy_inverse = invert(&norm_xy).ok_or("normTransformXY is singular")?;
        Ok(StreakTransform::Polynomial {
            a,
            b,
            norm_xy,
            norm_uv,
            norm_xy_inverse,
        })
    }

    /// The projective map with MATLAB's forward matrix `forward`.
    ///
    /// # Errors
    /// A non-finite entry or a singular matrix.
    pub fn projective(forward: Matrix3) -> Result<Self, String> {
        check_finite(forward.iter().flatten())?;
        let inverse = invert(&forward).ok_or("the projective matrix T is singular")?;
        Ok(StreakTransform::Projective { forward, inverse })
    }

    /// The raw-image location `(u, v)` (1-based column, row) that output pixel `(x, y)` samples.
    #[inline]
    pub fn source_location(&self, x: f64, y: f64) -> (f64, f64) {
        match self {
            StreakTransform::Polynomial {
                a,
                b,
                norm_uv,
                norm_xy_inverse,
                ..
            } => {
                let (xn, yn, _) = row_times(x, y, norm_xy_inverse);
                let m = [1.0, xn, yn, xn * yn, xn * xn, yn * yn];
                let un: f64 = a.iter().zip(&m).map(|(c, t)| c * t).sum();
                let vn: f64 = b.iter().zip(&m).map(|(c, t)| c * t).sum();
                let (u, v, _) = row_times(un, vn, norm_uv);
                (u, v)
            }
            StreakTransform::Projective { inverse, .. } => {
                let (uh, vh, w) = row_times(x, y, inverse);
                (uh / w, vh / w)
            }
        }
    }

    /// The MATLAB class this model stands for.
    pub fn matlab_class(&self) -> &'static str {
        match self {
            StreakTransform::Polynomial { .. } => "images.geotrans.PolynomialTransformation2D",
            StreakTransform::Projective { .. } => "projective2d",
        }
    }
}

/// `[x y 1] * t`.
#[inline]
fn row_times(x: f64, y: f64, t: &Matrix3) -> (f64, f64, f64) {
    (
        x * t[0][0] + y * t[1][0] + t[2][0],
        x * t[0][1] + y * t[1][1] + t[2][1],
        x * t[0][2] + y * t[1][2] + t[2][2],
    )
}

/// The inverse of a 3 x 3 matrix by cofactors; `None` when (numerically) singular.
fn invert(m: &Matrix3) -> Option<Matrix3> {
    let c =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let cof = [
        [c(1, 2, 1, 2), -c(1, 2, 0, 2), c(1, 2, 0, 1)],
        [-c(0, 2, 1, 2), c(0, 2, 0, 2), -c(0, 2, 0, 1)],
        [c(0, 1, 1, 2), -c(0, 1, 0, 2), c(0, 1, 0, 1)],
    ];
    let det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
    let scale = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    if !det.is_finite() || det.abs() <= 1e-14 * scale.powi(3) {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for (r, row) in inv.iter_mut().enumerate() {
        for (col, v) in row.iter_mut().enumerate() {
            // inverse = adjugate / det, adjugate = cofactor transposed.
            *v = cof[col][r] / det;
        }
    }
    Some(inv)
}

fn check_finite<'a>(values: impl Iterator<Item = &'a f64>) -> Result<(), String> {
    for v in values {
        if !v.is_finite() {
            return Err(format!("non-finite coefficient {v}"));
        }
    }
    Ok(())
}

/// A worked check point of a sidecar: output `(x, y)` maps to input `(u, v)`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct CheckPoint {
    /// Output column, 1-based.
    pub x: f64,
    /// Output row, 1-based.
    pub y: f64,
    /// Input column.
    pub u: f64,
    /// Input row.
    pub v: f64,
}

/// A `lift-streak-tform/1` sidecar: the transforms it holds, checked against their worked points.
#[derive(Debug, Clone)]
pub struct StreakSidecar {
    /// The file it was read from.
    pub path: PathBuf,
    /// Its `dataset` label (`LetterN`, `LIF/DeSense_Ver`).
    pub dataset: String,
    /// The `[rows, cols]` of the image it applies to, when the sidecar states it.
    pub image_shape: Option<[usize; 2]>,
    /// The time-bin width the sidecar gives (ps), if any.
    pub dt_ps: Option<f64>,
    /// Every transform by its MATLAB field name (`streak_tform`, `streak_tform_500ps`), with its
    /// check points.
    pub transforms: BTreeMap<String, (StreakTransform, Vec<CheckPoint>)>,
}

#[derive(Deserialize)]
struct SidecarJson {
    schema: String,
    dataset: String,
    #[serde(default)]
    applies_to: Option<AppliesToJson>,
    #[serde(default)]
    dt_ps: Option<f64>,
    transforms: BTreeMap<String, TransformJson>,
}

#[derive(Deserialize)]
struct AppliesToJson {
    #[serde(default)]
    shape: Option<[usize; 2]>,
}

#[derive(Deserialize)]
#[serde(tag = "type")]
enum TransformJson {
    #[serde(rename = "polynomial2d_inverse")]
    Polynomial {
        degree: u32,
        #[serde(rename = "A")]
        a: [f64; 6],
        #[serde(rename = "B")]
        b: [f64; 6],
        #[serde(rename = "normTransformXY")]
        norm_xy: AffineJson,
        #[serde(rename = "normTransformUV")]
        norm_uv: AffineJson,
        #[serde(default)]
        check_points: Vec<CheckPoint>,
    },
    #[serde(rename = "projective2d")]
    Projective {
        #[serde(rename = "T")]
        t: Matrix3,
        #[serde(default)]
        check_points: Vec<CheckPoint>,
    },
}

#[derive(Deserialize)]
struct AffineJson {
    #[serde(rename = "T")]
    t: Matrix3,
}

impl StreakSidecar {
    /// Reads and checks the sidecar at `path`: the schema, every transform's parameters, and every
    /// worked check point to [`CHECK_POINT_TOLERANCE_PX`].
    ///
    /// # Errors
    /// [`LiftError::Sidecar`] naming the file and what is wrong.
    pub fn read(path: &Path) -> Result<Self, LiftError> {
        let bad = |reason: String| LiftError::Sidecar {
            path: path.to_path_buf(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
        let json: SidecarJson =
            serde_json::from_str(&text).map_err(|e| bad(format!("not a valid sidecar: {e}")))?;
        if json.schema != STREAK_TFORM_SCHEMA {
            return Err(bad(format!(
                "schema {:?}, expected {STREAK_TFORM_SCHEMA:?}",
                json.schema
            )));
        }
        if let Some(dt) = json.dt_ps {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(bad(format!("dt_ps {dt} is not a positive number")));
            }
        }
        let mut transforms = BTreeMap::new();
        for (name, t) in json.transforms {
            let (model, points) = match t {
                TransformJson::Polynomial {
                    degree,
                    a,
                    b,
                    norm_xy,
                    norm_uv,
                    check_points,
                } => {
                    if degree != 2 {
                        return Err(bad(format!("{name}: degree {degree}, only 2 is supported")));
                    }
                    let m = StreakTransform::polynomial(a, b, norm_xy.t, norm_uv.t)
                        .map_err(|e| bad(format!("{name}: {e}")))?;
                    (m, check_points)
                }
                TransformJson::Projective { t, check_points } => (
                    StreakTransform::projective(t).map_err(|e| bad(format!("{name}: {e}")))?,
                    check_points,
                ),
            };
            for p in &points {
                let (u, v) = model.source_location(p.x, p.y);
                let err = (u - p.u).abs().max((v - p.v).abs());
                if err.is_nan() || err > CHECK_POINT_TOLERANCE_PX {
                    return Err(bad(format!(
                        "{name}: check point (x {}, y {}) maps to (u {u}, v {v}), the sidecar says (u {}, v {}): off by {err:e} px",
                        p.x, p.y, p.u, p.v
                    )));
                }
            }
            transforms.insert(name, (model, points));
        }
        Ok(StreakSidecar {
            path: path.to_path_buf(),
            dataset: json.dataset,
            image_shape: json.applies_to.and_then(|a| a.shape),
            dt_ps: json.dt_ps,
            transforms,
        })
    }

    /// The transform `name` (LIFT's code uses `streak_tform`).
    ///
    /// # Errors
    /// [`LiftError::Sidecar`] when the sidecar has no such transform.
    pub fn transform(&self, name: &str) -> Result<&StreakTransform, LiftError> {
        self.transforms
            .get(name)
            .map(|(t, _)| t)
            .ok_or_else(|| LiftError::Sidecar {
                path: self.path.clone(),
                reason: format!(
                    "no transform {name:?} (it has {:?})",
                    self.transforms.keys().collect::<Vec<_>>()
                ),
            })
    }
}

/// The sidecar LIFT's data put next to `mat`: `NAME.streak_tform.json` for `NAME.mat`.
pub fn default_sidecar_path(mat: &Path) -> PathBuf {
    mat.with_extension("streak_tform.json")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_is_exact_on_a_known_matrix() {
        let m = [[2.0, 0.0, 0.0], [0.0, 4.0, 0.0], [10.0, 20.0, 1.0]];
        let inv = invert(&m).unwrap();
        let (x, y, w) = row_times(12.0, 24.0, &inv);
        assert_eq!((x, y, w), (1.0, 1.0, 1.0));
        assert!(invert(&[[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 0.0]]).is_none());
    }

    #[test]
    fn identity_polynomial_maps_points_to_themselves() {
        let norm = [[300.0, 0.0, 0.0], [0.0, 300.0, 0.0], [600.0, 400.0, 1.0]];
        let t = StreakTransform::polynomial(
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            norm,
            norm,
        )
        .unwrap();
        let (u, v) = t.source_location(123.0, 45.0);
        assert!((u - 123.0).abs() < 1e-12 && (v - 45.0).abs() < 1e-12);
    }
}
