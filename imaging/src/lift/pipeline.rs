//! [`run_lift`]: a LIFT snapshot file to the reconstructed cube, stage by stage, with timings; and
//! [`write_lift_outputs`]: the cube, its sidecar and figures into a folder that appears whole.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::io::{IoError, MatFile, OutputFolder};
use crate::polyphase_resample::FilterDesign;
use crate::progress::{Progress, Stage};

use super::{
    crop_and_normalise, crop_half_size, default_sidecar_path, measure, solve_wall_cube_shared,
    unwarp_to_wall_time, BinSharing, LiftError, LiftReport, LiftSnapshot, StreakSidecar,
    WallCubeFiles, WallCubeParams, WallCubeSidecar, WholeCube, NLOS_LAMBDA,
};

/// The light-in-flight script's time rows (`image_t(100:3:720, :)`, 1-based) as
/// `(first, step, last)`.
pub const LIF_ROWS_1_BASED: (usize, usize, usize) = (100, 3, 720);

/// The light-in-flight script's focal-depth column of `cntx_depth` (1-based).
pub const LIF_DEPTH_COLUMN_1_BASED: usize = 3;

/// The light-in-flight script's `lambda`.
pub const LIF_LAMBDA: f64 = 0.5;

/// What to reconstruct and how.
#[derive(Debug, Clone)]
pub struct LiftJob {
    /// The MAT-file with `image_t` (and `Calib_Res` for the NLOS files).
    pub input: PathBuf,
    /// The MAT-file with `Calib_Res` when the input has none (light-in-flight scenes). `None`:
    /// the input itself, or else `PREFIX_Calib_Res.mat` beside it (`DeSense_Ver_HelicalFiber.mat`
    /// -> `DeSense_Ver_Calib_Res.mat`).
    pub calibration: Option<PathBuf>,
    /// The distortion sidecar. `None`: `NAME.streak_tform.json` beside the calibration file.
    pub sidecar: Option<PathBuf>,
    /// Solver settings; their `lambda = None` (the default) takes the published value of the
    /// snapshot's kind (0.1 NLOS, 0.5 light in flight). The one `lambda` of the job.
    pub params: WallCubeParams,
    /// The bin width in seconds; `None`: the sidecar's `dt_ps` (the light-in-flight data state none).
    pub dt_s: Option<f64>,
    /// The resampling filter (MATLAB's by default).
    pub filter: FilterDesign,
}

impl LiftJob {
    /// A job on `input` with the published settings.
    pub fn new(input: impl Into<PathBuf>) -> Self {
        LiftJob {
            input: input.into(),
            calibration: None,
            sidecar: None,
            params: WallCubeParams::default(),
            dt_s: None,
            filter: FilterDesign::Matlab,
        }
    }
}

/// The kind of snapshot, from its calibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SnapshotKind {
    /// A relay-wall measurement (`grid_pos` present): the cube is unwarped to wall time.
    Nlos,
    /// A light-in-flight scene (no wall): the cube is the video.
    LightInFlight,
}

impl SnapshotKind {
    /// The files [`write_lift_outputs`] writes for this kind: the cube and its sidecar
    /// (`wall_cube.npy`/`.json` for a relay wall, `video.npy`/`.json` for light in flight, the
    /// same layout), the figures and `report.json`.
    pub fn output_files(self) -> [&'static str; 6] {
        let [cube, sidecar] = match self {
            SnapshotKind::Nlos => ["wall_cube.npy", "wall_cube.json"],
            SnapshotKind::LightInFlight => ["video.npy", "video.json"],
        };
        [
            cube,
            sidecar,
            "mip.png",
            "frames.png",
            "animation.png",
            "report.json",
        ]
    }
}

/// The time of one stage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageTime {
    /// The stage, by its [`Stage::name`] (the same words the progress shows).
    pub stage: &'static str,
    /// Seconds.
    pub seconds: f64,
}

