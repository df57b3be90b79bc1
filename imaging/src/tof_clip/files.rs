//! ToF-CLIP files: the snapshot as `.npy` with a JSON sidecar of its camera
//! ([`write_snapshot`], [`read_snapshot`]), and a reconstruction's outputs
//! ([`write_reconstruction`]), each folder written whole or not at all.

use std::path::{Path, PathBuf};

use clip_operators::RealScalar;
use serde::{Deserialize, Serialize};

use super::{HiddenReturns, Rendering, TofClipCamera, TofReconstruction};
use crate::io::{
    read_json, read_npy, write_json, write_npy, write_ply, ArrayData, ElementType, OutputFolder,
    PlyFormat,
};
use crate::map_figure::map_figure;
use crate::ImagingError;

/// The schema of [`SnapshotSidecar`].
pub const SNAPSHOT_SCHEMA: &str = "clip-tof-snapshot/1";

/// What `snapshot.json` records beside `snapshot.npy` (float32, C order, `[views, n, bins]`,
/// expected photons plus noise).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapshotSidecar {
    /// [`SNAPSHOT_SCHEMA`].
    pub schema: String,
    /// The snapshot file, relative to the sidecar.
    pub snapshot_file: String,
    /// `[views, n, bins]`.
    pub shape: [usize; 3],
    /// The camera (geometry, lenslet angles, time axis, pulse).
    pub camera: TofClipCamera,
    /// The built-in scene, when simulated from one.
    pub scene: Option<String>,
    /// Photons per pixel at 1 m and sub-rays per pixel of the simulation.
    pub photons_at_1m: Option<f64>,
    /// Sub-rays per pixel along each axis.
    pub supersample: Option<usize>,
    /// Read noise standard deviation, photons (Poisson noise at one photon per unit).
    pub read_noise: Option<f64>,
    /// The noise seed.
    pub seed: Option<u64>,
}

impl SnapshotSidecar {
    /// The sidecar of a simulated snapshot.
    pub fn simulated(
        camera: &TofClipCamera,
        scene: &str,
        rendering: &Rendering,
        read_noise: f64,
        seed: u64,
    ) -> Self {
        SnapshotSidecar {
            schema: SNAPSHOT_SCHEMA.into(),
            snapshot_file: "snapshot.npy".into(),
            shape: [camera.views(), camera.n, camera.time.bins],
            camera: camera.clone(),
            scene: Some(scene.into()),
            photons_at_1m: Some(rendering.photons_at_1m),
            supersample: Some(rendering.supersample),
            read_noise: Some(read_noise),
            seed: Some(seed),
        }
    }
}

/// Writes `snapshot.npy` and `snapshot.json` (plus `extra` files written by `write_extra` into the
/// folder) into `out`, which appears whole or not at all.
///
/// # Errors
/// A snapshot of another length than the sidecar's shape, or a file that cannot be written.
pub fn write_snapshot(
    out: &Path,
    snapshot: &[f64],
    sidecar: &SnapshotSidecar,
    write_extra: impl FnOnce(&Path) -> Result<(), ImagingError>,
) -> Result<PathBuf, ImagingError> {
    let array =
        ArrayData::new(sidecar.shape, snapshot.to_vec(), ElementType::F32).ok_or_else(|| {
            ImagingError::invalid(
                "snapshot",
                snapshot.len(),
                format!("must hold {:?} values", sidecar.shape),
            )
        })?;
    let folder = OutputFolder::new(out)?;
    let dir = folder.path().to_path_buf();
    write_npy(&dir.join(&sidecar.snapshot_file), &array)?;
    write_json(&dir.join("snapshot.json"), sidecar)?;
    write_extra(&dir)?;
    Ok(folder.commit()?)
}

/// Reads a snapshot and its sidecar (`NAME.json` beside `NAME.npy`), checked against each
/// other: the schema, the shape of the array against the camera's, the camera itself, finite
/// values. A folder stands for the `snapshot.npy` in it (what [`write_snapshot`] writes).
///
/// # Errors
/// A missing or malformed file, a sidecar of another schema or camera, an array of another
/// shape, or a value that is not finite.
pub fn read_snapshot(path: &Path) -> Result<(Vec<f64>, SnapshotSidecar), ImagingError> {
    let in_folder;
    let path = if path.is_dir() {
        in_folder = path.join("snapshot.npy");
        in_folder.as_path()
    } else {
        path
    };
    let sidecar_path = path.with_extension("json");
    let sidecar: SnapshotSidecar = read_json(&sidecar_path, "ToF-CLIP sidecar JSON")?;
    if sidecar.schema != SNAPSHOT_SCHEMA {
        return Err(ImagingError::invalid(
            "sidecar schema",
            &sidecar.schema,
            format!("expected {SNAPSHOT_SCHEMA}"),
        ));
    }
    sidecar.camera.validate()?;
    let expected = [
        sidecar.camera.views(),
        sidecar.camera.n,
        sidecar.camera.time.bins,
    ];
    if sidecar.shape != expected {
        return Err(ImagingError::invalid(
            "sidecar shape",
            format!("{:?}", sidecar.shape),
            format!("the camera records {expected:?}"),
        ));
    }
    let array = read_npy(path)?;
    if array.shape.dims() != expected {
        return Err(ImagingError::invalid(
            "snapshot array",
            &array.shape,
            format!("the sidecar's camera records {expected:?}"),
        ));
    }
    if let Some(i) = array.first_non_finite() {
        return Err(ImagingError::invalid(
            "snapshot",
            format!("value {} at index {i}", array.data[i]),
            "must be finite",
        ));
    }
    Ok((array.data, sidecar))
}

