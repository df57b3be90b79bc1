//! The plane-to-image homography of one view by the normalised DLT (Hartley and Zisserman,
//! *Multiple View Geometry*, algorithm 4.2).
//!
//! Both point sets are first moved to their centroid and scaled to a mean distance of `sqrt 2`
//! (`T_b`, `T_i`); each correspondence `(X, Y) -> (u, v)` of the normalised points gives two rows
//! of `A h = 0`,
//!
//! ```text
//! [ -X  -Y  -1   0   0   0   uX  uY  u ]
//! [  0   0   0  -X  -Y  -1   vX  vY  v ]
//! ```
//!
//! `h` (the 9 entries of `H^` row by row) is the right singular vector of the smallest singular
//! value, and `H = T_i^-1 H^ T_b`. Without the normalisation the system's condition number grows
//! with the square of the pixel coordinates.

use nalgebra::{DMatrix, Matrix2, Matrix3, Point2};

use super::CalibrationError;

/// Below this ratio of the smaller to the larger eigenvalue of the normalised points' second
/// moments, a point set is taken as collinear (exact collinearity gives rounding, ~1e-16; a
/// usable view, even seen at 80 degrees, gives more than 1e-2).
const COLLINEAR_RATIO: f64 = 1e-8;

/// Below this ratio of the second-smallest to the largest singular value, the DLT system has
/// more than one solution (exact degeneracy gives rounding; noise of a pixel does not bring a
/// valid view near it).
const RANK_RATIO: f64 = 1e-10;

/// `T` with `T (x, 1)` centred on the points' centroid at mean distance `sqrt 2`, and whether the
/// points span two directions.
fn normalisation(points: &[Point2<f64>]) -> (Matrix3<f64>, bool) {
    let n = points.len() as f64;
    let mean = points
        .iter()
        .fold(nalgebra::Vector2::zeros(), |a, p| a + p.coords)
        / n;
    let mean_distance = points.iter().map(|p| (p.coords - mean).norm()).sum::<f64>() / n;
    if mean_distance.is_nan() || mean_distance <= 0.0 {
        return (Matrix3::identity(), false);
    }
    let s = std::f64::consts::SQRT_2 / mean_distance;
    let moments = points.iter().fold(Matrix2::zeros(), |m, p| {
        let d = (p.coords - mean) * s;
        m + d * d.transpose()
    }) / n;
    let eigen = moments.symmetric_eigenvalues();
    let (small, large) = (eigen.min(), eigen.max());
    let spans = large > 0.0 && small >= COLLINEAR_RATIO * large;
    (
        Matrix3::new(s, 0.0, -s * mean.x, 0.0, s, -s * mean.y, 0.0, 0.0, 1.0),
        spans,
    )
}

fn apply(t: &Matrix3<f64>, p: &Point2<f64>) -> Point2<f64> {
    Point2::new(t[(0, 0)] * p.x + t[(0, 2)], t[(1, 1)] * p.y + t[(1, 2)])
}

/// The homography `H` with `(u, v, 1) ~ H (X, Y, 1)` of view `view`, scaled to `|H|_F = 1` with
/// `H[2][2] >= 0`.
///
/// # Errors
/// [`CalibrationError::Collinear`] when either point set lies on a line,
/// [`CalibrationError::NoHomography`] when the DLT system is rank-deficient.
pub(super) fn homography(
    view: usize,
    board: &[Point2<f64>],
    image: &[Point2<f64>],
) -> Result<Matrix3<f64>, CalibrationError> {
    let (tb, board_spans) = normalisation(board);
    let (ti, image_spans) = normalisation(image);
    for (which, spans) in [("board", board_spans), ("image", image_spans)] {
        if !spans {
            return Err(CalibrationError::Collinear { view, which });
        }
    }
    let n = board.len();
    let mut a = DMatrix::<f64>::zeros(2 * n.max(5), 9);
    for (k, (b, i)) in board.iter().zip(image).enumerate() {
        let (b, i) = (apply(&tb, b), apply(&ti, i));
        let (x, y, u, v) = (b.x, b.y, i.x, i.y);
        let rows = [
            [-x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u],
            [0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v],
        ];
        for (r, row) in rows.iter().enumerate() {
            for (c, &e) in row.iter().enumerate() {
                a[(2 * k + r, c)] = e;
            }
        }
    }
    // Four points give 8 rows; the zero rows padded above keep the thin SVD's V square (9 x 9)
    // without changing the solution.
    let svd = a.svd(false, true);
    let v_t = svd
        .v_t
        .as_ref()
        .ok_or(CalibrationError::NoHomography { view })?;
    let mut order: Vec<usize> = (0..9).collect();
    order.sort_by(|&p, &q| svd.singular_values[p].total_cmp(&svd.singular_values[q]));
    let (smallest, second, largest) = (
        order[0],
        svd.singular_values[order[1]],
        svd.singular_values[order[8]],
    );
    if second.is_nan() || second <= RANK_RATIO * largest {
        return Err(CalibrationError::NoHomography { view });
    }
    let h = v_t.row(smallest);
    let h_normalised = Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);
    let ti_inv = ti
        .try_inverse()
        .ok_or(CalibrationError::NoHomography { view })?;
    let mut h = ti_inv * h_normalised * tb;
    let norm = h.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return Err(CalibrationError::NoHomography { view });
    }
    h /= if h[(2, 2)] < 0.0 { -norm } else { norm };
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(h: &Matrix3<f64>, p: &Point2<f64>) -> Point2<f64> {
        let q = h * nalgebra::Vector3::new(p.x, p.y, 1.0);
        Point2::new(q.x / q.z, q.y / q.z)
    }

    #[test]
    fn recovers_a_known_homography_and_refuses_collinear_points() {
        let truth = Matrix3::new(820.0, 35.0, 300.0, -20.0, 790.0, 260.0, 0.2, -0.1, 1.0);
        let board: Vec<_> = (0..30)
            .map(|k| Point2::new((k % 6) as f64 * 0.03, (k / 6) as f64 * 0.03))
            .collect();
        let image: Vec<_> = board.iter().map(|p| map(&truth, p)).collect();
        let h = homography(0, &board, &image).unwrap();
        for (b, i) in board.iter().zip(&image) {
            assert!((map(&h, b) - i).norm() < 1e-9, "{:?}", map(&h, b));
        }
        // The minimal case: four points.
        let four = [board[0], board[5], board[24], board[29]];
        let four_img: Vec<_> = four.iter().map(|p| map(&truth, p)).collect();
        let h4 = homography(0, &four, &four_img).unwrap();
        assert!((map(&h4, &board[14]) - image[14]).norm() < 1e-8);
        // One row of the board: collinear.
        let line = &board[..6];
        let e = homography(3, line, &image[..6]).unwrap_err();
        assert!(
            matches!(
                e,
                CalibrationError::Collinear {
                    view: 3,
                    which: "board"
                }
            ),
            "{e}"
        );
        // Three of four points on a line: no unique homography.
        let three_on_a_line = [board[0], board[1], board[2], board[29]];
        let img: Vec<_> = three_on_a_line.iter().map(|p| map(&truth, p)).collect();
        let e = homography(1, &three_on_a_line, &img).unwrap_err();
        assert!(
            matches!(e, CalibrationError::NoHomography { view: 1 }),
            "{e}"
        );
    }
}
