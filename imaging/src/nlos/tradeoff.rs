//! The speed-accuracy trade of the NLOS methods on the built-in scenes with their ground truth:
//! every applicable method's time and error (depth RMSE over the object's columns, PSNR of the
//! normalised front view), as rows for a table and a figure ([`nlos_tradeoff_figure`]).

use std::fmt::Write as _;
use std::time::Instant;

use crate::io::{write_atomically, OutputFolder};
use crate::peak_memory::with_peak_memory;

use crate::plot::{pareto_front, scatter_figure, Figure, Point, ScatterPanel};
use crate::progress::{Progress, Stage};

use super::{
    reconstruct, NlosError, NlosInput, NlosJob, NlosMethod, NlosScenario, NlosSimulator,
    NlosVolume, ScenarioSize, SceneName, VirtualWave, VolumeAxis, WallKind,
};

/// One row of the trade table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NlosTradeRow {
    /// How the scene's data were made ([`NlosSimulator::name`]).
    pub simulator: &'static str,
    /// The scene.
    pub scene: &'static str,
    /// The wall.
    pub wall: &'static str,
    /// The method (with its iterations for `iterative`).
    pub method: String,
    /// Seconds of the reconstruction.
    pub seconds: f64,
    /// RMS of the depth error over the columns that hold the object, metres.
    pub depth_rmse_m: f64,
    /// PSNR of the front view (both normalised to 1) against the truth's, dB.
    pub front_psnr_db: f64,
    /// Voxels reconstructed.
    pub voxels: usize,
    /// How far the resident memory rose during the reconstruction, at its peak, bytes (`None`
    /// where the operating system does not say; see [`crate::peak_memory`]).
    pub peak_memory_bytes: Option<u64>,
}

/// The scenarios of the table: the letter and the patches behind the planar wall (confocal), the
/// letter behind the curved wall (laser spot).
pub const TRADE_SCENARIOS: [(SceneName, WallKind); 3] = [
    (SceneName::Letter, WallKind::Planar),
    (SceneName::Patches, WallKind::Planar),
    (SceneName::Letter, WallKind::Curved),
];

/// The truth's columns that hold the object, and the errors of `v` there: depth RMSE and the
/// front view's PSNR, `v` sampled at the truth's `(x, y)` (nearest column) over the truth's depths.
pub fn volume_errors(v: &NlosVolume, truth: &NlosVolume) -> (f64, f64) {
    let [tz, ty, tx] = truth.grid.dims;
    let [vz, vy, vx] = v.grid.dims;
    let (z_lo, z_hi) = (
        truth.grid.origin[2] - 0.5 * truth.grid.spacing[2],
        truth.grid.origin[2] + (tz as f64 - 0.5) * truth.grid.spacing[2],
    );
    let (_, _, truth_front) = truth.max_projection(VolumeAxis::Z);
    let truth_depth = truth.depth_map(1e-9);
    let mut front = vec![0.0; ty * tx];
    let mut depth = vec![f64::NAN; ty * tx];
    for iy in 0..ty {
        for ix in 0..tx {
            let p = truth.grid.position(0, iy, ix);
            let jx = ((p[0] - v.grid.origin[0]) / v.grid.spacing[0]).round();
            let jy = ((p[1] - v.grid.origin[1]) / v.grid.spacing[1]).round();
            if jx < 0.0 || jy < 0.0 || jx >= vx as f64 || jy >= vy as f64 {
                continue;
            }
            let (jx, jy) = (jx as usize, jy as usize);
            let mut best = (f64::NEG_INFINITY, f64::NAN);
            for iz in 0..vz {
                let z = v.grid.origin[2] + iz as f64 * v.grid.spacing[2];
                if z < z_lo || z > z_hi {
                    continue;
                }
                let val = v.values[(iz * vy + jy) * vx + jx];
                if val > best.0 {
                    best = (val, z);
                }
            }
            front[iy * tx + ix] = best.0.max(0.0);
            depth[iy * tx + ix] = best.1;
        }
    }
    let peak = front
        .iter()
        .copied()
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let tpeak = truth_front
        .iter()
        .copied()
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let mse: f64 = front
        .iter()
        .zip(&truth_front)
        .map(|(a, b)| (a / peak - b / tpeak).powi(2))
        .sum::<f64>()
        / front.len() as f64;
    let (mut se, mut count) = (0.0, 0usize);
    for (d, t) in depth.iter().zip(&truth_depth) {
        if t.is_finite() {
            // A column the method does not cover counts as the full depth range off.
            let e = if d.is_finite() { d - t } else { z_hi - z_lo };
            se += e * e;
            count += 1;
        }
    }
    let rmse = if count > 0 {
        (se / count as f64).sqrt()
    } else {
        f64::NAN
    };
    (rmse, -10.0 * mse.max(1e-300).log10())
}

