//! The NLOS pipeline a command runs: read an input (an LCT MAT-file, a LIFT wall cube, or a
//! built-in scenario), reconstruct with one method, and write the volume, its projections, a
//! depth map and a report into a folder that appears whole or not at all.

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use clip_operators::analysis::OpNormParams;
use serde::Serialize;

use clip_solvers::Monitor;

use crate::io::{write_json, write_npy, ArrayData, ElementType, OutputFolder};
use crate::map_figure::{map_figure_with_axes, MapAxes};
use crate::reconstruction::{PriorKind, ReconstructionParams, Reconstructor, SolverKind};
use crate::run_header::RunHeader;

use super::{
    back_project, filtered_back_project, fk_migration, hybrid_phasor_field, lct,
    lift_phasor_backprojection, phasor_field, ConfocalScan, Illumination, LctParams,
    LiftPhasorParams, MeasuredTransient, NlosError, NlosScenario, NlosVolume, PhasorFieldParams,
    RelayWall, TimeAxis, TransientModel, VirtualWave, VolumeAxis, VolumeGrid, WallKind,
};

/// A reconstruction method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NlosMethod {
    /// Back-projection (the adjoint without falloff).
    Bp,
    /// Filtered back-projection (Laplacian along depth).
    Fbp,
    /// The light-cone transform (confocal planar scans).
    Lct,
    /// f-k migration (confocal planar scans).
    Fk,
    /// Phasor field: the RSD on a regular planar wall; on a measured wall, the LIFT authors'
    /// phasor back-projection with coherence factor.
    Phasor,
    /// The hybrid: migration to a virtual plane, then the RSD (any wall).
    Hybrid,
    /// FISTA on `1/2 ||A x - y||^2 + lambda ||x||_1`, `x >= 0`, through the transient model.
    Iterative,
}

clip_operators::named_variants!(NlosMethod, "NLOS method", {
    Bp => "bp", "back-projection (ellipsoids, no falloff)",
    Fbp => "fbp", "filtered back-projection (Laplacian along depth)",
    Lct => "lct", "the light-cone transform (confocal planar scans)",
    Fk => "fk", "f-k migration (confocal planar scans)",
    Phasor => "phasor", "phasor field: RSD on a planar wall; the LIFT authors' phasor back-projection on a wall cube",
    Hybrid => "hybrid", "migration to a virtual plane, then the RSD (any wall)",
    Iterative => "iterative", "FISTA with L1 and non-negativity through the transient model",
});

impl NlosMethod {
    /// The method `clip nlos` uses when none is asked for: LCT on a confocal scan of a planar
    /// wall (what LCT data are published with); on a LIFT wall cube the phasor field, the LIFT
    /// authors' method (about a minute on LetterN with 2 threads; the hybrid takes 2 s but
    /// shows a blob where the phasor field shows the letter); the hybrid on a simulated curved
    /// or disconnected wall (LCT needs a planar confocal scan); LCT on a simulated planar wall.
    pub fn default_for(input: &NlosInput) -> NlosMethod {
        match input {
            NlosInput::Confocal(_) => NlosMethod::Lct,
            NlosInput::Measured(_) => NlosMethod::Phasor,
            NlosInput::Simulated(s, _) if s.wall_kind == WallKind::Planar => NlosMethod::Lct,
            NlosInput::Simulated(..) => NlosMethod::Hybrid,
        }
    }
}

/// What a reconstruction reads.
#[derive(Debug, Clone)]
pub enum NlosInput {
    /// A confocal scan of a planar wall (LCT data, preprocessed as published).
    Confocal(ConfocalScan),
    /// A non-confocal transient on a measured wall (a LIFT wall cube).
    Measured(MeasuredTransient),
    /// A built-in scenario and its simulated transient.
    Simulated(Box<NlosScenario>, Vec<f64>),
}

