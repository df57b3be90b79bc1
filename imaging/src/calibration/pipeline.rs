//! The calibration pipeline: a [`CalibrationJob`] (a corner file, or the built-in synthetic rig)
//! is [`run_calibration`] into a [`CalibrationRun`] whose [`CalibrationReport`] is
//! `calibration.json` ([`write_calibration`]), as for every modality.

use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use crate::cameras::Intrinsics;
use crate::io::{write_json, OutputFolder};
use crate::progress::{Progress, Stage};
use crate::run_header::RunHeader;

use super::{
    calibrate, read_corner_file, rotation_vector, Calibration, CalibrationError, CalibrationParams,
    CalibrationView, CornerFileRecord, IntrinsicStdErrors, RadialDistortion, SyntheticRig,
};

/// The schema id of `calibration.json`.
pub const CALIBRATION_REPORT_SCHEMA: &str = "clip-calibration/1";

/// What to calibrate and how. The default is the README's run: the built-in synthetic rig
/// ([`SyntheticRig::default`]: 12 views, 0.3 px of corner noise) with seed 1, `k1, k2`
/// distortion, at most 100 Levenberg-Marquardt iterations.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationJob {
    /// A corner file (schema `clip-corners/1`); `None` calibrates [`Self::rig`].
    pub corners: Option<PathBuf>,
    /// The distortion model and the refinement's iterations.
    pub params: CalibrationParams,
    /// The built-in rig (used when there is no corner file).
    pub rig: SyntheticRig,
    /// The seed of the rig's poses and noise.
    pub seed: u64,
}

impl Default for CalibrationJob {
    fn default() -> Self {
        CalibrationJob {
            corners: None,
            params: CalibrationParams::default(),
            rig: SyntheticRig::default(),
            seed: 1,
        }
    }
}

/// Intrinsics as JSON fields.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IntrinsicsRecord {
    /// Focal length along `x`, pixels.
    pub fx: f64,
    /// Focal length along `y`, pixels.
    pub fy: f64,
    /// Principal point `x`, pixels.
    pub cx: f64,
    /// Principal point `y`, pixels.
    pub cy: f64,
    /// First radial distortion coefficient.
    pub k1: f64,
    /// Second radial distortion coefficient.
    pub k2: f64,
}

impl From<&Intrinsics> for IntrinsicsRecord {
    fn from(k: &Intrinsics) -> Self {
        let ((fx, fy), (cx, cy), (k1, k2)) = (k.focal(), k.principal_point(), k.distortion());
        IntrinsicsRecord {
            fx,
            fy,
            cx,
            cy,
            k1,
            k2,
        }
    }
}

/// One view in `calibration.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViewReport {
    /// The view's name (from the corner file, or `view k`).
    pub name: String,
    /// Corners it holds.
    pub corners: usize,
    /// Its RMS reprojection error, pixels.
    pub rms_px: f64,
    /// OpenCV's rvec (axis times angle, radians), board to camera.
    pub rvec: [f64; 3],
    /// OpenCV's tvec, board units.
    pub tvec: [f64; 3],
}

/// The built-in rig's truth and the calibration's errors against it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TruthReport {
    /// The rig's true intrinsics.
    pub intrinsics: IntrinsicsRecord,
    /// The corner noise, pixels.
    pub noise_px: f64,
    /// The seed of the poses and the noise.
    pub seed: u64,
    /// Found minus true, per intrinsic.
    pub errors: IntrinsicsRecord,
}

/// `calibration.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationReport {
    /// [`CALIBRATION_REPORT_SCHEMA`].
    pub schema: &'static str,
    /// The tool, version, threads, command line and seed.
    #[serde(flatten)]
    pub header: RunHeader,
    /// The corner file, or a description of the built-in rig.
    pub source: String,
    /// `(width, height)`, pixels.
    pub image_size: [usize; 2],
    /// The distortion model estimated.
    pub distortion_model: RadialDistortion,
    /// `K`, row by row.
    pub camera_matrix: [[f64; 3]; 3],
    /// OpenCV's order `k1, k2, p1, p2, k3` (the last three zero in this model).
    pub dist_coeffs: [f64; 5],
    /// The refined intrinsics.
    pub intrinsics: IntrinsicsRecord,
    /// Their standard errors.
    pub std_errors: IntrinsicStdErrors,
    /// The closed-form estimate the refinement started from.
    pub closed_form: IntrinsicsRecord,
    /// RMS reprojection error over every corner, pixels.
    pub rms_px: f64,
    /// Corners used.
    pub corners: usize,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// Whether the refinement converged.
    pub converged: bool,
    /// Seconds the calibration took.
    pub seconds: f64,
    /// Every view.
    pub views: Vec<ViewReport>,
    /// The built-in rig's truth (absent for a corner file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth: Option<TruthReport>,
}

