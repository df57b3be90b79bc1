//! Simulated ToF-CLIP measurements from ray and pulse geometry: the snapshot
//! ([`simulate_snapshot`]) and, as ground truth, the views' transient images
//! ([`simulate_view_transients`]). Neither uses the reconstruction's operators.

use std::ops::Range;

use nalgebra::Point3;
use rayon::prelude::*;

use super::TofClipCamera;
use crate::cameras::PinholeCamera;
use crate::memory_budget::{bytes_of, checked_product, memory_shortfall};
use crate::tof::{trace_returns, FlashScene, FlashSource, PulseKernel};
use crate::tof::{Return, TransientParams};
use crate::ImagingError;

/// How finely a scene is rendered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rendering {
    /// Expected photons one image pixel collects from a unit-albedo patch facing the camera at
    /// 1 m (before a lenslet sums a line of pixels onto one slit pixel).
    pub photons_at_1m: f64,
    /// Sub-rays per pixel along each axis (the truth is finer than the reconstruction grid).
    pub supersample: usize,
}

impl Default for Rendering {
    /// 1000 photons at 1 m, 3 x 3 sub-rays per pixel.
    fn default() -> Self {
        Rendering {
            photons_at_1m: 1000.0,
            supersample: 3,
        }
    }
}

/// Every view's pinhole camera, left to right.
fn view_cameras(camera: &TofClipCamera) -> Result<Vec<PinholeCamera>, ImagingError> {
    (0..camera.views()).map(|k| camera.view_camera(k)).collect()
}

/// The [`TransientParams`] that check a camera and a rendering together.
fn transient_params(camera: &TofClipCamera, rendering: &Rendering) -> TransientParams {
    TransientParams {
        time: camera.time,
        pulse_sigma_s: camera.pulse_sigma_s,
        photons_at_1m: rendering.photons_at_1m,
        supersample: rendering.supersample,
    }
}

/// The clean snapshot of `scene`, in expected photons, `[views, n, bins]` (time innermost).
///
/// Every view is traced on its own: `supersample^2` sub-rays per pixel from the view's centre
/// through its (principal-point-shifted) pinhole, those inside the lenslet's circular field stop;
/// a sub-ray's return lands on slit pixel `round(x cos theta_k + y sin theta_k + (n - 1)/2)` (the
/// continuous line integral, sampled `supersample` times finer than the pixels) in the time bins
/// of its path, spread by the pulse.
///
/// The flash is diffused over the lenslet row: its power is split over source points at the
/// views' centres, each lighting what it sees (shadows are traced). A single point source at the
/// reference viewpoint would leave in shadow exactly what the central view cannot see, and a
/// hidden object could not be imaged at all. A return's time is its own path,
/// `(|P - L_j| + |P - C_k|) / c`: the views see an off-axis point up to `b_k sin(alpha) / c` apart
/// (1.3 ps for the prototype's outer views at the field's edge), which the refocus model ignores.
///
/// # Errors
/// An invalid camera, zero sub-rays, or a photon count that is negative or not finite.
pub fn simulate_snapshot(
    camera: &TofClipCamera,
    scene: &FlashScene,
    rendering: &Rendering,
) -> Result<Vec<f64>, ImagingError> {
    check_inputs(camera, rendering, None)?;
    let (n, bins) = (camera.n, camera.time.bins);
    let sources = camera.view_centres();
    let pinholes = view_cameras(camera)?;
    let pulse = PulseKernel::new(camera.pulse_sigma_s / camera.time.dt_s)?;
    let mut snapshot = vec![0.0; camera.snapshot_len()];
    snapshot
        .par_chunks_mut(n * bins)
        .zip(pinholes.par_iter())
        .enumerate()
        .for_each(|(k, (view, pinhole))| {
            let mut pulse = pulse.clone();
            trace_diffused_flash(
                pinhole,
                scene,
                &sources,
                rendering,
                |u, v| camera.in_field_stop(u, v),
                |ret: Return| {
                    let w = camera.slit_coordinate(k, ret.u, ret.v).round();
                    if w >= 0.0 && (w as usize) < n {
                        let line = &mut view[w as usize * bins..(w as usize + 1) * bins];
                        pulse.deposit(
                            line,
                            (ret.seconds - camera.time.t0_s) / camera.time.dt_s,
                            ret.photons,
                        );
                    }
                },
            );
        });
    Ok(snapshot)
}

