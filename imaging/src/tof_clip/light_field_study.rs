//! [`run_light_field_study`]: the light-field error of ToF-CLIP against compression, on built-in
//! scenes simulated independently of the reconstruction, and [`write_light_field_study`], its
//! `report.json`, `curve.csv` and `curve.png`.

use std::fmt::Write as _;
use std::time::Instant;

use serde::Serialize;

use super::{
    light_field_relative_error, reconstruct_light_field, refocused_light_field, simulate_snapshot,
    simulate_view_transients, LightFieldModel, LightFieldParams, Rendering, TofClipCamera,
    TofMethod, TofScene,
};
use crate::io::{write_atomically, write_json, OutputFolder};
use crate::noise::SensorNoise;
use crate::plot::{scatter_figure, Point, ScatterPanel};
use crate::progress::{Progress, Stage};
use crate::run_header::RunHeader;
use crate::ImagingError;

/// What [`run_light_field_study`] runs.
#[derive(Debug, Clone, PartialEq)]
pub struct LightFieldStudy {
    /// The scenes.
    pub scenes: Vec<TofScene>,
    /// Image sides `n` (the prototype's camera at that resolution): the compression is `n`.
    pub sides: Vec<usize>,
    /// How the scenes are rendered (photons, sub-rays).
    pub rendering: Rendering,
    /// Read noise, photons (standard deviation); Poisson noise is always applied.
    pub read_noise: f64,
    /// Noise seed.
    pub seed: u64,
    /// The reconstruction.
    pub params: LightFieldParams,
}

impl Default for LightFieldStudy {
    /// The boxes scene at the prototype's 125 pixels, 1000 photons at 1 m, read noise 0.5, seed
    /// 1, the default light-field reconstruction.
    fn default() -> Self {
        LightFieldStudy {
            scenes: vec![TofScene::Boxes],
            sides: vec![125],
            rendering: Rendering::default(),
            read_noise: 0.5,
            seed: 1,
            params: LightFieldParams::default(),
        }
    }
}

/// One scene at one resolution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LightFieldRow {
    /// The scene's name.
    pub scene: String,
    /// Image side.
    pub n: usize,
    /// Light-field samples per measurement, per time bin: `l n^2 / (l n) = n` (the paper's count).
    pub compression: f64,
    /// `||L - L_true|| / ||L_true||` of the chosen model, inside the lenslets' field stop, over
    /// the views and the gated bins ([`light_field_relative_error`]).
    pub light_field_relative_error: f64,
    /// The same for the first pass alone (one refocused image per bin, sheared to every view).
    pub refocused_relative_error: f64,
    /// The same for the scaled adjoint (the fast path).
    pub adjoint_relative_error: f64,
    /// Gated bins.
    pub bins: usize,
    /// Seconds of the light-field reconstruction (first pass included).
    pub seconds: f64,
    /// Seconds of the adjoint path.
    pub adjoint_seconds: f64,
}

/// What [`run_light_field_study`] measured: `report.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LightFieldStudyReport {
    /// The tool, version, threads, command line and the noise seed.
    #[serde(flatten)]
    pub header: RunHeader,
    /// Photons a pixel collects from a unit-albedo patch facing it at 1 m.
    pub photons_at_1m: f64,
    /// Read noise, photons.
    pub read_noise: f64,
    /// The model of `light_field_relative_error`.
    pub model: String,
    /// The first pass's method.
    pub first_pass: String,
    /// The rows, scene by scene, side by side.
    pub rows: Vec<LightFieldRow>,
}

