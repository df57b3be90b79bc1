//! Zhang's closed form: the intrinsics from the views' homographies, each view's pose from its
//! homography and the intrinsics, and the radial distortion by linear least squares
//! (Z. Zhang, "A flexible new technique for camera calibration", IEEE TPAMI 22(11), 2000,
//! sections 3.1 and 3.3).
//!
//! With `H = [h1 h2 h3] ~ K [r1 r2 t]` and `r1, r2` orthonormal, `B = K^-T K^-1` satisfies
//!
//! ```text
//! h1^T B h2 = 0,    h1^T B h1 - h2^T B h2 = 0
//! ```
//!
//! two linear equations per view in the entries of `B`. With zero skew (as OpenCV's
//! `calibrateCamera`), `B12 = 0` and
//!
//! ```text
//! B = [ 1/fx^2       0         -cx/fx^2                 ]
//!     [ 0            1/fy^2    -cy/fy^2                 ]
//!     [ -cx/fx^2    -cy/fy^2   cx^2/fx^2 + cy^2/fy^2 + 1 ]   (times lambda > 0)
//! ```
//!
//! so `b = (B11, B22, B13, B23, B33)` is the null vector of the stacked `2m x 5` system, and
//! `cx = -B13/B11`, `cy = -B23/B22`, `lambda = B33 - B13^2/B11 - B23^2/B22`,
//! `fx = sqrt(lambda/B11)`, `fy = sqrt(lambda/B22)`. The homographies are taken in pixel
//! coordinates scaled by the image size (`N H` with `N` a scale and shift to about `[-1, 1]`),
//! which keeps zero skew and makes the system well conditioned; `K = N^-1 K'`.
//!
//! The pose of a view: `r1 = s K^-1 h1`, `r2 = s K^-1 h2`, `r3 = r1 x r2`, `t = s K^-1 h3` with
//! `s = 2 / (|K^-1 h1| + |K^-1 h2|)`, its sign chosen to put the board in front of the camera,
//! and `[r1 r2 r3]` replaced by the nearest rotation (`U V^T` of its SVD).
//!
//! The distortion: for each corner, with `(u, v)` its projection without distortion and
//! `r^2 = x^2 + y^2` in normalised coordinates, `(u - cx) (k1 r^2 + k2 r^4) = u_d - u` and likewise
//! in `v`, solved for `(k1, k2)` by least squares.

use nalgebra::{DMatrix, Matrix3, Point2, Rotation3, Vector3};

use super::{CalibrationError, CalibrationView};

/// Below this ratio of the second-smallest to the largest singular value of the `2m x 5`
/// system, `B` is not determined (exactly parallel boards give rounding).
const RANK_RATIO: f64 = 1e-10;

/// Pinhole intrinsics without distortion, `(fx, fy, cx, cy)`.
pub(super) type Pinhole = [f64; 4];

/// `N` mapping pixels of a `width x height` image to about `[-1, 1]`, and its inverse.
fn pixel_normalisation(image_size: (usize, usize)) -> (Matrix3<f64>, Matrix3<f64>) {
    let (w, h) = (image_size.0 as f64, image_size.1 as f64);
    let s = 0.5 * (w + h) * 0.5;
    let (mx, my) = (0.5 * (w - 1.0), 0.5 * (h - 1.0));
    let n = Matrix3::new(1.0 / s, 0.0, -mx / s, 0.0, 1.0 / s, -my / s, 0.0, 0.0, 1.0);
    let n_inv = Matrix3::new(s, 0.0, mx, 0.0, s, my, 0.0, 0.0, 1.0);
    (n, n_inv)
}

/// The five `B` coefficients `(B11, B22, B13, B23, B33)` of `h_i^T B h_j` (zero skew).
fn v_row(h: &Matrix3<f64>, i: usize, j: usize) -> [f64; 5] {
    let (a, b) = (h.column(i), h.column(j));
    [
        a[0] * b[0],
        a[1] * b[1],
        a[2] * b[0] + a[0] * b[2],
        a[2] * b[1] + a[1] * b[2],
        a[2] * b[2],
    ]
}

