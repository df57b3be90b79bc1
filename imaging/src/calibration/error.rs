//! [`CalibrationError`]: why a set of corners cannot be calibrated.

use clip_operators::ParameterError;

use crate::io::IoError;

/// Why a calibration was refused; each variant names the view (its index in the input, from 0)
/// or the parameter at fault.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// Fewer views than Zhang's method needs (three: each view gives two equations on the five
    /// entries of `B = K^-T K^-1` up to scale, and three views over-determine them).
    #[error("{found} views given; calibration needs at least {needed}, with the board tilted differently in each")]
    TooFewViews {
        /// Views given.
        found: usize,
        /// Views needed.
        needed: usize,
    },
    /// A view has fewer corners than a homography needs.
    #[error("view {view}: {found} corners; a homography needs at least {needed}")]
    TooFewCorners {
        /// The view.
        view: usize,
        /// Corners given.
        found: usize,
        /// Corners needed.
        needed: usize,
    },
    /// A view's board and image point lists differ in length.
    #[error("view {view}: {board} board points but {image} image points")]
    LengthMismatch {
        /// The view.
        view: usize,
        /// Board points.
        board: usize,
        /// Image points.
        image: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("view {view}: {which} point {index} is not finite ({x}, {y})")]
    NotFinite {
        /// The view.
        view: usize,
        /// `"board"` or `"image"`.
        which: &'static str,
        /// The point.
        index: usize,
        /// Its first coordinate.
        x: f64,
        /// Its second coordinate.
        y: f64,
    },
    /// A view's board or image points lie on one line (or coincide), so they determine no
    /// homography.
    #[error("view {view}: the {which} points are collinear; a view needs corners spanning two directions")]
    Collinear {
        /// The view.
        view: usize,
        /// `"board"` or `"image"`.
        which: &'static str,
    },
    /// The corners of a view determine no unique homography (three or more of four points on a
    /// line, or a degenerate board-to-image correspondence).
    #[error("view {view}: the corners do not determine a homography (rank-deficient DLT system)")]
    NoHomography {
        /// The view.
        view: usize,
    },
    /// The views together do not determine the intrinsics: boards parallel to each other (Zhang's
    /// degenerate configuration) or parallel to the image plane in all views, so the closed form
    /// has no positive-definite solution or the refinement's normal matrix is singular.
    #[error("the views do not determine the intrinsics: {reason}")]
    Degenerate {
        /// Which check failed.
        reason: String,
    },
    /// A parameter of the calibration is out of range (the parameter error every crate of clip
    /// shares).
    #[error(transparent)]
    InvalidParameter(#[from] ParameterError),
    /// A corner file could not be read, or is not a valid corner file.
    #[error(transparent)]
    Io(#[from] IoError),
}

impl CalibrationError {
    /// Shorthand for [`CalibrationError::InvalidParameter`].
    pub fn parameter(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        ParameterError::new(name, value, reason).into()
    }
}