impl NlosInput {
    /// Reads `path`: a `.mat` LCT file (with the published preprocessing: two time halvings, the
    /// direct reflection trimmed), or a wall cube (`wall_cube.json` or `wall_cube.npy`).
    ///
    /// # Errors
    /// An unknown extension or the reader's errors.
    pub fn read(path: &Path) -> Result<Self, NlosError> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("mat") => Ok(NlosInput::Confocal(
                ConfocalScan::read_lct_mat(path)?.published_lct_preprocessing()?,
            )),
            Some("json") | Some("npy") => Ok(NlosInput::Measured(
                MeasuredTransient::read_wall_cube(path)?,
            )),
            _ => Err(NlosError::invalid(
                "input",
                path.display(),
                "must be an LCT .mat file or a wall cube (.json sidecar or .npy)",
            )),
        }
    }

    /// The sampling pitch of the input's relay wall, metres ([`RelayWall::grid_spacing`]; `None`
    /// for a wall that is not a grid).
    ///
    /// # Errors
    /// An input whose wall cannot be built.
    pub fn wall_spacing(&self) -> Result<Option<f64>, NlosError> {
        Ok(self.transient()?.0.grid_spacing())
    }

    /// The wall, illumination, time axis and data `[points, bins]` of the input.
    fn transient(&self) -> Result<(RelayWall, Illumination, TimeAxis, &[f64]), NlosError> {
        match self {
            NlosInput::Confocal(scan) => Ok((
                scan.wall()?,
                Illumination::Confocal,
                TimeAxis::new(scan.nt, scan.bin_s, 0.0)?.rounded(),
                &scan.data,
            )),
            NlosInput::Measured(m) => Ok((m.wall.clone(), m.illumination, m.time, &m.data)),
            NlosInput::Simulated(s, y) => Ok(((*s.wall).clone(), s.illumination, s.time, y)),
        }
    }
}

/// The settings of [`reconstruct`].
#[derive(Debug, Clone, PartialEq)]
pub struct NlosJob {
    /// The method.
    pub method: NlosMethod,
    /// The virtual wave of the phasor methods.
    pub wave: VirtualWave,
    /// The voxel of bp, fbp and iterative (metres; `None`: 2 cm, or the scenario's grid).
    pub voxel_m: Option<f64>,
    /// FISTA iterations.
    pub iterations: usize,
    /// The L1 weight of the iterative solve, relative to `max |A^T y|`.
    pub l1_weight: f64,
    /// The Wiener SNR of LCT.
    pub snr: f64,
}

impl Default for NlosJob {
    fn default() -> Self {
        NlosJob {
            method: NlosMethod::Lct,
            wave: VirtualWave::default(),
            voxel_m: None,
            iterations: 50,
            l1_weight: 0.01,
            snr: 0.8,
        }
    }
}

/// A reconstruction and what it took.
#[derive(Debug, Clone)]
pub struct NlosRun {
    /// The volume.
    pub volume: NlosVolume,
    /// The method.
    pub method: NlosMethod,
    /// Seconds of the reconstruction (not counting reading).
    pub seconds: f64,
    /// A description of the input.
    pub input: String,
}

/// The grid of the time-domain methods: the scenario's, or the volume the time window can
/// hold at `voxel_m` (2 cm by default), from just in front of the wall.
fn time_domain_grid(
    input: &NlosInput,
    wall: &RelayWall,
    time: &TimeAxis,
    voxel_m: Option<f64>,
) -> Result<VolumeGrid, NlosError> {
    if let (NlosInput::Simulated(s, _), None) = (input, voxel_m) {
        return Ok(s.grid);
    }
    VolumeGrid::for_path_window(wall, time.path_window(), voxel_m.unwrap_or(0.02), 0.0)
}

/// Wall-point-voxel pairs one thread evaluates per second in one pass of the time-domain
/// transient model (back-projection, or one application of FISTA's model): measured with
/// `clip nlos --method bp` on LetterN's wall cube (15 625 wall points x 143 220 voxels of 2 cm,
/// 2.24e9 pairs in 32.7 s on 2 threads of the project's 2-core machine). An estimate for a
/// message before a long run, not a control.
pub const TIME_DOMAIN_PAIRS_PER_THREAD_SECOND: f64 = 3.4e7;

/// The work of a time-domain method (`bp`, `fbp`, `iterative`) on an input: every pass visits
/// every wall point for every voxel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeDomainWork {
    /// Wall points.
    pub wall_points: usize,
    /// Voxels of the grid.
    pub voxels: usize,
    /// Passes over the data: 1 for `bp` and `fbp`; for `iterative` two per FISTA iteration and
    /// one for the adjoint that scales the weight.
    pub passes: usize,
    /// For `iterative`: the most passes the power iteration estimating `||A||` may add (two per
    /// iteration, 200 iterations at most; it usually stops well before).
    pub norm_passes_at_most: usize,
}