/// Runs the study: for every scene and side, the snapshot (ray and pulse geometry, never the
/// reconstruction's operators) with Poisson and read noise, the views' true transient images, the
/// light field reconstructed by the chosen model, by the first pass alone and by the adjoint, and
/// each one's relative error. `progress` hears [`Stage::TradeoffSweep`], one unit per row.
///
/// # Errors
/// No scene or side, a side the prototype camera refuses, or a simulation or reconstruction
/// failure.
pub fn run_light_field_study(
    study: &LightFieldStudy,
    progress: &mut dyn Progress,
) -> Result<LightFieldStudyReport, ImagingError> {
    if study.scenes.is_empty() || study.sides.is_empty() {
        return Err(ImagingError::invalid(
            "study",
            "no scene or no side",
            "needs at least one of each",
        ));
    }
    let noise = SensorNoise::new(1.0, study.read_noise)?;
    let mut rows = Vec::new();
    let total = study.scenes.len() * study.sides.len();
    progress.update(Stage::TradeoffSweep, 0, total);
    for &scene in &study.scenes {
        for &n in &study.sides {
            let setup = scene.build(&TofClipCamera::prototype(n)?)?;
            let c = &setup.camera;
            let mut snapshot = simulate_snapshot(c, &setup.scene, &study.rendering)?;
            noise.apply(&mut snapshot, study.seed);
            let clock = Instant::now();
            let lf = reconstruct_light_field(&snapshot, c, &study.params)?;
            let seconds = clock.elapsed().as_secs_f64();
            let fp = &lf.first_pass;
            let truth =
                simulate_view_transients(c, &setup.scene, &study.rendering, fp.window.clone())?;
            let error_of = |field: &[f64], bins: &[usize]| {
                light_field_relative_error(c, bins, field, fp.window.start, &truth)
            };
            let light_field_relative_error = error_of(&lf.light_field, &fp.gate.bins)?;
            let refocused_relative_error = error_of(&refocused_light_field(fp, c)?, &fp.gate.bins)?;
            let adjoint_params = LightFieldParams {
                model: LightFieldModel::Refocused,
                first_pass: super::TofReconstructionParams {
                    method: TofMethod::Adjoint,
                    ..study.params.first_pass
                },
                ..study.params
            };
            let clock = Instant::now();
            let adjoint = reconstruct_light_field(&snapshot, c, &adjoint_params)?;
            let adjoint_seconds = clock.elapsed().as_secs_f64();
            let adjoint_relative_error =
                error_of(&adjoint.light_field, &adjoint.first_pass.gate.bins)?;
            rows.push(LightFieldRow {
                scene: scene.name().to_string(),
                n,
                compression: lf.compression,
                light_field_relative_error,
                refocused_relative_error,
                adjoint_relative_error,
                bins: fp.gate.bins.len(),
                seconds,
                adjoint_seconds,
            });
            progress.update(Stage::TradeoffSweep, rows.len(), total);
        }
    }
    Ok(LightFieldStudyReport {
        header: RunHeader::new("clip tof lightfield").with_seed(study.seed),
        photons_at_1m: study.rendering.photons_at_1m,
        read_noise: study.read_noise,
        model: study.params.model.to_string(),
        first_pass: study.params.first_pass.method.to_string(),
        rows,
    })
}

/// The colour of a scene in `curve.png`.
fn scene_colour(scene: &str) -> [u8; 3] {
    match scene {
        "boxes" => [31, 119, 180],
        "occluder" => [255, 127, 14],
        "hidden" => [44, 160, 44],
        _ => [214, 39, 40],
    }
}

/// Writes `report.json`, `curve.csv` (one row per
/// scene and side) and `curve.png` (error against compression, log axis: filled squares the
/// chosen model, outline discs the first pass, outline squares the adjoint) into `out`. The
/// caller commits the folder.
///
/// # Errors
/// A file that cannot be written or a figure that cannot be drawn.
pub fn write_light_field_study(
    report: &LightFieldStudyReport,
    out: &OutputFolder,
) -> Result<(), ImagingError> {
    #[derive(Serialize)]
    struct WithFiles<'a> {
        #[serde(flatten)]
        report: &'a LightFieldStudyReport,
        files: [&'static str; 3],
    }
    write_json(
        &out.path().join("report.json"),
        &WithFiles {
            report,
            files: ["report.json", "curve.csv", "curve.png"],
        },
    )?;
    let mut csv = String::from(
        "scene,n,compression,light_field_relative_error,refocused_relative_error,adjoint_relative_error,bins,seconds,adjoint_seconds\n",
    );
    for r in &report.rows {
        let _ = writeln!(
            csv,
            "{},{},{},{:.4},{:.4},{:.4},{},{:.3},{:.3}",
            r.scene,
            r.n,
            r.compression,
            r.light_field_relative_error,
            r.refocused_relative_error,
            r.adjoint_relative_error,
            r.bins,
            r.seconds,
            r.adjoint_seconds
        );
    }
    write_atomically(&out.path().join("curve.csv"), |w| {
        w.write_all(csv.as_bytes())
    })?;
    let point = |r: &LightFieldRow, value: f64, square: bool, filled: bool| Point {
        seconds: r.compression,
        value,
        colour: scene_colour(&r.scene),
        square,
        filled,
        pareto: false,
    };
    let points = report
        .rows
        .iter()
        .flat_map(|r| {
            [
                point(r, r.light_field_relative_error, true, true),
                point(r, r.refocused_relative_error, false, false),
                point(r, r.adjoint_relative_error, true, false),
            ]
        })
        .collect();
    let mut scenes: Vec<&str> = report.rows.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    let legend: Vec<(String, [u8; 3])> = scenes
        .iter()
        .map(|s| (s.to_string(), scene_colour(s)))
        .collect();
    let panel = ScatterPanel {
        title: format!(
            "ToF-CLIP light field: error against compression ({} model)",
            report.model
        ),
        x_label: "compression: light-field samples per measurement (log scale)".to_string(),
        y_label: "relative error of the light field".to_string(),
        points,
    };
    let fig = scatter_figure(
        &[panel],
        &legend,
        "filled square: the model; outline disc: first pass; outline square: adjoint",
    )?;
    fig.write_png(&out.path().join("curve.png"))?;
    Ok(())
}
