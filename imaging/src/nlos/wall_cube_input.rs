//! [`MeasuredTransient`]: a non-confocal transient on a measured wall, read from the wall cube
//! that `clip lift` (or [`crate::lift::WallCubeFiles`]) writes: `wall_cube.npy` and its sidecar
//! `wall_cube.json` (schema [`WALL_CUBE_SCHEMA`]).

use std::path::{Path, PathBuf};

use crate::io::{read_json, read_npy, IoError};
use crate::lift::{WallCubeSidecar, WALL_CUBE_SCHEMA};

use clip_operators::physics::ROUNDED_SPEED_OF_LIGHT;

use super::{Illumination, NlosError, RelayWall, TimeAxis};

/// A transient `[wall points, bins]` (time referenced to the wall) with its wall, laser spot and
/// time axis, ready for the non-confocal reconstructions.
#[derive(Debug, Clone)]
pub struct MeasuredTransient {
    /// `data[p * bins + t]`.
    pub data: Vec<f64>,
    /// The wall (LIFT's `grid_pos`, normals from the grid).
    pub wall: RelayWall,
    /// The laser spot (normal: the wall's mean normal there, `+z` side).
    pub illumination: Illumination,
    /// Bins of `c dt`, bin 0 at the path `ReceiveDelay c dt`.
    pub time: TimeAxis,
    /// LIFT's time-zero correction, bins.
    pub receive_delay_bins: f64,
    /// The cube's source file (for reports).
    pub source: PathBuf,
}

impl MeasuredTransient {
    /// Reads a wall cube from its sidecar (`wall_cube.json`) or its `.npy` (the sidecar beside it).
    ///
    /// # Errors
    /// A missing or unreadable file, another schema, a cube whose shape differs from the
    /// sidecar's, a cube without wall geometry (light-in-flight cubes have none), time not
    /// referenced to the wall, no bin width, or non-finite positions or values.
    pub fn read_wall_cube(path: &Path) -> Result<Self, NlosError> {
        let sidecar_path = if path.extension().is_some_and(|e| e == "npy") {
            path.with_extension("json")
        } else {
            path.to_path_buf()
        };
        let field = |name: &str, reason: String| {
            NlosError::from(IoError::field(&sidecar_path, name, reason))
        };
        let sidecar: WallCubeSidecar = read_json(&sidecar_path, "wall-cube sidecar")?;
        if sidecar.schema != WALL_CUBE_SCHEMA {
            return Err(field(
                "schema",
                format!("is {:?}, expected {WALL_CUBE_SCHEMA:?}", sidecar.schema),
            ));
        }
        let [rows, cols, nt] = sidecar.shape;
        let cube_path = sidecar_path
            .parent()
            .unwrap_or(Path::new("."))
            .join(&sidecar.cube_file);
        let cube = read_npy(&cube_path)?;
        if cube.shape.dims() != [rows, cols, nt] {
            return Err(field(
                "shape",
                format!(
                    "is {:?} but {} has shape {}",
                    sidecar.shape,
                    cube_path.display(),
                    cube.shape
                ),
            ));
        }
        Self::from_wall_cube(cube.data, &sidecar, cube_path).map_err(|e| match e {
            NlosError::Io(IoError::Field { field, reason, .. }) => {
                IoError::field(&sidecar_path, field, reason).into()
            }
            other => other,
        })
    }

    /// The transient of a wall cube already in memory (`data` `[K, P, nt]` as its `sidecar`
    /// describes, for example a [`crate::lift::LiftRun`]'s), `source` naming it in reports.
    ///
    /// # Errors
    /// As [`read_wall_cube`](Self::read_wall_cube) for the sidecar's fields and the values.
    pub fn from_wall_cube(
        data: Vec<f64>,
        sidecar: &WallCubeSidecar,
        source: PathBuf,
    ) -> Result<Self, NlosError> {
        let field =
            |name: &str, reason: String| NlosError::from(IoError::field(&source, name, reason));
        let [rows, cols, nt] = sidecar.shape;
        if data.len() != rows * cols * nt {
            return Err(field(
                "shape",
                format!(
                    "is {:?} but the cube holds {} values",
                    sidecar.shape,
                    data.len()
                ),
            ));
        }
        let grid_pos = sidecar.grid_pos.clone().ok_or_else(|| {
            field(
                "grid_pos",
                "is missing: the cube has no wall geometry".into(),
            )
        })?;
        if !sidecar.time_reference.starts_with("wall") {
            return Err(field(
                "time_reference",
                format!(
                    "is {:?}: NLOS needs the cube unwarped to wall time",
                    sidecar.time_reference
                ),
            ));
        }
        let bin_m = sidecar
            .c_dt_m
            .ok_or_else(|| field("c_dt_m", "is missing: the bin width is not stated".into()))?;
        let laser = sidecar
            .laser_pos
            .ok_or_else(|| field("laser_pos", "is missing".into()))?;
        let delay = sidecar.receive_delay_bins.unwrap_or(0.0);
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            return Err(field(
                "cube",
                format!("holds a non-finite value at index {i}"),
            ));
        }
        let wall = RelayWall::from_grid(grid_pos, rows, cols)?;
        let time = TimeAxis::from_path_lengths(nt, bin_m, delay * bin_m, ROUNDED_SPEED_OF_LIGHT)?;
        Ok(MeasuredTransient {
            data,
            illumination: Illumination::Spot {
                position: laser,
                normal: [0.0, 0.0, 1.0],
            },
            wall,
            time,
            receive_delay_bins: delay,
            source,
        })
    }

    /// The laser spot.
    pub fn laser(&self) -> [f64; 3] {
        match self.illumination {
            Illumination::Spot { position, .. } => position,
            Illumination::Confocal => [0.0; 3],
        }
    }
}