/// The files [`write_reconstruction`] adds with hidden returns ([`HiddenReturns`]); their points
/// join `points.ply`.
pub const HIDDEN_RETURN_FILES: [&str; 2] = ["range_behind.npy", "range_behind.png"];

/// The files [`write_reconstruction`] writes.
pub const RECONSTRUCTION_FILES: [&str; 10] = [
    "refocused.npy",
    "all_in_focus.npy",
    "range.npy",
    "depth.npy",
    "all_in_focus.png",
    "range.png",
    "depth.png",
    "points.ply",
    "points_ascii.ply",
    "report.json",
];

/// The finite positive range of `values` where `valid`, or `[0, 1]` when there is none (a map
/// needs an increasing range).
fn colour_range(values: &[f64], valid: &[bool]) -> [f64; 2] {
    let (lo, hi) = values
        .iter()
        .zip(valid)
        .filter(|(v, &ok)| ok && v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (&v, _)| {
            (lo.min(v), hi.max(v))
        });
    if lo.is_finite() && hi > lo {
        [lo, hi]
    } else if lo.is_finite() {
        [lo - 0.5, lo + 0.5]
    } else {
        [0.0, 1.0]
    }
}

/// Writes a reconstruction into `out` (whole or not at all): the refocused cube of the gated
/// bins `[n, n, gate.bins.len()]` (time-gain compensated; slice `j` is bin `gate.bins[j]`, which
/// a report made by the CLI lists), the all-in-focus, range and depth (`z`) images as
/// `.npy` and as PNG maps with colour bars (pixels without a return in black), the point cloud
/// as binary and ASCII PLY with reflectance, and `report` as `report.json`. With `hidden`, also
/// the range behind the first return ([`HIDDEN_RETURN_FILES`]), and its points in the PLY files
/// beside the first returns.
///
/// # Errors
/// A file that cannot be written (nothing is left behind).
pub fn write_reconstruction<T: RealScalar>(
    rec: &TofReconstruction<T>,
    camera: &TofClipCamera,
    out: &Path,
    report: &impl Serialize,
    hidden: Option<&HiddenReturns>,
) -> Result<PathBuf, ImagingError> {
    let n = camera.n;
    let folder = OutputFolder::new(out)?;
    let dir = folder.path().to_path_buf();
    let kept = rec.gate.bins.len();
    let cube: Vec<f64> = rec.cube.iter().map(|v| v.to_f64_lossy()).collect();
    let npy = |name: &str, shape: Vec<usize>, data: Vec<f64>| -> Result<(), ImagingError> {
        let array = ArrayData::new(shape, data, ElementType::F32)
            .ok_or_else(|| ImagingError::invalid("array", name, "shape and data disagree"))?;
        Ok(write_npy(&dir.join(name), &array)?)
    };
    npy("refocused.npy", vec![n, n, kept], cube)?;
    let valid: Vec<bool> = rec.range.range_m.iter().map(|&r| r > 0.0).collect();
    // Depth along the optical axis: the range times the cosine of the pixel's ray.
    let (f, c) = (camera.focal_px(), (n as f64 - 1.0) / 2.0);
    let depth: Vec<f64> = rec
        .range
        .range_m
        .iter()
        .enumerate()
        .map(|(p, &r)| {
            let (x, y) = (((p % n) as f64 - c) / f, ((p / n) as f64 - c) / f);
            r / (1.0 + x * x + y * y).sqrt()
        })
        .collect();
    npy("all_in_focus.npy", vec![n, n], rec.all_in_focus.clone())?;
    npy("range.npy", vec![n, n], rec.range.range_m.clone())?;
    npy("depth.npy", vec![n, n], depth.clone())?;
    let all = vec![true; n * n];
    map_figure(
        &rec.all_in_focus,
        None,
        n,
        n,
        colour_range(&rec.all_in_focus, &all),
        "all-in-focus (photons at the reference range)",
        "",
    )?
    .write_png(&dir.join("all_in_focus.png"))?;
    map_figure(
        &rec.range.range_m,
        Some(&valid),
        n,
        n,
        colour_range(&rec.range.range_m, &valid),
        "range along each pixel's ray",
        "m",
    )?
    .write_png(&dir.join("range.png"))?;
    map_figure(
        &depth,
        Some(&valid),
        n,
        n,
        colour_range(&depth, &valid),
        "depth (z)",
        "m",
    )?
    .write_png(&dir.join("depth.png"))?;
    let merged;
    let points = match hidden {
        None => &rec.points,
        Some(h) => {
            let behind: Vec<bool> = h.range_m.iter().map(|&r| r > 0.0).collect();
            npy("range_behind.npy", vec![n, n], h.range_m.clone())?;
            map_figure(
                &h.range_m,
                Some(&behind),
                n,
                n,
                colour_range(&h.range_m, &behind),
                "range behind the first return (what other views see)",
                "m",
            )?
            .write_png(&dir.join("range_behind.png"))?;
            merged = h.merged_with(&rec.points)?;
            &merged
        }
    };
    write_ply(
        &dir.join("points.ply"),
        points,
        PlyFormat::BinaryLittleEndian,
    )?;
    write_ply(&dir.join("points_ascii.ply"), points, PlyFormat::Ascii)?;
    write_json(&dir.join("report.json"), report)?;
    Ok(folder.commit()?)
}
