//! [`write_demo`]: the main job's files.

use std::path::Path;

use super::DemoRun;
use crate::io::{write_json, write_npy, write_png, ArrayData, ElementType, OutputFolder};
use crate::map_figure::map_figure;
use crate::ImagingError;

/// The refocused image of sweep depth `i` at `depth` metres.
fn refocus_png(i: usize, depth: f64) -> String {
    format!("refocus_{i}_{depth:.2}m.png")
}

/// The files [`write_demo`] writes for a sweep over `depths`, in order.
pub(crate) fn file_names(depths: &[f64]) -> Vec<String> {
    let mut names: Vec<String> = [
        "ground_truth.png",
        "adjoint_near.png",
        "all_in_focus.png",
        "depth_index.png",
    ]
    .map(String::from)
    .to_vec();
    names.extend(depths.iter().enumerate().map(|(i, &d)| refocus_png(i, d)));
    names.extend(
        [
            "focal_stack.png",
            "measurements.npy",
            "refocus_stack.npy",
            "all_in_focus.npy",
            "depth_map_m.npy",
            "report.json",
        ]
        .map(String::from),
    );
    names
}

fn array(
    shape: Vec<usize>,
    data: Vec<f64>,
    element: ElementType,
) -> Result<ArrayData, ImagingError> {
    let len = data.len();
    ArrayData::new(shape.clone(), data, element).ok_or_else(|| {
        ImagingError::invalid("array", len, format!("does not fill the shape {shape:?}"))
    })
}

fn png(dir: &Path, name: &str, image: &[f64], shape: [usize; 2]) -> Result<(), ImagingError> {
    Ok(write_png(
        &dir.join(name),
        &array(shape.to_vec(), image.to_vec(), ElementType::U8)?,
    )?)
}

fn npy(dir: &Path, name: &str, data: Vec<f64>, shape: Vec<usize>) -> Result<(), ImagingError> {
    Ok(write_npy(
        &dir.join(name),
        &array(shape, data, ElementType::F64)?,
    )?)
}

/// Writes `run` into `out` (PNGs clipped to `[0, 1]`, `.npy` arrays in `f64`, `report.json`):
/// exactly the files of `run.report.files`. The caller commits the folder.
///
/// # Errors
/// A file that cannot be written.
pub fn write_demo(run: &DemoRun, out: &OutputFolder) -> Result<(), ImagingError> {
    let dir = out.path();
    let r = &run.report;
    let n = r.job.size;
    let depths: Vec<f64> = r.sweep.iter().map(|d| d.depth_m).collect();
    let count = depths.len();
    png(dir, "ground_truth.png", &run.truth, [n, n])?;
    png(dir, "adjoint_near.png", &run.adjoint, [n, n])?;
    png(dir, "all_in_focus.png", &run.all_in_focus, [n, n])?;
    // The depth of sharpest focus in metres, with a colour bar (the sweep's nearest to farthest),
    // black where the all-in-focus image holds under 5 % of its brightest value (no object there,
    // so no depth to read).
    let depth_m: Vec<f64> = run
        .depth_index
        .iter()
        .map(|&i| depths[i.min(count - 1)])
        .collect();
    let (near, far) = depths.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| {
        (lo.min(d), hi.max(d))
    });
    let brightest = run.all_in_focus.iter().fold(0.0f64, |m, &v| m.max(v));
    let lit: Vec<bool> = run
        .all_in_focus
        .iter()
        .map(|&v| v > 0.05 * brightest)
        .collect();
    map_figure(
        &depth_m,
        Some(&lit),
        n,
        n,
        [near, far.max(near * (1.0 + 1e-9))],
        "depth of sharpest focus",
        "m",
    )?
    .write_png(&dir.join("depth_index.png"))?;
    let mut strip = vec![0.0; n * n * count];
    for (i, im) in run.stack.images.iter().enumerate() {
        png(dir, &refocus_png(i, depths[i]), im, [n, n])?;
        for row in 0..n {
            let at = row * n * count + i * n;
            strip[at..at + n].copy_from_slice(&im[row * n..(row + 1) * n]);
        }
    }
    png(dir, "focal_stack.png", &strip, [n, n * count])?;
    let bins = run.measurements.len() / r.views.max(1);
    npy(
        dir,
        "measurements.npy",
        run.measurements.clone(),
        vec![r.views, bins],
    )?;
    npy(
        dir,
        "refocus_stack.npy",
        run.stack.images.concat(),
        vec![count, n, n],
    )?;
    npy(
        dir,
        "all_in_focus.npy",
        run.all_in_focus.clone(),
        vec![n, n],
    )?;
    let depth_map: Vec<f64> = run.depth_index.iter().map(|&i| depths[i]).collect();
    npy(dir, "depth_map_m.npy", depth_map, vec![n, n])?;
    write_json(&dir.join("report.json"), r)?;
    Ok(())
}