/// Everything a run produced and measured.
#[derive(Debug, Clone)]
pub struct LiftRun {
    /// The snapshot's name.
    pub name: String,
    /// NLOS or light in flight.
    pub kind: SnapshotKind,
    /// The cropped, normalised (and for NLOS unwarped) cube `[side, side, nt]`.
    pub cube: Vec<f32>,
    /// Its side.
    pub side: usize,
    /// Its bins.
    pub nt: usize,
    /// Its sidecar.
    pub sidecar: WallCubeSidecar,
    /// `N_img`.
    pub n_img: usize,
    /// The lambda used.
    pub lambda: f64,
    /// Stage times.
    pub stages: Vec<StageTime>,
    /// Iterations run.
    pub iterations: usize,
    /// The objective `1/2 ||A x - b||^2 + lambda ||x||_1` at the end.
    pub objective: f64,
    /// `sum_t TV(x_t)` of the solution (isotropic, per time bin).
    pub total_variation: f64,
    /// `||A||^2`.
    pub lipschitz: f64,
    /// Power iterations on one bin's operator.
    pub power_iterations: usize,
    /// The calibration and sidecar files used.
    pub calibration_file: PathBuf,
    /// The sidecar used.
    pub sidecar_file: PathBuf,
}

/// The calibration file of `input` (already read as `mat`): `None` when it has `Calib_Res`, else
/// `PREFIX_Calib_Res.mat` beside it.
fn calibration_file_of(input: &Path, mat: &MatFile) -> Result<Option<PathBuf>, LiftError> {
    if mat.get("Calib_Res").is_some() {
        return Ok(None);
    }
    let stem = input.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let candidate = stem
        .rfind('_')
        .map(|i| input.with_file_name(format!("{}_Calib_Res.mat", &stem[..i])));
    match candidate {
        Some(c) if c.exists() => Ok(Some(c)),
        _ => Err(IoError::field(
            input,
            "Calib_Res",
            "is missing, and no PREFIX_Calib_Res.mat lies beside it: pass the calibration file",
        )
        .into()),
    }
}

/// Reads, rectifies, cuts, solves, crops, normalises and (NLOS) unwarps; `progress` hears each
/// [`Stage`] as it begins and ends, and the solve's every iteration.
///
/// # Errors
/// Any [`LiftError`]: unreadable files, a sidecar that does not fit, bad parameters, a solver
/// failure. Nothing is written.
pub fn run_lift(job: &LiftJob, progress: &mut dyn Progress) -> Result<LiftRun, LiftError> {
    run_lift_shared(job, &WholeCube, progress)
}

