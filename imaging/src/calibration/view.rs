//! [`CalibrationView`]: the corners of a planar target seen in one image, and
//! [`checkerboard_points`] for the usual grid.

use nalgebra::Point2;

use super::CalibrationError;

/// Corners a homography needs (four points in general position fix its eight degrees of
/// freedom).
pub const MIN_CORNERS_PER_VIEW: usize = 4;

/// One image of a planar calibration target: the target's points `(X, Y)` in its own plane
/// (`Z = 0`, any unit: the poses come out in that unit) and where each was detected in the image,
/// `(u, v)` in pixels (OpenCV's convention: `u` along columns, pixel centres at integers).
/// Corners the detector missed are simply left out of both lists.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationView {
    board: Vec<Point2<f64>>,
    image: Vec<Point2<f64>>,
}

impl CalibrationView {
    /// The view whose `board[i]` was seen at `image[i]`. `index` is the view's number in the
    /// caller's list, used only to name it in errors.
    ///
    /// # Errors
    /// Lists of different lengths, fewer than [`MIN_CORNERS_PER_VIEW`] corners, a coordinate
    /// that is not finite. (Collinear corners are refused by [`calibrate`](super::calibrate),
    /// which normalises them first.)
    pub fn new(
        index: usize,
        board: Vec<Point2<f64>>,
        image: Vec<Point2<f64>>,
    ) -> Result<Self, CalibrationError> {
        if board.len() != image.len() {
            return Err(CalibrationError::LengthMismatch {
                view: index,
                board: board.len(),
                image: image.len(),
            });
        }
        if board.len() < MIN_CORNERS_PER_VIEW {
            return Err(CalibrationError::TooFewCorners {
                view: index,
                found: board.len(),
                needed: MIN_CORNERS_PER_VIEW,
            });
        }
        for (which, points) in [("board", &board), ("image", &image)] {
            if let Some((i, p)) = points
                .iter()
                .enumerate()
                .find(|(_, p)| !(p.x.is_finite() && p.y.is_finite()))
            {
                return Err(CalibrationError::NotFinite {
                    view: index,
                    which,
                    index: i,
                    x: p.x,
                    y: p.y,
                });
            }
        }
        Ok(CalibrationView { board, image })
    }

    /// The target's points in its plane.
    pub fn board(&self) -> &[Point2<f64>] {
        &self.board
    }

    /// The detected corners, in pixels.
    pub fn image(&self) -> &[Point2<f64>] {
        &self.image
    }

    /// The number of corners.
    pub fn len(&self) -> usize {
        self.board.len()
    }

    /// Whether the view has no corners (never true of a constructed view).
    pub fn is_empty(&self) -> bool {
        self.board.is_empty()
    }
}

/// The inner corners of a checkerboard with `cols x rows` inner corners and squares of side
/// `square`, row by row from the origin: `(j square, i square)` for row `i`, column `j` (the
/// order of OpenCV's `findChessboardCorners`).
///
/// # Errors
/// Fewer than 2 corners along either side, or a square side that is not positive and finite.
pub fn checkerboard_points(
    cols: usize,
    rows: usize,
    square: f64,
) -> Result<Vec<Point2<f64>>, CalibrationError> {
    if cols < 2 || rows < 2 {
        return Err(CalibrationError::parameter(
            "checkerboard",
            format!("{cols} x {rows}"),
            "needs at least 2 x 2 inner corners",
        ));
    }
    if !(square.is_finite() && square > 0.0) {
        return Err(CalibrationError::parameter(
            "square",
            square,
            "must be positive and finite",
        ));
    }
    Ok((0..rows)
        .flat_map(|i| (0..cols).map(move |j| Point2::new(j as f64 * square, i as f64 * square)))
        .collect())
}
