//! `clip calibrate`: Zhang calibration from a corner file (`--corners`), or from the built-in
//! synthetic checkerboard rig when none is given; prints the intrinsics with their standard
//! errors and, with `--out`, writes `calibration.json` (and, for the built-in rig, the
//! `corners.json` it used) into a folder that appears whole or not at all.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;

use crate::cli_values::{at_least, at_least_one, non_negative, seed, variant};
use clip::imaging::calibration::{
    calibrate, read_corner_file, rotation_vector, Calibration, CalibrationParams, CalibrationView,
    CornerFileRecord, IntrinsicStdErrors, RadialDistortion, SyntheticRig, MIN_VIEWS,
};
use clip::imaging::cameras::Intrinsics;
use clip::imaging::io::{write_json, OutputFolder};
use clip::imaging::run_header::RunHeader;

/// The options of `clip calibrate`.
#[derive(Debug, Clone, Args)]
pub(crate) struct CalibrateArgs {
    /// A corner file (JSON, schema clip-corners/1: image_size, board, views with corners). When
    /// omitted, the built-in synthetic rig is calibrated (640 x 480, 9 x 6 board, known truth).
    #[arg(long)]
    pub(crate) corners: Option<PathBuf>,
    /// The distortion model.
    #[arg(long, default_value_t = RadialDistortion::K1K2, value_parser = variant::<RadialDistortion>())]
    pub(crate) distortion: RadialDistortion,
    /// Levenberg-Marquardt iterations at most.
    #[arg(long, default_value_t = 100, value_parser = at_least_one)]
    pub(crate) max_iters: usize,
    /// Built-in rig only: number of views (at least 3).
    #[arg(long, default_value_t = 12, value_parser = rig_views)]
    pub(crate) views: usize,
    /// Built-in rig only: corner noise, pixels (standard deviation per coordinate).
    #[arg(long, default_value_t = 0.3, value_parser = non_negative)]
    pub(crate) noise: f64,
    /// Built-in rig only: seed of the poses and the noise.
    #[arg(long, default_value_t = 1, value_parser = seed)]
    pub(crate) seed: u64,
    /// Output folder for calibration.json (nothing is written without it).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
}

/// Intrinsics as JSON fields.
#[derive(Debug, Clone, Serialize)]
struct IntrinsicsRecord {
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    k1: f64,
    k2: f64,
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
#[derive(Debug, Clone, Serialize)]
struct ViewReport {
    name: String,
    corners: usize,
    rms_px: f64,
    /// OpenCV's rvec (axis times angle, radians), board to camera.
    rvec: [f64; 3],
    /// OpenCV's tvec, board units.
    tvec: [f64; 3],
}

/// The built-in rig's truth and the calibration's errors against it.
#[derive(Debug, Clone, Serialize)]
struct TruthReport {
    intrinsics: IntrinsicsRecord,
    noise_px: f64,
    seed: u64,
    errors: IntrinsicsRecord,
}

/// `calibration.json`.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct CalibrationReport {
    schema: &'static str,
    #[serde(flatten)]
    header: RunHeader,
    source: String,
    image_size: [usize; 2],
    distortion_model: RadialDistortion,
    /// `K`, row by row.
    camera_matrix: [[f64; 3]; 3],
    /// OpenCV's order `k1, k2, p1, p2, k3` (the last three zero in this model).
    dist_coeffs: [f64; 5],
    intrinsics: IntrinsicsRecord,
    std_errors: IntrinsicStdErrors,
    closed_form: IntrinsicsRecord,
    rms_px: f64,
    corners: usize,
    iterations: usize,
    converged: bool,
    seconds: f64,
    views: Vec<ViewReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    truth: Option<TruthReport>,
}

/// What `clip calibrate` prints.
pub(crate) struct CalibrateSummary {
    report: CalibrationReport,
    out: Option<PathBuf>,
}

impl std::fmt::Display for CalibrateSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.report;
        let (k, s) = (&r.intrinsics, &r.std_errors);
        writeln!(
            f,
            "{}: {} views, {} corners, {} x {} pixels",
            r.source,
            r.views.len(),
            r.corners,
            r.image_size[0],
            r.image_size[1]
        )?;
        writeln!(f, "| parameter | value | std. error |")?;
        writeln!(f, "|---|---:|---:|")?;
        for (name, v, sd) in [
            ("fx (px)", k.fx, Some(s.fx)),
            ("fy (px)", k.fy, Some(s.fy)),
            ("cx (px)", k.cx, Some(s.cx)),
            ("cy (px)", k.cy, Some(s.cy)),
            ("k1", k.k1, s.k1),
            ("k2", k.k2, s.k2),
        ] {
            match sd {
                Some(sd) => writeln!(f, "| {name} | {v:.6} | {sd:.2e} |")?,
                None => writeln!(f, "| {name} | {v} (fixed) | |")?,
            }
        }
        let worst = r
            .views
            .iter()
            .max_by(|a, b| a.rms_px.total_cmp(&b.rms_px))
            .map(|v| format!(", worst {} at {:.4} px", v.name, v.rms_px))
            .unwrap_or_default();
        write!(
            f,
            "RMS reprojection error {:.4} px{worst}; {} Levenberg-Marquardt iterations{} in {:.1} ms",
            r.rms_px,
            r.iterations,
            if r.converged { "" } else { " (not converged)" },
            r.seconds * 1e3
        )?;
        if let Some(t) = &r.truth {
            write!(
                f,
                "\nagainst the rig's truth: fx {:+.3} px, fy {:+.3} px, cx {:+.3} px, cy {:+.3} px, k1 {:+.2e}, k2 {:+.2e}",
                t.errors.fx, t.errors.fy, t.errors.cx, t.errors.cy, t.errors.k1, t.errors.k2
            )?;
        }
        if let Some(out) = &self.out {
            write!(f, "\nwrote calibration.json into {}", out.display())?;
        }
        Ok(())
    }
}

