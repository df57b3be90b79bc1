//! Camera calibration from views of a planar target by Zhang's method, with the pipeline and
//! conventions of OpenCV's `calibrateCamera` (zero skew, radial distortion `k1, k2`, `k3` and the
//! tangential terms zero), so that a calibration carries over to [`cameras`](crate::cameras) and
//! back.
//!
//! [`calibrate`] runs, from the corners of each [`CalibrationView`]:
//!
//! 1. each view's homography `H ~ K [r1 r2 t]` by the normalised DLT (`homography`);
//! 2. the closed-form intrinsics from `h1^T B h2 = 0`, `h1^T B h1 = h2^T B h2` with
//!    `B = K^-T K^-1`, each view's pose from `K^-1 H`, and the radial distortion by linear
//!    least squares (`closed_form`);
//! 3. Levenberg-Marquardt over all of them at once, minimising the reprojection error
//!    `1/2 sum |pi(K, k; R_v, t_v; X) - u|^2` with analytic Jacobians (`refine`).
//!
//! The result ([`Calibration`]) holds the refined [`Intrinsics`], the board-to-camera [`Pose`] of
//! each view, the RMS reprojection error (OpenCV's: `sqrt(sum |r|^2 / corners)`), and the standard
//! errors of the intrinsics from the covariance `sigma^2 (J^T J)^-1`,
//! `sigma^2 = sum |r|^2 / (2 corners - parameters)`, as OpenCV's `calibrateCameraExtended`.
//!
//! Corner files for `clip calibrate` are read by [`read_corner_file`]; [`SyntheticRig`] renders
//! views of a checkerboard with known intrinsics and corner noise, for tests and the built-in
//! default.
//!
//! ```
//! use clip_imaging::calibration::{calibrate, CalibrationParams, SyntheticRig};
//!
//! let rig = SyntheticRig::default(); // 640 x 480, 12 views of a 9 x 6 board, 0.3 px noise
//! let views = rig.views(7).unwrap();
//! let calibration = calibrate(&views, rig.image_size, &CalibrationParams::default()).unwrap();
//! let (fx, _) = calibration.intrinsics.focal();
//! assert!((fx - rig.intrinsics.focal().0).abs() < 3.0);
//! // 0.3 px on each coordinate: about 0.3 sqrt(2) = 0.42 px per corner.
//! assert!((calibration.rms_px - 0.42).abs() < 0.03);
//! ```

mod closed_form;
mod corner_file;
mod error;
mod homography;
mod pipeline;
mod refine;
mod synthetic;
mod view;

pub use corner_file::{
    read_corner_file, BoardSpec, CornerFile, CornerFileRecord, ViewRecord, CORNER_FILE_SCHEMA,
};
pub use error::CalibrationError;
pub use pipeline::{
    run_calibration, write_calibration, CalibrationJob, CalibrationReport, CalibrationRun,
    IntrinsicsRecord, TruthReport, ViewReport, CALIBRATION_REPORT_SCHEMA,
};
pub use synthetic::SyntheticRig;
pub use view::{checkerboard_points, CalibrationView, MIN_CORNERS_PER_VIEW};

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::cameras::{check_image_size, Intrinsics, Pose};
use crate::memory_budget::{bytes_of, checked_product, memory_shortfall};

/// Views Zhang's method needs at least (two determine the four zero-skew intrinsics exactly; a
/// third gives the redundancy that makes the estimate and its error bars meaningful).
pub const MIN_VIEWS: usize = 3;

/// Which radial distortion coefficients are estimated (the others are held at zero).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RadialDistortion {
    /// A distortion-free pinhole.
    None,
    /// `k1` only.
    K1,
    /// `k1` and `k2` (OpenCV's `calibrateCamera` with `CALIB_FIX_K3 | CALIB_ZERO_TANGENT_DIST`).
    #[default]
    K1K2,
}

clip_operators::named_variants!(RadialDistortion, "distortion model", {
    K1K2 => "k1k2", "radial k1 and k2 (OpenCV with CALIB_FIX_K3 | CALIB_ZERO_TANGENT_DIST)",
    K1 => "k1", "radial k1 only",
    None => "none", "no distortion (a pinhole)",
});

