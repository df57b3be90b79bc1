//! `clip calibrate`: Zhang calibration from a corner file (`--corners`), or from the built-in
//! synthetic checkerboard rig when none is given; prints the intrinsics with their standard
//! errors and, with `--out`, writes `calibration.json` (and, for the built-in rig, the
//! `corners.json` it used) into a folder that appears whole or not at all.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use crate::cli_values::{at_least, at_least_one, non_negative, seed, variant};
use clip::imaging::calibration::{
    run_calibration, write_calibration, CalibrationJob, CalibrationParams, CalibrationReport,
    RadialDistortion, SyntheticRig, MIN_VIEWS,
};
use clip::imaging::io::OutputFolder;
use clip::imaging::progress::Silent;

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

/// Runs `clip calibrate`.
pub(crate) fn run_calibrate(args: &CalibrateArgs) -> Result<CalibrateSummary> {
    let job = CalibrationJob {
        corners: args.corners.clone(),
        params: CalibrationParams {
            distortion: args.distortion,
            max_iterations: args.max_iters,
            ..CalibrationParams::default()
        },
        rig: SyntheticRig {
            views: args.views,
            noise_px: args.noise,
            ..SyntheticRig::default()
        },
        seed: args.seed,
    };
    let run = run_calibration(&job, &mut Silent)?;
    let out = match &args.out {
        Some(out) => {
            let folder = OutputFolder::new(out)?;
            write_calibration(&run, &folder)?;
            Some(
                folder
                    .commit()
                    .with_context(|| format!("writing {}", out.display()))?,
            )
        }
        None => None,
    };
    Ok(CalibrateSummary {
        report: run.report,
        out,
    })
}

/// `--views`: at least [`MIN_VIEWS`] (a usage error below it, exit status 2).
fn rig_views(s: &str) -> Result<usize, String> {
    at_least(
        s,
        MIN_VIEWS,
        "calibration needs the board tilted differently in at least 3 views",
    )
}
