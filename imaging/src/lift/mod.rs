//! Real streak-camera data: LIFT snapshots (Feng et al., Nature Communications 2021; a streak
//! camera behind 7 cylindrical lenslets, the predecessor of ToF-CLIP) from the raw MAT-file to the
//! wall cube and a light-in-flight video.
//!
//! The chain, as LIFT's MATLAB code runs it (`../shared/data/DATA.md` sections 1-3):
//!
//! 1. [`LiftSnapshot::read`]: `image_t` (rows are time bins, columns slit pixels) and `Calib_Res`;
//!    [`StreakSidecar::read`]: the distortion model `streak_tform` from its JSON sidecar.
//! 2. [`rectify`]: `imwarp` with that model, bilinear, zero fill.
//! 3. [`normalise_like_lift`], then [`BandLayout::measure`]: cut the 7 sub-images and resample
//!    each to `N_img` samples ([`PolyphaseResampler`](crate::polyphase_resample::PolyphaseResampler)).
//!    Steps 2-3 are [`measure`].
//! 4. [`solve_wall_cube`]: `min_{x >= 0} 1/2 ||A x - b||^2 + lambda ||x||_1` with
//!    `A = PerTimeBin(LensletArray)` ([`lift_frame_model`]; the angle convention and the full
//!    correspondence with LIFT's model are in [`model`]); [`solve_wall_cube_from`] starts from a
//!    previous cube (a sweep over `lambda` or the TV weight).
//! 5. [`crop_and_normalise`] to the wall grid, [`unwarp_to_wall_time`].
//!
//! [`WallCubeFiles`] writes the cube, its sidecar and figures for the NLOS step; [`run_lift`] and
//! [`write_lift_outputs`] run the whole chain on a file.

mod bands;
mod error;
pub mod model;
mod output;
mod pipeline;
mod rectify;
mod report;
mod snapshot;
mod streak_transform;
mod wall_cube;

pub use bands::{normalise_like_lift, Band, BandLayout};
/// The seam that shares the wall cube's time bins between processes (from [`clip_operators`]).
pub use clip_operators::{BinSharing, WholeCube};
pub use error::LiftError;
pub use model::lift_frame_model;
pub use output::{WallCubeFiles, WallCubeSidecar, WALL_CUBE_SCHEMA};
pub use pipeline::{
    run_lift, run_lift_shared, write_lift_outputs, LiftJob, LiftRun, SnapshotKind, StageTime,
    LIF_DEPTH_COLUMN_1_BASED, LIF_LAMBDA, LIF_ROWS_1_BASED,
};
pub use rectify::{rectify, sample_bilinear_zero_fill};
pub use report::{LiftReport, LIFT_OBJECTIVE_DEFINITION};
pub use snapshot::{LiftCalibration, LiftSnapshot, WallGeometry};
pub use streak_transform::{
    default_sidecar_path, CheckPoint, StreakSidecar, StreakTransform, CHECK_POINT_TOLERANCE_PX,
    STREAK_TFORM_SCHEMA,
};
pub use wall_cube::{
    crop_and_normalise, signal_bins, solve_wall_cube, solve_wall_cube_from, solve_wall_cube_shared,
    unwarp_shifts, unwarp_to_wall_time, BinSelection, Precision, WallCubeParams, WallCubeSolution,
    WallCubeSolver, NLOS_LAMBDA,
};

use crate::polyphase_resample::FilterDesign;

/// The measurement a reconstruction inverts: the resampled bands of every lenslet.
#[derive(Debug, Clone)]
pub struct LiftMeasurement {
    /// `b[k, u, t]`, row-major `[lenslets, n_img, nt]` (time innermost).
    pub b: Vec<f64>,
    /// `N_img`.
    pub n_img: usize,
    /// Time bins.
    pub nt: usize,
    /// The lenslets' `Angle` (degrees).
    pub angles_deg: Vec<f64>,
    /// The bands that were cut.
    pub layout: BandLayout,
    /// The rows of `image_t` (0-based) that became the `nt` time bins.
    pub rows: Vec<usize>,
}

/// Rectifies `snapshot` with `transform`, normalises it as LIFT does, and cuts and resamples the
/// bands at `centres` (1-based rectified columns; `None`: `sub_img_cnt`) over the time `rows`
/// (0-based rows of `image_t`; `None`: all). Returns the measurement and the rectified (not
/// normalised) image.
///
/// # Errors
/// A row outside the image, centres of the wrong count, a constant image, or a filter that
/// cannot be designed.
pub fn measure(
    snapshot: &LiftSnapshot,
    transform: &StreakTransform,
    centres: Option<&[f64]>,
    rows: Option<Vec<usize>>,
    design: FilterDesign,
) -> Result<(LiftMeasurement, Vec<f64>), LiftError> {
    let rows = rows.unwrap_or_else(|| (0..snapshot.rows).collect());
    if rows.is_empty() {
        return Err(LiftError::parameter(
            "rows",
            0,
            "need at least one time row",
        ));
    }
    if let Some(&r) = rows.iter().find(|&&r| r >= snapshot.rows) {
        return Err(LiftError::parameter(
            "rows",
            r,
            format!("image_t has {} rows", snapshot.rows),
        ));
    }
    let rectified = rectify(&snapshot.image, snapshot.rows, snapshot.cols, transform);
    // LIFT normalises the selected rows (the light-in-flight script selects before calling
    // the reconstruction); for the NLOS files that is the whole image.
    let cols = snapshot.cols;
    let mut selected = Vec::with_capacity(rows.len() * cols);
    for &r in &rows {
        selected.extend_from_slice(&rectified[r * cols..(r + 1) * cols]);
    }
    normalise_like_lift(&mut selected)?;
    let centres = centres.unwrap_or(&snapshot.calibration.sub_image_centres);
    let layout = BandLayout::new(&snapshot.calibration, centres)?;
    let local_rows: Vec<usize> = (0..rows.len()).collect();
    let b = layout.measure(&selected, cols, &local_rows, design)?;
    Ok((
        LiftMeasurement {
            b,
            n_img: layout.n_img,
            nt: rows.len(),
            angles_deg: snapshot.calibration.angles_deg.clone(),
            layout,
            rows,
        },
        rectified,
    ))
}

/// LIFT's crop half-size for an `n_img`-pixel reconstruction: `round(n_img / sqrt(2) / 2)` (62
/// for 174, giving the 125 x 125 wall image).
pub fn crop_half_size(n_img: usize) -> usize {
    (n_img as f64 / std::f64::consts::SQRT_2 / 2.0).round() as usize
}
