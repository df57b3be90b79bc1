//! Side-by-side check of the 7-lenslet projection against scikit-image's `radon` on the very same
//! slices, saved by the peer script:
//!
//! ```text
//! $PY ../shared/peers/peers.py run radon7 --slices 1016 --save /tmp/radon7
//! cargo run --release --example radon7_compare -- /tmp/radon7 [footprint|linear]
//! ```
//!
//! Reads `input.npy` (`[S, 125, 125]` float64) and `output.npy` (`[S, 177, 7]`), projects every slice
//! with `LensletArray` (177 bins, full field of view: skimage's `circle=False` geometry), and prints
//! the relative difference, the mass error and the time of both layouts, with the footprint
//! projector (the default) or the linear splat.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use clip::imaging::io::read_npy;
use clip::operators::embodiments::{
    covering_detectors, FieldOfView, LensletArray, PerTimeBin, Projector,
    MEASURED_LENSLET_ANGLES_DEG,
};
use clip::operators::LinearOperator;

/// The shape and samples of a `.npy` file (through the library's reader).
fn read_npy_f64(path: &Path) -> anyhow::Result<(Vec<usize>, Vec<f64>)> {
    let a = read_npy(path)?;
    Ok((a.shape.dims().to_vec(), a.data))
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = args.next().unwrap_or_else(|| "/tmp/radon7".into());
    let dir = Path::new(&dir);
    let projector = match args.next().as_deref() {
        None | Some("footprint") => Projector::Footprint,
        Some("linear") => Projector::Linear,
        Some(other) => anyhow::bail!("projector {other:?}: expected footprint or linear"),
    };
    let (ishape, input) = read_npy_f64(&dir.join("input.npy"))?;
    let (oshape, reference) = read_npy_f64(&dir.join("output.npy"))?;
    let (s, ny, nx) = (ishape[0], ishape[1], ishape[2]);
    let det = covering_detectors(ny, nx);
    anyhow::ensure!(
        oshape == [s, det, 7],
        "unexpected peer output shape {oshape:?}"
    );
    // scikit-image's `radon(theta = 90 - Angle)` is clip's projection at `theta = 90 - Angle` (the
    // LIFT lenslets themselves are at `Angle - 90`: `theta_from_lenslet_angle`).
    let skimage_thetas: Vec<f64> = MEASURED_LENSLET_ANGLES_DEG
        .iter()
        .map(|a| 90.0 - a)
        .collect();
    let array = LensletArray::<f64>::with_projector(
        [ny, nx],
        &skimage_thetas,
        det,
        FieldOfView::Full,
        projector,
    )?;

    // Slice by slice, in the peer's [S, H, W] layout.
    let mut ours = vec![0.0; s * 7 * det];
    let mut scratch = vec![0.0; array.scratch_len()];
    let mut y = vec![0.0; 7 * det];
    let t = Instant::now();
    for (slice, out) in input.chunks(ny * nx).zip(ours.chunks_mut(7 * det)) {
        array.apply(&mut y, slice, &mut scratch);
        // ours[i, u, k] (peer layout [S, det, 7]) from y[k, u].
        for k in 0..7 {
            for u in 0..det {
                out[u * 7 + k] = y[k * det + u];
            }
        }
    }
    let per_slice = t.elapsed().as_secs_f64();

    // Batched on the (x, y, t) cube: time innermost.
    let mut cube = vec![0.0; input.len()];
    for i in 0..s {
        for p in 0..ny * nx {
            cube[p * s + i] = input[i * ny * nx + p];
        }
    }
    let tof = PerTimeBin::new(Arc::new(array.clone()), s)?;
    let mut meas = vec![0.0; tof.range().len()];
    let mut scratch = vec![0.0; tof.scratch_len()];
    tof.apply(&mut meas, &cube, &mut scratch); // warm-up
    let t = Instant::now();
    tof.apply(&mut meas, &cube, &mut scratch);
    let batched = t.elapsed().as_secs_f64();
    let batched_err = (0..s)
        .flat_map(|i| (0..7 * det).map(move |q| (i, q)))
        .map(|(i, q)| {
            let (k, u) = (q / det, q % det);
            (meas[q * s + i] - ours[(i * det + u) * 7 + k]).abs()
        })
        .fold(0.0, f64::max);

    let diff: f64 = ours
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    let norm: f64 = reference.iter().map(|b| b * b).sum::<f64>().sqrt();
    let mut mass_err: f64 = 0.0;
    for (i, slice) in input.chunks(ny * nx).enumerate() {
        let total: f64 = slice.iter().sum();
        for k in 0..7 {
            let m: f64 = (0..det).map(|u| ours[(i * det + u) * 7 + k]).sum();
            mass_err = mass_err.max((m - total).abs() / total.abs().max(1e-300));
        }
    }
    println!("slices {s}, image {ny}x{nx}, {det} bins x 7 angles, {projector:?} projector");
    println!(
        "relative L2 difference to skimage.radon: {:.4e}",
        diff / norm
    );
    println!("mass error (max over slices/angles): ours {mass_err:.2e}");
    println!("batched vs per-slice max abs difference: {batched_err:.2e}");
    println!(
        "time: per-slice loop {:.2} ms, batched cube {:.2} ms",
        per_slice * 1e3,
        batched * 1e3
    );
    Ok(())
}