/// The transient image that `pinhole` records of `scene` under the camera's diffused flash, over
/// the bins `bins` of the camera's time axis: `[n, n, bins.len()]`, time innermost, expected
/// photons.
fn render_transient(
    camera: &TofClipCamera,
    pinhole: &PinholeCamera,
    scene: &FlashScene,
    rendering: &Rendering,
    bins: &Range<usize>,
    mut pulse: PulseKernel,
) -> Vec<f64> {
    let nb = bins.len();
    let (w, h) = pinhole.size();
    let mut cube = vec![0.0; w * h * nb];
    let sources = camera.view_centres();
    let t0 = camera.time.t0_s + bins.start as f64 * camera.time.dt_s;
    trace_diffused_flash(
        pinhole,
        scene,
        &sources,
        rendering,
        |_, _| true,
        |ret| {
            let line = &mut cube[ret.pixel * nb..(ret.pixel + 1) * nb];
            pulse.deposit(line, (ret.seconds - t0) / camera.time.dt_s, ret.photons);
        },
    );
    cube
}

/// [`trace_returns`] of `pinhole` under the camera's diffused flash (light leaving the views'
/// centres `sources`), at the rendering's photons and sub-rays.
fn trace_diffused_flash(
    pinhole: &PinholeCamera,
    scene: &FlashScene,
    sources: &[Point3<f64>],
    rendering: &Rendering,
    keep: impl Fn(f64, f64) -> bool,
    sink: impl FnMut(Return),
) {
    trace_returns(
        pinhole,
        scene,
        FlashSource::Samples(sources),
        rendering.photons_at_1m,
        rendering.supersample,
        keep,
        sink,
    );
}

/// `Err` unless the camera, the rendering and (when given) `bins`, a non-empty range of the
/// camera's bins, can be simulated, and the memory fits: the snapshot without `bins`, else
/// `cubes` transient images over `bins`.
fn check_inputs(
    camera: &TofClipCamera,
    rendering: &Rendering,
    bins: Option<(&Range<usize>, u64)>,
) -> Result<(), ImagingError> {
    camera.validate()?;
    transient_params(camera, rendering).check()?;
    let n = camera.n as u64;
    let Some((bins, cubes)) = bins else {
        // The snapshot `[views, n, bins]` of f64.
        let views = camera.views() as u64;
        let need = bytes_of(checked_product(&[views, n, camera.time.bins as u64]), 8);
        return check_memory(camera, need);
    };
    if bins.is_empty() || bins.end > camera.time.bins {
        return Err(ImagingError::invalid(
            "bins",
            format!("{bins:?}"),
            format!("must be a non-empty range within 0..{}", camera.time.bins),
        ));
    }
    // `cubes` transient images `[n, n, bins]` of f64 held at once.
    let need = bytes_of(checked_product(&[cubes, n, n, bins.len() as u64]), 8);
    check_memory(camera, need)
}

/// `Err` naming the camera's sizes when `need` bytes cannot be allocated.
fn check_memory(camera: &TofClipCamera, need: Option<u64>) -> Result<(), ImagingError> {
    match memory_shortfall(need) {
        None => Ok(()),
        Some(why) => Err(ImagingError::invalid(
            "camera size",
            format!(
                "{} views x {} pixels x {} bins",
                camera.views(),
                camera.n,
                camera.time.bins
            ),
            why,
        )),
    }
}

/// The true light field over `bins`: every view's transient image `[views, n, n, bins.len()]`
/// (time innermost, expected photons) under the same flash and timing as
/// [`simulate_snapshot`], without the field stop (the recovered light field is compared inside
/// it).
///
/// # Errors
/// As [`simulate_snapshot`], or `bins` empty or beyond the time axis.
pub fn simulate_view_transients(
    camera: &TofClipCamera,
    scene: &FlashScene,
    rendering: &Rendering,
    bins: Range<usize>,
) -> Result<Vec<f64>, ImagingError> {
    // Every view's cube, then their concatenation: twice the light field.
    check_inputs(camera, rendering, Some((&bins, 2 * camera.views() as u64)))?;
    let views = view_cameras(camera)?;
    let pulse = PulseKernel::new(camera.pulse_sigma_s / camera.time.dt_s)?;
    let cubes: Vec<Vec<f64>> = views
        .par_iter()
        .map(|p| render_transient(camera, p, scene, rendering, &bins, pulse.clone()))
        .collect();
    Ok(cubes.concat())
}

/// The reference viewpoint's transient image over `bins` (`[n, n, bins.len()]`): what the
/// reconstruction recovers, under the same flash.
///
/// # Errors
/// As [`simulate_view_transients`].
pub fn simulate_reference_transient(
    camera: &TofClipCamera,
    scene: &FlashScene,
    rendering: &Rendering,
    bins: Range<usize>,
) -> Result<Vec<f64>, ImagingError> {
    check_inputs(camera, rendering, Some((&bins, 1)))?;
    Ok(render_transient(
        camera,
        &camera.reference_camera()?,
        scene,
        rendering,
        &bins,
        PulseKernel::new(camera.pulse_sigma_s / camera.time.dt_s)?,
    ))
}