/// [`run_lift`] with the solve's time bins shared between processes ([`solve_wall_cube_shared`]):
/// every process reads and cuts the snapshot itself (a shared file system, as on a cluster),
/// solves its bins, and gets the whole run; one of them writes it ([`write_lift_outputs`]).
///
/// # Errors
/// As [`run_lift`], and the sharing's.
pub fn run_lift_shared<S: BinSharing + ?Sized>(
    job: &LiftJob,
    sharing: &S,
    progress: &mut dyn Progress,
) -> Result<LiftRun, LiftError> {
    let mut stages = Vec::new();
    let mut clock = Instant::now();
    // Ends `stage`: its time into `stages`, its end to `progress`.
    let lap = |stages: &mut Vec<StageTime>,
               stage: Stage,
               clock: &mut Instant,
               progress: &mut dyn Progress| {
        stages.push(StageTime {
            stage: stage.name(),
            seconds: clock.elapsed().as_secs_f64(),
        });
        *clock = Instant::now();
        progress.update(stage, 1, 1);
    };
    progress.update(Stage::Read, 0, 1);
    // The input is read once: it tells whether it carries its own calibration.
    let input_mat = MatFile::read(&job.input)?;
    let calibration = match &job.calibration {
        Some(c) => Some(c.clone()),
        None => calibration_file_of(&job.input, &input_mat)?,
    };
    let calibration_mat = calibration.as_deref().map(MatFile::read).transpose()?;
    let snapshot = LiftSnapshot::from_mat_files(&input_mat, calibration_mat.as_ref())?;
    let calibration_file = calibration.unwrap_or_else(|| job.input.clone());
    let sidecar_file = job
        .sidecar
        .clone()
        .unwrap_or_else(|| default_sidecar_path(&calibration_file));
    let sidecar = StreakSidecar::read(&sidecar_file)?;
    check_sidecar_fits(&sidecar, &snapshot, &calibration_file)?;
    let transform = sidecar.transform("streak_tform")?;
    lap(&mut stages, Stage::Read, &mut clock, progress);

    let kind = if snapshot.calibration.wall.is_some() {
        SnapshotKind::Nlos
    } else {
        SnapshotKind::LightInFlight
    };
    let (rows, centres, lambda) = match kind {
        SnapshotKind::Nlos => (None, None, job.params.lambda.unwrap_or(NLOS_LAMBDA)),
        SnapshotKind::LightInFlight => {
            let (a, s, b) = LIF_ROWS_1_BASED;
            let rows: Vec<usize> = (a..=b.min(snapshot.rows))
                .step_by(s)
                .map(|r| r - 1)
                .collect();
            if rows.is_empty() {
                // A static-mode snapshot (one sensor line, no streak sweep) has no time rows.
                return Err(IoError::field(
                    &job.input,
                    format!("the {} x {} snapshot", snapshot.rows, snapshot.cols),
                    format!(
                        "has no rows in the light-in-flight range {a}:{s}:{b} (1-based rows of a \
                         streak image): it looks like a static-mode line (LIFT's spot patterns), \
                         which clip lift does not reconstruct; it reads streak snapshots of at \
                         least {a} rows"
                    ),
                )
                .into());
            }
            let centres = snapshot
                .calibration
                .centres_by_depth
                .as_ref()
                .and_then(|c| {
                    c.iter()
                        .map(|row| row.get(LIF_DEPTH_COLUMN_1_BASED - 1).copied())
                        .collect::<Option<Vec<f64>>>()
                });
            (Some(rows), centres, job.params.lambda.unwrap_or(LIF_LAMBDA))
        }
    };
    let time_rows = match &rows {
        Some(r) => [r[0], LIF_ROWS_1_BASED.1, r.len()],
        None => [0, 1, snapshot.rows],
    };
    progress.update(Stage::RectifyAndCut, 0, 1);
    let (measurement, _rectified) =
        measure(&snapshot, transform, centres.as_deref(), rows, job.filter)?;
    lap(&mut stages, Stage::RectifyAndCut, &mut clock, progress);

    let params = WallCubeParams {
        lambda: Some(lambda),
        ..job.params
    };
    progress.update(Stage::Solve, 0, params.iterations);
    let solution = solve_wall_cube_shared(&measurement, &params, sharing, &mut |k| {
        progress.update(Stage::Solve, k, params.iterations)
    })?;
    stages.push(StageTime {
        stage: Stage::OperatorNorm.name(),
        seconds: solution.seconds_norm,
    });
    stages.push(StageTime {
        stage: Stage::Solve.name(),
        seconds: solution.seconds_fista,
    });
    clock = Instant::now();

    progress.update(Stage::CropAndUnwarp, 0, 1);
    let (mut cube, side) = crop_and_normalise(
        &solution.cube,
        solution.n_img,
        solution.nt,
        crop_half_size(solution.n_img),
    )?;
    let dt_s = job.dt_s.or(sidecar.dt_ps.map(|p| p * 1e-12));
    let wall = snapshot.calibration.wall.as_ref();
    let shifts = match (wall, dt_s) {
        (Some(w), Some(dt)) => Some(unwarp_to_wall_time(&mut cube, side, solution.nt, w, dt)?),
        (Some(_), None) => {
            return Err(LiftError::parameter(
                "dt",
                "unknown",
                "the sidecar states no bin width: give it (LIFT: 4.6 ps, Circle_Square 10 ps)",
            ))
        }
        (None, _) => None,
    };
    lap(&mut stages, Stage::CropAndUnwarp, &mut clock, progress);
    let sidecar_out = WallCubeSidecar::new(
        &job.input,
        kind.output_files()[0],
        side,
        solution.nt,
        dt_s,
        time_rows,
        solution.bins_solved.clone(),
        wall.filter(|w| w.grid_shape == [side, side]),
        shifts,
    );
    Ok(LiftRun {
        name: snapshot.name.clone(),
        kind,
        cube,
        side,
        nt: solution.nt,
        sidecar: sidecar_out,
        n_img: solution.n_img,
        lambda,
        stages,
        iterations: solution.iterations,
        objective: solution.objective,
        total_variation: solution.total_variation,
        lipschitz: solution.lipschitz,
        power_iterations: solution.power_iterations,
        calibration_file,
        sidecar_file,
    })
}