/// The corners to calibrate and where they came from.
struct CornerInput {
    views: Vec<CalibrationView>,
    names: Vec<String>,
    image_size: (usize, usize),
    source: String,
    /// The built-in rig they were rendered from, with its truth.
    rig: Option<SyntheticRig>,
}

impl CornerInput {
    fn from_args(args: &CalibrateArgs) -> Result<Self> {
        Ok(match &args.corners {
            Some(path) => {
                let file = read_corner_file(path)?;
                CornerInput {
                    views: file.views,
                    names: file.names,
                    image_size: file.image_size,
                    source: path.display().to_string(),
                    rig: None,
                }
            }
            None => {
                let rig = SyntheticRig {
                    views: args.views,
                    noise_px: args.noise,
                    ..SyntheticRig::default()
                };
                let views = rig.views(args.seed)?;
                CornerInput {
                    names: (0..views.len()).map(|v| format!("view {v}")).collect(),
                    views,
                    image_size: rig.image_size,
                    source: format!(
                        "built-in synthetic rig ({} views, {} px noise, seed {})",
                        args.views, args.noise, args.seed
                    ),
                    rig: Some(rig),
                }
            }
        })
    }
}

/// Runs `clip calibrate`.
pub(crate) fn run_calibrate(args: &CalibrateArgs) -> Result<CalibrateSummary> {
    let input = CornerInput::from_args(args)?;
    let params = CalibrationParams {
        distortion: args.distortion,
        max_iterations: args.max_iters,
        ..CalibrationParams::default()
    };
    let start = Instant::now();
    let c = calibrate(&input.views, input.image_size, &params)?;
    let seconds = start.elapsed().as_secs_f64();
    let truth = input
        .rig
        .as_ref()
        .map(|rig| truth_report(&c, rig, args.seed));
    let report = report(&c, &input, params.distortion, seconds, truth);
    let out = match &args.out {
        Some(out) => {
            let folder = OutputFolder::new(out)?;
            let dir = folder.path().to_path_buf();
            write_json(&dir.join("calibration.json"), &report)?;
            if input.rig.is_some() {
                write_json(
                    &dir.join("corners.json"),
                    &CornerFileRecord::from_views(input.image_size, &input.views),
                )?;
            }
            Some(
                folder
                    .commit()
                    .with_context(|| format!("writing {}", out.display()))?,
            )
        }
        None => None,
    };
    Ok(CalibrateSummary { report, out })
}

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

fn report(
    c: &Calibration,
    input: &CornerInput,
    distortion_model: RadialDistortion,
    seconds: f64,
    truth: Option<TruthReport>,
) -> CalibrationReport {
    let (image_size, views, names) = (input.image_size, &input.views, &input.names);
    let k = IntrinsicsRecord::from(&c.intrinsics);
    CalibrationReport {
        schema: "clip-calibration/1",
        header: match &truth {
            Some(t) => RunHeader::new("clip calibrate").with_seed(t.seed),
            None => RunHeader::new("clip calibrate"),
        },
        source: input.source.clone(),
        image_size: [image_size.0, image_size.1],
        distortion_model,
        camera_matrix: [[k.fx, 0.0, k.cx], [0.0, k.fy, k.cy], [0.0, 0.0, 1.0]],
        dist_coeffs: [k.k1, k.k2, 0.0, 0.0, 0.0],
        std_errors: c.std_errors,
        closed_form: IntrinsicsRecord::from(&c.closed_form),
        intrinsics: k,
        rms_px: c.rms_px,
        corners: c.corners,
        iterations: c.iterations,
        converged: c.converged,
        seconds,
        views: c
            .poses
            .iter()
            .zip(names)
            .zip(&c.view_rms_px)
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
    }
}

/// `--views`: at least [`MIN_VIEWS`] (a usage error below it, exit status 2).
fn rig_views(s: &str) -> Result<usize, String> {
    at_least(
        s,
        MIN_VIEWS,
        "calibration needs the board tilted differently in at least 3 views",
    )
}