impl TimeDomainWork {
    /// Seconds the passes take on `threads` threads at [`TIME_DOMAIN_PAIRS_PER_THREAD_SECOND`],
    /// without the power iteration and with all of it.
    pub fn expected_seconds(&self, threads: usize) -> [f64; 2] {
        let pass = (self.wall_points * self.voxels) as f64
            / (TIME_DOMAIN_PAIRS_PER_THREAD_SECOND * threads.max(1) as f64);
        [
            pass * self.passes as f64,
            pass * (self.passes + self.norm_passes_at_most) as f64,
        ]
    }
}

/// The work `job` does on `input` when its method is a time-domain one (`None` for LCT, f-k and
/// the phasor methods, whose cost is a few FFTs of the data).
///
/// # Errors
/// The input's transient or grid cannot be formed.
pub fn time_domain_work(
    input: &NlosInput,
    job: &NlosJob,
) -> Result<Option<TimeDomainWork>, NlosError> {
    let passes = match job.method {
        NlosMethod::Bp | NlosMethod::Fbp => 1,
        NlosMethod::Iterative => 2 * job.iterations.max(1) + 1,
        _ => return Ok(None),
    };
    let (wall, _, time, _) = input.transient()?;
    let grid = time_domain_grid(input, &wall, &time, job.voxel_m)?;
    Ok(Some(TimeDomainWork {
        wall_points: wall.len(),
        voxels: grid.len(),
        passes,
        // Two passes per power iteration, at most `max_iter` of them (the Reconstructor's).
        norm_passes_at_most: if job.method == NlosMethod::Iterative {
            2 * OpNormParams::default().max_iter
        } else {
            0
        },
    }))
}

/// Reconstructs `input` with `job`.
///
/// # Errors
/// A method that does not apply to the input (LCT and f-k need a confocal planar scan), or the
/// method's own errors.
pub fn reconstruct(input: &NlosInput, job: &NlosJob) -> Result<NlosRun, NlosError> {
    let start = Instant::now();
    let (wall, illumination, time, data) = input.transient()?;
    // The file's scan is borrowed; a simulated transient becomes a scan (a copy of its data).
    let confocal_scan = || -> Result<Cow<'_, ConfocalScan>, NlosError> {
        match input {
            NlosInput::Confocal(scan) => Ok(Cow::Borrowed(scan)),
            NlosInput::Simulated(s, y) => Ok(Cow::Owned(s.confocal_scan(y.clone())?)),
            NlosInput::Measured(_) => Err(NlosError::invalid(
                "method",
                job.method.name(),
                "LCT and f-k need a confocal scan of a planar wall; use phasor or hybrid",
            )),
        }
    };
    if matches!(job.method, NlosMethod::Phasor | NlosMethod::Hybrid) {
        job.wave.check_sampled_by(wall.grid_spacing())?;
    }
    let phasor_params = PhasorFieldParams {
        wave: job.wave,
        ..PhasorFieldParams::default()
    };
    let volume = match job.method {
        NlosMethod::Lct => lct(
            &*confocal_scan()?,
            LctParams {
                snr: job.snr,
                diffuse: false,
            },
        )?,
        NlosMethod::Fk => fk_migration(&*confocal_scan()?)?,
        NlosMethod::Bp | NlosMethod::Fbp => {
            let grid = time_domain_grid(input, &wall, &time, job.voxel_m)?;
            let model = TransientModel::new(Arc::new(wall), grid, illumination, time, false)?;
            if job.method == NlosMethod::Bp {
                back_project(&model, data)?
            } else {
                filtered_back_project(&model, data)?
            }
        }
        NlosMethod::Phasor => match input {
            NlosInput::Measured(m) => lift_phasor_backprojection(
                data,
                time.bins,
                &wall,
                m.laser(),
                time.bin_m(),
                m.receive_delay_bins,
                &LiftPhasorParams {
                    wave: job.wave,
                    ..LiftPhasorParams::default()
                },
            )?,
            _ => phasor_field(data, &wall, illumination, &time, &phasor_params)?,
        },
        NlosMethod::Hybrid => {
            hybrid_phasor_field(data, &wall, illumination, &time, &phasor_params)?
        }
        NlosMethod::Iterative => {
            let grid = time_domain_grid(input, &wall, &time, job.voxel_m)?;
            iterative(input, wall, illumination, time, grid, data, job)?
        }
    };
    Ok(NlosRun {
        volume,
        method: job.method,
        seconds: start.elapsed().as_secs_f64(),
        input: describe(input),
    })
}