/// A sidecar fits a snapshot when its image shape (if stated) is `image_t`'s and the last part
/// of its `dataset` label names the snapshot (`LetterN`) or appears in the calibration file's
/// name (`LIF/DeSense_Ver` for `DeSense_Ver_Calib_Res.mat`).
fn check_sidecar_fits(
    sidecar: &StreakSidecar,
    snapshot: &LiftSnapshot,
    calibration_file: &Path,
) -> Result<(), LiftError> {
    let bad = |reason: String| LiftError::Sidecar {
        path: sidecar.path.clone(),
        reason,
    };
    if let Some(shape) = sidecar.image_shape {
        if shape != [snapshot.rows, snapshot.cols] {
            return Err(bad(format!(
                "is for a {} x {} image; image_t of {} is {} x {}",
                shape[0],
                shape[1],
                snapshot.path.display(),
                snapshot.rows,
                snapshot.cols
            )));
        }
    }
    let label = sidecar.dataset.rsplit('/').next().unwrap_or("");
    let calib_stem = calibration_file
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("");
    if label.is_empty() || !(label == snapshot.name || calib_stem.contains(label)) {
        return Err(bad(format!(
            "describes dataset {:?}, not {} (calibration {})",
            sidecar.dataset,
            snapshot.name,
            calibration_file.display()
        )));
    }
    Ok(())
}

/// Frames in the strip.
const STRIP_FRAMES: usize = 8;
/// Frames in the animation.
const ANIMATION_FRAMES: usize = 48;

/// Writes [`SnapshotKind::output_files`] of the run's kind into `out` (created, or files replaced; the folder appears whole
/// or not at all), with `report` as `report.json`.
///
/// # Errors
/// A file cannot be written (nothing is left behind).
pub fn write_lift_outputs(
    run: &LiftRun,
    out: &Path,
    report: &LiftReport,
) -> Result<PathBuf, LiftError> {
    let folder = OutputFolder::new(out)?;
    let dir = folder.path().to_path_buf();
    let files = WallCubeFiles {
        cube: &run.cube,
        side: run.side,
        nt: run.nt,
    };
    let [cube_file, sidecar_file, ..] = run.kind.output_files();
    files.write_cube(&dir.join(cube_file))?;
    WallCubeFiles::write_sidecar(&dir.join(sidecar_file), &run.sidecar)?;
    files.write_mip(&dir.join("mip.png"))?;
    files.write_strip(
        &dir.join("frames.png"),
        &files.frame_bins(STRIP_FRAMES),
        run.sidecar.dt_s,
    )?;
    files.write_animation(
        &dir.join("animation.png"),
        &files.frame_bins(ANIMATION_FRAMES),
        80,
    )?;
    crate::io::write_json(&dir.join("report.json"), report)?;
    Ok(folder.commit()?)
}