impl RadialDistortion {
    /// The number of coefficients estimated.
    pub fn terms(self) -> usize {
        match self {
            RadialDistortion::None => 0,
            RadialDistortion::K1 => 1,
            RadialDistortion::K1K2 => 2,
        }
    }
}

/// How [`calibrate`] models and refines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationParams {
    /// The distortion model (default `k1, k2`).
    pub distortion: RadialDistortion,
    /// Levenberg-Marquardt iterations at most (default 100; a calibration of 10-20 views
    /// converges in 5-15).
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction (default `1e-12`).
    pub tolerance: f64,
}

impl Default for CalibrationParams {
    fn default() -> Self {
        CalibrationParams {
            distortion: RadialDistortion::K1K2,
            max_iterations: 100,
            tolerance: 1e-12,
        }
    }
}

/// Standard errors of the estimated intrinsics (one sigma, from the covariance at the solution);
/// `None` for a coefficient the model holds fixed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IntrinsicStdErrors {
    /// Of `fx`, pixels.
    pub fx: f64,
    /// Of `fy`, pixels.
    pub fy: f64,
    /// Of `cx`, pixels.
    pub cx: f64,
    /// Of `cy`, pixels.
    pub cy: f64,
    /// Of `k1`.
    pub k1: Option<f64>,
    /// Of `k2`.
    pub k2: Option<f64>,
}

/// A calibration: what [`calibrate`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The refined intrinsics and distortion.
    pub intrinsics: Intrinsics,
    /// The closed-form estimate the refinement started from (with its linear distortion).
    pub closed_form: Intrinsics,
    /// Board-to-camera pose of each view (`p_camera = R p_board + t`, board units).
    pub poses: Vec<Pose>,
    /// RMS reprojection error over all corners, pixels (`sqrt(sum |r|^2 / corners)`).
    pub rms_px: f64,
    /// RMS reprojection error of each view, pixels.
    pub view_rms_px: Vec<f64>,
    /// Standard errors of the intrinsics.
    pub std_errors: IntrinsicStdErrors,
    /// Levenberg-Marquardt iterations (accepted and rejected steps).
    pub iterations: usize,
    /// Whether the refinement met its tolerance within `max_iterations`.
    pub converged: bool,
    /// Corners over all views.
    pub corners: usize,
}

/// Calibrates a camera of `image_size = (width, height)` pixels from views of a planar target
/// (see [the module](self) for the method).
///
/// # Errors
/// - [`CalibrationError::TooFewViews`] below [`MIN_VIEWS`];
/// - [`CalibrationError::Collinear`] / [`CalibrationError::NoHomography`] for a view whose
///   corners fix no homography;
/// - [`CalibrationError::Degenerate`] when the views together do not fix the intrinsics
///   (parallel boards) or the refinement cannot start (a board behind the camera);
/// - [`CalibrationError::InvalidParameter`] for an empty image or a non-positive tolerance.
pub fn calibrate(
    views: &[CalibrationView],
    image_size: (usize, usize),
    params: &CalibrationParams,
) -> Result<Calibration, CalibrationError> {
    check_inputs(views, image_size, params)?;
    let homographies = views
        .iter()
        .enumerate()
        .map(|(v, view)| homography::homography(v, view.board(), view.image()))
        .collect::<Result<Vec<Matrix3<f64>>, _>>()?;
    let pinhole = closed_form::intrinsics_from_homographies(&homographies, image_size)?;
    let poses: Vec<_> = homographies
        .iter()
        .map(|h| closed_form::pose_from_homography(h, &pinhole))
        .collect();
    let terms = params.distortion.terms();
    let (k1, k2) = closed_form::radial_distortion(views, &poses, &pinhole, terms);
    let [fx, fy, cx, cy] = pinhole;
    let start = [fx, fy, cx, cy, k1, k2];
    let closed_form = intrinsics_of(&start)?;
    let free = 4 + terms;
    let stopping = refine::Stopping {
        max_iterations: params.max_iterations,
        tolerance: params.tolerance,
    };
    let refined = refine::refine(views, start, poses, free, &stopping).ok_or_else(|| {
        CalibrationError::Degenerate {
            reason: "the closed-form poses put a corner behind the camera".into(),
        }
    })?;
    let intrinsics = intrinsics_of(&refined.intrinsics)?;
    let per_view = &refined.view_sum_squares;
    let corners: usize = views.iter().map(CalibrationView::len).sum();
    let sum_squares: f64 = per_view.iter().sum();
    let parameters = free + 6 * views.len();
    let std_errors = std_errors(
        &refined.normal_matrix,
        sum_squares,
        2 * corners,
        parameters,
        terms,
    )?;
    let poses = refined
        .poses
        .iter()
        .map(|(r, t)| Pose::new(*r, *t))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CalibrationError::Degenerate {
            reason: format!("a refined pose is not a rigid motion: {e}"),
        })?;
    Ok(Calibration {
        intrinsics,
        closed_form,
        poses,
        rms_px: (sum_squares / corners as f64).sqrt(),
        view_rms_px: per_view
            .iter()
            .zip(views)
            .map(|(s, v)| (s / v.len() as f64).sqrt())
            .collect(),
        std_errors,
        iterations: refined.iterations,
        converged: refined.converged,
        corners,
    })
}