fn describe(input: &NlosInput) -> String {
    match input {
        NlosInput::Confocal(s) => format!(
            "confocal scan {} x {} x {} ({} ps bins, half-width {} m)",
            s.n,
            s.n,
            s.nt,
            s.bin_s * 1e12,
            s.half_width
        ),
        NlosInput::Measured(m) => format!(
            "wall cube {} ({} points x {} bins)",
            m.source.display(),
            m.wall.len(),
            m.time.bins
        ),
        NlosInput::Simulated(s, _) => format!(
            "simulated scene {} behind the {} wall",
            s.scene.name(),
            s.wall_kind.name()
        ),
    }
}

/// FISTA with non-negativity and L1 through the model (with falloff, and the scenario's sensor
/// response for simulated data).
fn iterative(
    input: &NlosInput,
    wall: RelayWall,
    illumination: Illumination,
    time: TimeAxis,
    grid: VolumeGrid,
    data: &[f64],
    job: &NlosJob,
) -> Result<NlosVolume, NlosError> {
    let op = match input {
        NlosInput::Simulated(s, _) => s.operator(grid)?,
        _ => Arc::new(TransientModel::new(
            Arc::new(wall),
            grid,
            illumination,
            time,
            true,
        )?),
    };
    let rec = Reconstructor::<f64>::new(op.clone(), grid.dims.to_vec(), None)?;
    // The weight scales with the data: a fraction of max |A^T y| (lambda above it gives 0).
    let back = op.apply_adjoint_alloc(data);
    let scale = back.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let params = ReconstructionParams {
        solver: SolverKind::Fista,
        prior: PriorKind::NonNegativeL1,
        weight: job.l1_weight * scale.max(f64::MIN_POSITIVE),
        max_iter: job.iterations.max(1),
        tol: 0.0,
    };
    let r = rec.solve(data, &params, None, &mut Monitor::new().objective_every(0))?;
    Ok(NlosVolume::new(grid, r.image))
}

/// The files [`write_nlos_outputs`] writes.
pub const NLOS_OUTPUT_FILES: [&str; 7] = [
    "volume.npy",
    "mip_z.png",
    "mip_y.png",
    "mip_x.png",
    "depth.npy",
    "depth.png",
    "report.json",
];

#[derive(Serialize)]
struct Report<'a> {
    schema: &'static str,
    #[serde(flatten)]
    header: &'a RunHeader,
    method: NlosMethod,
    input: &'a str,
    seconds: f64,
    volume: VolumeReport,
    job: JobReport,
    files: [&'static str; 7],
}

#[derive(Serialize)]
struct VolumeReport {
    dims_zyx: [usize; 3],
    origin_xyz_m: [f64; 3],
    spacing_xyz_m: [f64; 3],
    layout: &'static str,
    brightest_xyz_m: [f64; 3],
    max_value: f64,
}

#[derive(Serialize)]
struct JobReport {
    wavelength_m: f64,
    cycles: f64,
    voxel_m: Option<f64>,
    iterations: usize,
    l1_weight: f64,
    snr: f64,
}

/// The depth map's threshold: columns whose brightest voxel is under this fraction of the
/// volume's maximum have no depth.
pub const DEPTH_THRESHOLD: f64 = 0.2;

fn normalised(v: &[f64]) -> Vec<f64> {
    let peak = v.iter().copied().fold(0.0, f64::max);
    if peak > 0.0 {
        v.iter().map(|x| (x / peak).max(0.0)).collect()
    } else {
        vec![0.0; v.len()]
    }
}

