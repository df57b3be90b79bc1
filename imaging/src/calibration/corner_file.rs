//! Corner files: the detected corners of a calibration's views as JSON, read by
//! [`read_corner_file`] (and by `clip calibrate --corners FILE`).
//! The format is documented on [`CornerFileRecord`].

use std::path::Path;

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use super::{checkerboard_points, CalibrationError, CalibrationView};
use crate::io::{read_json, IoError};

/// The schema name a corner file may declare.
pub const CORNER_FILE_SCHEMA: &str = "clip-corners/1";

/// A target: a checkerboard or a list of points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum BoardSpec {
    /// `cols x rows` inner corners of squares of side `square`.
    Checkerboard {
        /// Inner corners along `X`.
        cols: usize,
        /// Inner corners along `Y`.
        rows: usize,
        /// Square side (the poses come out in its unit).
        square: f64,
    },
    /// Target points `[X, Y]` in the target's plane.
    Points(Vec<[f64; 2]>),
}

impl BoardSpec {
    fn points(&self) -> Result<Vec<Point2<f64>>, CalibrationError> {
        match self {
            BoardSpec::Checkerboard { cols, rows, square } => {
                checkerboard_points(*cols, *rows, *square)
            }
            BoardSpec::Points(p) => Ok(p.iter().map(|&[x, y]| Point2::new(x, y)).collect()),
        }
    }
}

/// One view as written in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ViewRecord {
    /// A name (the image file, say); `view N` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Where each board point was seen, `null` when it was not.
    pub corners: Vec<Option<[f64; 2]>>,
    /// This view's own target, replacing the shared one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub board: Option<BoardSpec>,
}

/// A corner file as written:
///
/// ```json
/// {
///   "schema": "clip-corners/1",
///   "image_size": [640, 480],
///   "board": { "cols": 9, "rows": 6, "square": 0.025 },
///   "views": [
///     { "name": "img_000.png", "corners": [[u, v], [u, v], null, ...] },
///     { "name": "img_001.png", "corners": [[u, v], ...], "board": [[X, Y], ...] }
///   ]
/// }
/// ```
///
/// - `board` is either a checkerboard (`cols x rows` inner corners, squares of side `square`,
///   in the order of [`checkerboard_points`]) or an explicit list of `[X, Y]` target points;
///   a view may give its own `board` (a partial or different target), which replaces the shared
///   one for that view;
/// - `corners[i]` is where board point `i` was detected, in pixels (OpenCV's convention); `null`
///   marks a corner the detector missed, which is left out;
/// - `schema` is optional; when present it must be [`CORNER_FILE_SCHEMA`]. Other keys (a `truth`
///   block written by a simulator, say) are ignored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CornerFileRecord {
    /// [`CORNER_FILE_SCHEMA`], optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// `[width, height]`, pixels.
    pub image_size: [usize; 2],
    /// The target shared by the views that give none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub board: Option<BoardSpec>,
    /// The views.
    pub views: Vec<ViewRecord>,
}

/// A corner file read and checked: the image size and the views, ready for
/// [`calibrate`](super::calibrate).
#[derive(Debug, Clone, PartialEq)]
pub struct CornerFile {
    /// `(width, height)`, pixels.
    pub image_size: (usize, usize),
    /// The views, in the file's order.
    pub views: Vec<CalibrationView>,
    /// Each view's name.
    pub names: Vec<String>,
}

impl CornerFileRecord {
    /// The checked views of the record; `path` names the file in errors.
    ///
    /// # Errors
    /// A schema other than [`CORNER_FILE_SCHEMA`], a view with no target (neither its own nor a
    /// shared one), a target and corner list of different lengths, or a view refused by
    /// [`CalibrationView::new`].
    pub fn into_corner_file(self, path: &Path) -> Result<CornerFile, CalibrationError> {
        let corrupt = |reason: String| {
            CalibrationError::Io(IoError::Corrupt {
                path: path.to_path_buf(),
                format: "corner JSON",
                reason,
            })
        };
        if let Some(schema) = &self.schema {
            if schema != CORNER_FILE_SCHEMA {
                return Err(corrupt(format!(
                    "schema {schema:?}, expected {CORNER_FILE_SCHEMA:?}"
                )));
            }
        }
        let shared = self.board.as_ref().map(BoardSpec::points).transpose()?;
        let mut views = Vec::with_capacity(self.views.len());
        let mut names = Vec::with_capacity(self.views.len());
        for (v, record) in self.views.into_iter().enumerate() {
            let name = record.name.unwrap_or_else(|| format!("view {v}"));
            let own = record.board.as_ref().map(BoardSpec::points).transpose()?;
            let board = own
                .as_ref()
                .or(shared.as_ref())
                .ok_or_else(|| corrupt(format!("{name}: no board, and no shared board")))?;
            if board.len() != record.corners.len() {
                return Err(corrupt(format!(
                    "{name}: {} corners for a board of {} points",
                    record.corners.len(),
                    board.len()
                )));
            }
            let (seen_board, seen_image): (Vec<_>, Vec<_>) = board
                .iter()
                .zip(&record.corners)
                .filter_map(|(b, c)| c.map(|[u, w]| (*b, Point2::new(u, w))))
                .unzip();
            views.push(CalibrationView::new(v, seen_board, seen_image)?);
            names.push(name);
        }
        Ok(CornerFile {
            image_size: (self.image_size[0], self.image_size[1]),
            views,
            names,
        })
    }

    /// The record of `views` (each with its own explicit target points).
    pub fn from_views(image_size: (usize, usize), views: &[CalibrationView]) -> Self {
        CornerFileRecord {
            schema: Some(CORNER_FILE_SCHEMA.into()),
            image_size: [image_size.0, image_size.1],
            board: None,
            views: views
                .iter()
                .enumerate()
                .map(|(v, view)| ViewRecord {
                    name: Some(format!("view {v}")),
                    corners: view.image().iter().map(|p| Some([p.x, p.y])).collect(),
                    board: Some(BoardSpec::Points(
                        view.board().iter().map(|p| [p.x, p.y]).collect(),
                    )),
                })
                .collect(),
        }
    }
}

/// Reads and checks a corner file (the format: [`CornerFileRecord`]).
///
/// # Errors
/// A file that cannot be read or is not JSON of the format, and the errors of
/// [`CornerFileRecord::into_corner_file`].
pub fn read_corner_file(path: &Path) -> Result<CornerFile, CalibrationError> {
    let record: CornerFileRecord = read_json(path, "corner JSON")?;
    record.into_corner_file(path)
}