fn check_inputs(
    views: &[CalibrationView],
    image_size: (usize, usize),
    params: &CalibrationParams,
) -> Result<(), CalibrationError> {
    if views.len() < MIN_VIEWS {
        return Err(CalibrationError::TooFewViews {
            found: views.len(),
            needed: MIN_VIEWS,
        });
    }
    check_image_size(image_size.0, image_size.1)?;
    // The refinement's dense normal matrix is n x n, n = 6 intrinsics + 6 per view, held four
    // times at once (J^T J, its damped copy, that copy's factorisation, a candidate's J^T J).
    let n = 6 + 6 * views.len() as u64;
    let need = bytes_of(checked_product(&[4, n, n]), 8);
    if let Some(why) = memory_shortfall(need) {
        return Err(CalibrationError::parameter(
            "number of views",
            views.len(),
            format!("the refinement {why}"),
        ));
    }
    if !(params.tolerance.is_finite() && params.tolerance > 0.0) {
        return Err(CalibrationError::parameter(
            "tolerance",
            params.tolerance,
            "must be positive and finite",
        ));
    }
    if params.max_iterations == 0 {
        return Err(CalibrationError::parameter(
            "max iterations",
            0,
            "must be at least 1",
        ));
    }
    Ok(())
}

/// [`Intrinsics`] of `fx, fy, cx, cy, k1, k2`.
fn intrinsics_of(k: &refine::IntrinsicParameters) -> Result<Intrinsics, CalibrationError> {
    let degenerate = |e: crate::ImagingError| CalibrationError::Degenerate {
        reason: format!("the estimate is not a camera: {e}"),
    };
    Intrinsics::new(k[0], k[1], k[2], k[3])
        .and_then(|i| i.with_distortion(k[4], k[5]))
        .map_err(degenerate)
}

/// Standard errors from `sigma^2 (J^T J)^-1` with `sigma^2 = sum |r|^2 / (residuals -
/// parameters)` (zero when the data leave no redundancy).
fn std_errors(
    normal_matrix: &nalgebra::DMatrix<f64>,
    sum_squares: f64,
    residuals: usize,
    parameters: usize,
    terms: usize,
) -> Result<IntrinsicStdErrors, CalibrationError> {
    let inverse = normal_matrix
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .ok_or_else(|| CalibrationError::Degenerate {
            reason: "the normal matrix at the solution is singular (parallel boards, or too \
                     few corners per view)"
                .into(),
        })?;
    let sigma2 = if residuals > parameters {
        sum_squares / (residuals - parameters) as f64
    } else {
        0.0
    };
    let sd = |a: usize| (sigma2 * inverse[(a, a)]).max(0.0).sqrt();
    Ok(IntrinsicStdErrors {
        fx: sd(0),
        fy: sd(1),
        cx: sd(2),
        cy: sd(3),
        k1: (terms >= 1).then(|| sd(4)),
        k2: (terms >= 2).then(|| sd(5)),
    })
}

/// The rotation vector (axis times angle, OpenCV's `rvec`) of a pose.
pub fn rotation_vector(pose: &Pose) -> Vector3<f64> {
    pose.rotation().scaled_axis()
}