/// Writes `run` into `out`: `volume.npy` (float32 `[nz, ny, nx]`), the maximum-intensity
/// projections along `z` (the view from the wall, rows `y`, columns `x`), `y` and `x` (rows `z`,
/// the wall at the top) as figures normalised to the maximum, with their axes in metres and the
/// voxels' true aspect, `depth.npy` (metres, NaN where no object) and its figure, and `report.json` (`header` (tool, version, threads, command line, seed), method,
/// input, time, volume geometry, parameters).
///
/// # Errors
/// The folder or a file cannot be written.
pub fn write_nlos_outputs(
    run: &NlosRun,
    job: &NlosJob,
    header: &RunHeader,
    out: &Path,
) -> Result<PathBuf, NlosError> {
    let folder = OutputFolder::new(out)?;
    let dir = folder.path().to_path_buf();
    let v = &run.volume;
    let [nz, ny, nx] = v.grid.dims;
    let npy = |name: &str, shape: Vec<usize>, data: Vec<f64>| -> Result<(), NlosError> {
        let a = ArrayData::new(shape, data, ElementType::F32).ok_or_else(|| {
            NlosError::invalid("output", name.to_string(), "data does not match its shape")
        })?;
        write_npy(&dir.join(name), &a)?;
        Ok(())
    };
    npy("volume.npy", vec![nz, ny, nx], v.values.clone())?;
    // Each projection with its physical axes (grid axes 0: z, 1: y, 2: x) at the voxels' aspect.
    let extent = |a: usize| {
        let c = v.grid.axis(a);
        [c[0], c[c.len() - 1]]
    };
    let label = ["z, from the wall (m)", "y (m)", "x (m)"];
    // A map of the volume's `rows` and `cols` axes; `spacing` is stored `[x, y, z]`.
    let axes = |rows: usize, cols: usize| MapAxes {
        x_label: label[cols],
        x_range: extent(cols),
        y_label: label[rows],
        y_range: extent(rows),
        pixel_aspect: v.grid.spacing[2 - rows] / v.grid.spacing[2 - cols],
    };
    for (axis, name, rows_axis, cols_axis, title) in [
        (
            VolumeAxis::Z,
            "mip_z.png",
            1,
            2,
            "normalised maximum along z: the volume seen from the wall",
        ),
        (
            VolumeAxis::Y,
            "mip_y.png",
            0,
            2,
            "normalised maximum along y: from above, the wall at the top",
        ),
        (
            VolumeAxis::X,
            "mip_x.png",
            0,
            1,
            "normalised maximum along x: from the side, the wall at the top",
        ),
    ] {
        let (rows, cols, mip) = v.max_projection(axis);
        map_figure_with_axes(
            &normalised(&mip),
            None,
            cols,
            rows,
            [0.0, 1.0],
            title,
            "",
            Some(&axes(rows_axis, cols_axis)),
        )?
        .write_png(&dir.join(name))?;
    }
    let depth = v.depth_map(DEPTH_THRESHOLD);
    npy("depth.npy", vec![ny, nx], depth.clone())?;
    let valid: Vec<bool> = depth.iter().map(|d| d.is_finite()).collect();
    let zs = v.grid.axis(0);
    let range = [zs[0], zs[zs.len() - 1].max(zs[0] + 1e-9)];
    let filled: Vec<f64> = depth
        .iter()
        .map(|d| if d.is_finite() { *d } else { range[0] })
        .collect();
    map_figure_with_axes(
        &filled,
        Some(&valid),
        nx,
        ny,
        range,
        "z of the brightest voxel (black: nothing there)",
        "m",
        Some(&axes(1, 2)),
    )?
    .write_png(&dir.join("depth.png"))?;
    let report = Report {
        schema: "clip-nlos-report/1",
        header,
        method: run.method,
        input: &run.input,
        seconds: run.seconds,
        volume: VolumeReport {
            dims_zyx: v.grid.dims,
            origin_xyz_m: v.grid.origin,
            spacing_xyz_m: v.grid.spacing,
            layout:
                "float32 C order [z, y, x]; voxel (iz, iy, ix) at origin + (ix dx, iy dy, iz dz)",
            brightest_xyz_m: v.argmax_position(),
            max_value: v.max_value(),
        },
        job: JobReport {
            wavelength_m: job.wave.wavelength_m,
            cycles: job.wave.cycles,
            voxel_m: job.voxel_m,
            iterations: job.iterations,
            l1_weight: job.l1_weight,
            snr: job.snr,
        },
        files: NLOS_OUTPUT_FILES,
    };
    write_json(&dir.join("report.json"), &report)?;
    Ok(folder.commit()?)
}
