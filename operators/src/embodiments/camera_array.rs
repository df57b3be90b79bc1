//! [`CameraArray`]: cameras that each record a few nonlocal coefficients of an overlapping window
//! of the scene.

use std::sync::Arc;

use super::{CodeKind, SinglePixel};
use crate::algebra::{Compose, Crop, Stack};
use crate::operator::forward_kernels;
use crate::{LinearOperator, OperatorError, Scalar, SharedOperator};

/// One camera of a [`CameraArray`]: the window of the scene it sees and what it records of it.
#[derive(Debug, Clone)]
pub struct ArrayCamera<T: Scalar> {
    /// Top-left corner of the window in the scene, `[row, column]`.
    pub offset: [usize; 2],
    /// The camera's measurement operator; its domain is the window's shape `[wy, wx]`.
    pub measure: SharedOperator<T>,
}

/// A camera array: camera `c` records `A_c W_c x`, where `W_c` crops its (possibly overlapping)
/// window of the `ny x nx` scene and `A_c` is its own nonlocal measurement (codes, a PSF, a lenslet):
///
/// ```text
/// forward  y = [A_1 W_1 x; ..; A_C W_C x]       adjoint  x = sum_c W_c^T A_c^H y_c
/// ```
///
/// Built as `VStack(Compose(A_c, Crop_c))`, so the adjoint is exact by construction and the cameras
/// run in parallel.
#[derive(Debug, Clone)]
pub struct CameraArray<T: Scalar> {
    op: Stack<T>,
    cameras: usize,
}

impl<T: Scalar> CameraArray<T> {
    /// The array of `cameras` over a scene of `scene = [ny, nx]`.
    pub fn new(scene: [usize; 2], cameras: Vec<ArrayCamera<T>>) -> Result<Self, OperatorError> {
        let count = cameras.len();
        let parts = cameras
            .into_iter()
            .map(|c| {
                let window = c.measure.domain().clone();
                if window.ndim() != 2 {
                    return Err(OperatorError::invalid(
                        "camera domain",
                        &window,
                        "must be a 2-D window",
                    ));
                }
                let crop = Crop::new(scene, &c.offset, window)?;
                Ok(Arc::new(Compose::new(c.measure, Arc::new(crop))?) as SharedOperator<T>)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(CameraArray {
            op: Stack::vertical(parts)?,
            cameras: count,
        })
    }

    /// A `grid = [gy, gx]` array of cameras with `window`-sized fields of view spread evenly over the
    /// scene (overlapping when `gy wy > ny` or `gx wx > nx`), each recording `codes` seeded random
    /// binary codes of its window (camera `c` uses view index `c`).
    pub fn with_random_codes(
        scene: [usize; 2],
        grid: [usize; 2],
        window: [usize; 2],
        codes: usize,
        kind: CodeKind,
        seed: u64,
    ) -> Result<Self, OperatorError> {
        if grid[0] == 0 || grid[1] == 0 {
            return Err(OperatorError::invalid(
                "grid",
                format!("{grid:?}"),
                "needs a camera",
            ));
        }
        let start = |axis: usize, g: usize| -> Result<usize, OperatorError> {
            let free = scene[axis].checked_sub(window[axis]).ok_or_else(|| {
                OperatorError::invalid(
                    "window",
                    format!("{window:?}"),
                    format!("larger than the scene {scene:?}"),
                )
            })?;
            Ok(if grid[axis] == 1 {
                free / 2
            } else {
                (g * free + (grid[axis] - 1) / 2) / (grid[axis] - 1)
            })
        };
        let mut cameras = Vec::with_capacity(grid[0] * grid[1]);
        for gy in 0..grid[0] {
            for gx in 0..grid[1] {
                let view = (gy * grid[1] + gx) as u64;
                cameras.push(ArrayCamera {
                    offset: [start(0, gy)?, start(1, gx)?],
                    measure: Arc::new(SinglePixel::new(window, codes, kind, seed, view)?),
                });
            }
        }
        CameraArray::new(scene, cameras)
    }

    /// Number of cameras.
    pub fn cameras(&self) -> usize {
        self.cameras
    }
}

impl<T: Scalar> LinearOperator<T> for CameraArray<T> {
    forward_kernels!(shapes s => s.op);
    fn name(&self) -> String {
        format!("CameraArray[{}]", self.cameras)
    }
}