/// Runs every applicable method on every scenario of [`TRADE_SCENARIOS`] at `size`, on data of
/// `simulator` with photon noise of `photons` per unit of the brightest sample, the virtual wave
/// `wave`, and FISTA at each count of `iterations`. `progress` hears [`Stage::TradeoffSweep`], one unit per
/// row.
///
/// [`NlosSimulator::Rendered`] is the honest table: every method (FISTA through the transient
/// model on the truth's grid included) reconstructs data rendered from the scene's geometry.
/// [`NlosSimulator::ModelMatched`] reproduces the earlier table, whose data came from the
/// iterative method's own operator (the inverse crime).
///
/// # Errors
/// A scenario or reconstruction error.
pub fn run_nlos_tradeoff(
    size: ScenarioSize,
    simulator: NlosSimulator,
    photons: Option<f64>,
    wave: VirtualWave,
    iterations: &[usize],
    progress: &mut dyn Progress,
) -> Result<Vec<NlosTradeRow>, NlosError> {
    let mut rows = Vec::new();
    let total: usize = TRADE_SCENARIOS
        .iter()
        .map(|(_, wall)| trade_methods(*wall).len() + iterations.len())
        .sum();
    progress.update(Stage::TradeoffSweep, 0, total);
    for (scene, wall) in TRADE_SCENARIOS {
        let s = NlosScenario::builtin(scene, wall, size)?;
        let y = s.simulate(simulator, photons, 7)?;
        let truth = s.truth.clone();
        let input = NlosInput::Simulated(Box::new(s), y);
        let mut jobs: Vec<(String, NlosJob)> = Vec::new();
        for &method in trade_methods(wall) {
            jobs.push((
                method.name().to_string(),
                NlosJob {
                    method,
                    wave,
                    ..NlosJob::default()
                },
            ));
        }
        for &it in iterations {
            jobs.push((
                format!("iterative ({it} it.)"),
                NlosJob {
                    method: NlosMethod::Iterative,
                    wave,
                    iterations: it,
                    ..NlosJob::default()
                },
            ));
        }
        for (name, job) in jobs {
            let start = Instant::now();
            let (run, peak_memory_bytes) = with_peak_memory(|| reconstruct(&input, &job));
            let run = run?;
            let seconds = start.elapsed().as_secs_f64();
            let (depth_rmse_m, front_psnr_db) = volume_errors(&run.volume, &truth);
            rows.push(NlosTradeRow {
                simulator: simulator.name(),
                scene: scene.name(),
                wall: wall.name(),
                method: name,
                seconds,
                depth_rmse_m,
                front_psnr_db,
                voxels: run.volume.grid.len(),
                peak_memory_bytes,
            });
            progress.update(Stage::TradeoffSweep, rows.len(), total);
        }
    }
    Ok(rows)
}