/// What a calibration run produced: the calibration, its report, and the corners it used.
#[derive(Debug, Clone)]
pub struct CalibrationRun {
    /// The calibration.
    pub calibration: Calibration,
    /// `calibration.json`.
    pub report: CalibrationReport,
    /// The corners calibrated.
    pub views: Vec<CalibrationView>,
    /// `(width, height)`, pixels.
    pub image_size: (usize, usize),
    /// Whether the corners were rendered from the built-in rig (then they are written too, as
    /// `corners.json`, so the run can be repeated from the file).
    pub from_rig: bool,
}

/// Reads the corners (or renders the built-in rig's), calibrates them and builds the report.
/// `progress` hears [`Stage::Read`] and [`Stage::Solve`].
///
/// # Errors
/// An unreadable or invalid corner file, bad rig or calibration parameters, or corners that
/// cannot be calibrated ([`CalibrationError`]).
pub fn run_calibration(
    job: &CalibrationJob,
    progress: &mut dyn Progress,
) -> Result<CalibrationRun, CalibrationError> {
    progress.update(Stage::Read, 0, 1);
    let (views, names, image_size, source) = match &job.corners {
        Some(path) => {
            let file = read_corner_file(path)?;
            (
                file.views,
                file.names,
                file.image_size,
                path.display().to_string(),
            )
        }
        None => {
            let views = job.rig.views(job.seed)?;
            (
                views.clone(),
                (0..views.len()).map(|v| format!("view {v}")).collect(),
                job.rig.image_size,
                format!(
                    "built-in synthetic rig ({} views, {} px noise, seed {})",
                    job.rig.views, job.rig.noise_px, job.seed
                ),
            )
        }
    };
    progress.update(Stage::Read, 1, 1);
    progress.update(Stage::Solve, 0, 1);
    let start = Instant::now();
    let calibration = calibrate(&views, image_size, &job.params)?;
    let seconds = start.elapsed().as_secs_f64();
    progress.update(Stage::Solve, 1, 1);
    let from_rig = job.corners.is_none();
    let truth = from_rig.then(|| truth_report(&calibration, &job.rig, job.seed));
    let k = IntrinsicsRecord::from(&calibration.intrinsics);
    let report = CalibrationReport {
        schema: CALIBRATION_REPORT_SCHEMA,
        header: match &truth {
            Some(t) => RunHeader::new("clip calibrate").with_seed(t.seed),
            None => RunHeader::new("clip calibrate"),
        },
        source,
        image_size: [image_size.0, image_size.1],
        distortion_model: job.params.distortion,
        camera_matrix: [[k.fx, 0.0, k.cx], [0.0, k.fy, k.cy], [0.0, 0.0, 1.0]],
        dist_coeffs: [k.k1, k.k2, 0.0, 0.0, 0.0],
        std_errors: calibration.std_errors,
        closed_form: IntrinsicsRecord::from(&calibration.closed_form),
        intrinsics: k,
        rms_px: calibration.rms_px,
        corners: calibration.corners,
        iterations: calibration.iterations,
        converged: calibration.converged,
        seconds,
        views: calibration
            .poses
            .iter()
            .zip(&names)
            .zip(&calibration.view_rms_px)
            .zip(views.iter())
            .map(|(((pose, name), &rms_px), view)| {
                let (r, t) = (rotation_vector(pose), pose.translation());
                ViewReport {
                    name: name.clone(),
                    corners: view.len(),
                    rms_px,
                    rvec: [r.x, r.y, r.z],
                    tvec: [t.x, t.y, t.z],
                }
            })
            .collect(),
        truth,
    };
    Ok(CalibrationRun {
        calibration,
        report,
        views,
        image_size,
        from_rig,
    })
}

/// Writes `calibration.json` into `out`, and for the built-in rig the `corners.json` it used.
///
/// # Errors
/// A file that cannot be written.
pub fn write_calibration(run: &CalibrationRun, out: &OutputFolder) -> Result<(), CalibrationError> {
    let dir = out.path();
    write_json(&dir.join("calibration.json"), &run.report)?;
    if run.from_rig {
        write_json(
            &dir.join("corners.json"),
            &CornerFileRecord::from_views(run.image_size, &run.views),
        )?;
    }
    Ok(())
}

/// The rig's truth and the found-minus-true errors.
fn truth_report(c: &Calibration, rig: &SyntheticRig, seed: u64) -> TruthReport {
    let (found, truth) = (
        IntrinsicsRecord::from(&c.intrinsics),
        IntrinsicsRecord::from(&rig.intrinsics),
    );
    let errors = IntrinsicsRecord {
        fx: found.fx - truth.fx,
        fy: found.fy - truth.fy,
        cx: found.cx - truth.cx,
        cy: found.cy - truth.cy,
        k1: found.k1 - truth.k1,
        k2: found.k2 - truth.k2,
    };
    TruthReport {
        intrinsics: truth,
        noise_px: rig.noise_px,
        seed,
        errors,
    }
}