/// The zero-skew intrinsics from the homographies of views of one image size.
///
/// # Errors
/// [`CalibrationError::Degenerate`] when the system is rank-deficient or its solution is not a
/// camera (`B` not positive definite).
pub(super) fn intrinsics_from_homographies(
    homographies: &[Matrix3<f64>],
    image_size: (usize, usize),
) -> Result<Pinhole, CalibrationError> {
    let (n, n_inv) = pixel_normalisation(image_size);
    let m = homographies.len();
    let mut v = DMatrix::<f64>::zeros((2 * m).max(5), 5);
    for (k, h) in homographies.iter().enumerate() {
        let h = n * h;
        let h = h / h.norm();
        let (v12, v11, v22) = (v_row(&h, 0, 1), v_row(&h, 0, 0), v_row(&h, 1, 1));
        for c in 0..5 {
            v[(2 * k, c)] = v12[c];
            v[(2 * k + 1, c)] = v11[c] - v22[c];
        }
    }
    let svd = v.svd(false, true);
    let v_t = svd
        .v_t
        .as_ref()
        .ok_or_else(|| CalibrationError::Degenerate {
            reason: "the SVD of the closed-form system failed".into(),
        })?;
    let mut order: Vec<usize> = (0..5).collect();
    order.sort_by(|&p, &q| svd.singular_values[p].total_cmp(&svd.singular_values[q]));
    let (second, largest) = (svd.singular_values[order[1]], svd.singular_values[order[4]]);
    if second.is_nan() || second <= RANK_RATIO * largest {
        return Err(CalibrationError::Degenerate {
            reason: "the boards' orientations leave the closed-form system rank-deficient \
                     (boards parallel to each other?)"
                .into(),
        });
    }
    let b = v_t.row(order[0]);
    let sign = if b[0] < 0.0 { -1.0 } else { 1.0 };
    let (b11, b22, b13, b23, b33) = (
        sign * b[0],
        sign * b[1],
        sign * b[2],
        sign * b[3],
        sign * b[4],
    );
    let lambda = b33 - b13 * b13 / b11 - b23 * b23 / b22;
    if !(b11 > 0.0 && b22 > 0.0 && lambda > 0.0) {
        return Err(CalibrationError::Degenerate {
            reason: "the closed form gives no positive-definite K^-T K^-1 (too few distinct \
                     board tilts for the corner noise)"
                .into(),
        });
    }
    let k_normalised = Matrix3::new(
        (lambda / b11).sqrt(),
        0.0,
        -b13 / b11,
        0.0,
        (lambda / b22).sqrt(),
        -b23 / b22,
        0.0,
        0.0,
        1.0,
    );
    let k = n_inv * k_normalised;
    let pinhole = [k[(0, 0)], k[(1, 1)], k[(0, 2)], k[(1, 2)]];
    if pinhole.iter().any(|v| !v.is_finite()) {
        return Err(CalibrationError::Degenerate {
            reason: "the closed-form intrinsics are not finite".into(),
        });
    }
    Ok(pinhole)
}

/// The inverse of the zero-skew `K`.
fn k_inverse(k: &Pinhole) -> Matrix3<f64> {
    let [fx, fy, cx, cy] = *k;
    Matrix3::new(
        1.0 / fx,
        0.0,
        -cx / fx,
        0.0,
        1.0 / fy,
        -cy / fy,
        0.0,
        0.0,
        1.0,
    )
}

/// The board-to-camera pose `(R, t)` of a view from its homography.
pub(super) fn pose_from_homography(
    h: &Matrix3<f64>,
    k: &Pinhole,
) -> (Rotation3<f64>, Vector3<f64>) {
    let k_inv = k_inverse(k);
    let (a1, a2, a3) = (
        k_inv * h.column(0),
        k_inv * h.column(1),
        k_inv * h.column(2),
    );
    let mut s = 2.0 / (a1.norm() + a2.norm());
    if (s * a3).z < 0.0 {
        s = -s;
    }
    let (r1, r2) = (s * a1, s * a2);
    let m = Matrix3::from_columns(&[r1, r2, r1.cross(&r2)]);
    let svd = m.svd(true, true);
    let (u, v_t) = (
        svd.u.unwrap_or_else(Matrix3::identity),
        svd.v_t.unwrap_or_else(Matrix3::identity),
    );
    let mut r = u * v_t;
    if r.determinant() < 0.0 {
        let mut u = u;
        u.column_mut(2).neg_mut();
        r = u * v_t;
    }
    (Rotation3::from_matrix_unchecked(r), s * a3)
}

/// The `terms` (0, 1 or 2) radial coefficients `(k1, k2)` that best explain the corners' offsets
/// from their undistorted projections, zero for the terms not estimated or when the corners lie
/// too near the centre to tell.
pub(super) fn radial_distortion(
    views: &[CalibrationView],
    poses: &[(Rotation3<f64>, Vector3<f64>)],
    k: &Pinhole,
    terms: usize,
) -> (f64, f64) {
    if terms == 0 {
        return (0.0, 0.0);
    }
    let [fx, fy, cx, cy] = *k;
    // Normal equations of D k = d, accumulated.
    let (mut a, mut rhs) = (
        nalgebra::Matrix2::<f64>::zeros(),
        nalgebra::Vector2::<f64>::zeros(),
    );
    for (view, (r, t)) in views.iter().zip(poses) {
        for (b, i) in view.board().iter().zip(view.image()) {
            let p = r * Vector3::new(b.x, b.y, 0.0) + t;
            if p.z <= 0.0 {
                continue;
            }
            let (x, y) = (p.x / p.z, p.y / p.z);
            let r2 = x * x + y * y;
            let ideal = Point2::new(fx * x + cx, fy * y + cy);
            for (offset, observed, ideal) in
                [(ideal.x - cx, i.x, ideal.x), (ideal.y - cy, i.y, ideal.y)]
            {
                let row = nalgebra::Vector2::new(offset * r2, offset * r2 * r2);
                a += row * row.transpose();
                rhs += row * (observed - ideal);
            }
        }
    }
    let solved = if terms == 1 {
        (a[(0, 0)] > 0.0).then(|| (rhs[0] / a[(0, 0)], 0.0))
    } else {
        a.try_inverse().map(|inv| {
            let k = inv * rhs;
            (k[0], k[1])
        })
    };
    match solved {
        Some((k1, k2)) if k1.is_finite() && k2.is_finite() => (k1, k2),
        _ => (0.0, 0.0),
    }
}