/// The direct methods the trade runs on a wall: all six on a planar one, those that take any
/// wall on a curved one.
fn trade_methods(wall: WallKind) -> &'static [NlosMethod] {
    if wall == WallKind::Planar {
        &[
            NlosMethod::Bp,
            NlosMethod::Fbp,
            NlosMethod::Lct,
            NlosMethod::Fk,
            NlosMethod::Phasor,
            NlosMethod::Hybrid,
        ]
    } else {
        &[NlosMethod::Bp, NlosMethod::Fbp, NlosMethod::Hybrid]
    }
}

/// The trade's files: `nlos_tradeoff.csv` (one row per reconstruction; an unmeasured peak
/// memory left empty) and `nlos_tradeoff.png` ([`nlos_tradeoff_figure`]) into `out`. The
/// caller commits the folder.
///
/// # Errors
/// A file that cannot be written or a figure that cannot be drawn.
pub fn write_nlos_tradeoff(rows: &[NlosTradeRow], out: &OutputFolder) -> Result<(), NlosError> {
    let mut csv = String::from(
        "simulator,scene,wall,method,seconds,peak_memory_bytes,depth_rmse_m,front_psnr_db,voxels\n",
    );
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{}",
            r.simulator,
            r.scene,
            r.wall,
            r.method,
            r.seconds,
            r.peak_memory_bytes.map_or(String::new(), |b| b.to_string()),
            r.depth_rmse_m,
            r.front_psnr_db,
            r.voxels
        );
    }
    write_atomically(&out.path().join("nlos_tradeoff.csv"), |w| {
        w.write_all(csv.as_bytes())
    })?;
    nlos_tradeoff_figure(rows)?.write_png(&out.path().join("nlos_tradeoff.png"))?;
    Ok(())
}

/// The trade figure: one panel per scenario, time (log) against the front view's PSNR, the
/// Pareto front ringed.
///
/// # Errors
/// A drawing failure.
pub fn nlos_tradeoff_figure(rows: &[NlosTradeRow]) -> Result<Figure, NlosError> {
    // The methods in order of first appearance.
    let mut methods: Vec<String> = Vec::new();
    for r in rows {
        if !methods.contains(&r.method) {
            methods.push(r.method.clone());
        }
    }
    let palette: [[u8; 3]; 8] = [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
        [140, 86, 75],
        [227, 119, 194],
        [23, 190, 207],
    ];
    let colour = |m: &str| palette[methods.iter().position(|x| x == m).unwrap_or(0) % 8];
    let mut panels = Vec::new();
    for (scene, wall) in TRADE_SCENARIOS {
        let sel: Vec<&NlosTradeRow> = rows
            .iter()
            .filter(|r| r.scene == scene.name() && r.wall == wall.name())
            .collect();
        let pairs: Vec<(f64, f64)> = sel.iter().map(|r| (r.seconds, r.front_psnr_db)).collect();
        let front = pareto_front(&pairs);
        panels.push(ScatterPanel {
            title: format!("{} behind the {} wall", scene.name(), wall.name()),
            x_label: "reconstruction time (s)".into(),
            y_label: "front-view PSNR (dB)".into(),
            points: sel
                .iter()
                .enumerate()
                .map(|(i, r)| Point {
                    seconds: r.seconds.max(1e-6),
                    value: r.front_psnr_db,
                    colour: colour(&r.method),
                    square: r.method.starts_with("iterative"),
                    filled: true,
                    pareto: front.contains(&i),
                })
                .collect(),
        });
    }
    let legend: Vec<(String, [u8; 3])> = methods.iter().map(|m| (m.clone(), colour(m))).collect();
    let data = match rows.first().map(|r| r.simulator) {
        Some(name) if name == NlosSimulator::ModelMatched.name() => {
            "data through the transient model on the truth's voxels (model-matched)"
        }
        _ => "data rendered from the scenes' geometry",
    };
    Ok(scatter_figure(
        &panels,
        &legend,
        &format!(
            "{data}; squares: FISTA through the transient model; discs: direct methods; ringed: Pareto front"
        ),
    )?)
}
