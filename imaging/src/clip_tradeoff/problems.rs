//! The fixed problems of the CLIP trade-off: the 7-lenslet refocused image, a single-pixel
//! camera, and a ToF-CLIP snapshot.

use std::sync::Arc;

use clip_operators::embodiments::{CodeKind, SinglePixel};
use clip_operators::random::SplitMix64;
use clip_operators::{LinearOperator, SharedOperator};

use crate::clip_camera::ClipCamera;
use crate::noise::SensorNoise;
use crate::scene::LayeredScene;
use crate::tof_clip::{
    simulate_reference_transient, simulate_snapshot, Rendering, TofClipCamera, TofScene,
};
use crate::ImagingError;

/// A fixed inverse problem of the sweep.
pub(crate) struct Problem {
    pub(crate) name: &'static str,
    pub(crate) op64: SharedOperator<f64>,
    pub(crate) op32: SharedOperator<f32>,
    pub(crate) f: Vec<f64>,
    pub(crate) truth: Vec<f64>,
    pub(crate) image: [usize; 2],
    pub(crate) region: Vec<bool>,
    pub(crate) tv_weight: f64,
    pub(crate) wavelet_weight: f64,
}

pub(crate) fn refocus_problem(n: usize) -> Result<Problem, ImagingError> {
    let depth = 0.8;
    let scene = LayeredScene::two_depths(n)?.flattened(depth)?;
    let camera = ClipCamera::<f64>::demo_lenslets(n)?;
    let f = camera.simulate(&scene, &SensorNoise::new(50.0, 5.0)?, 11)?;
    let op64 = camera.model(depth)?;
    let cam32 = ClipCamera::<f32>::demo_lenslets(n)?;
    Ok(Problem {
        name: "clip-refocus",
        op64,
        op32: cam32.model(depth)?,
        f,
        truth: scene.reference_image(),
        image: [n, n],
        region: camera.field_of_view_mask(),
        tv_weight: 0.5,
        wavelet_weight: 1.0,
    })
}

pub(crate) fn single_pixel_problem(n: usize) -> Result<Problem, ImagingError> {
    let truth = LayeredScene::two_depths(n)?.reference_image();
    let m = n * n / 4;
    let op64: SharedOperator<f64> = Arc::new(SinglePixel::<f64>::new(
        [n, n],
        m,
        CodeKind::PlusMinusOne,
        2026,
        0,
    )?);
    let op32: SharedOperator<f32> = Arc::new(SinglePixel::<f32>::new(
        [n, n],
        m,
        CodeKind::PlusMinusOne,
        2026,
        0,
    )?);
    let mut f = op64.apply_alloc(&truth);
    let rms = (f.iter().map(|v| v * v).sum::<f64>() / m as f64).sqrt();
    let mut rng = SplitMix64::new(3);
    for v in f.iter_mut() {
        *v += 0.01 * rms * rng.normal();
    }
    Ok(Problem {
        name: "single-pixel",
        op64,
        op32,
        f,
        truth,
        image: [n, n],
        region: vec![true; n * n],
        tv_weight: 1.0,
        wavelet_weight: 50.0,
    })
}
/// The ToF-CLIP problem: a noisy snapshot of the boxes scene and the truth of the reference
/// view over the whole time axis.
pub(crate) struct TofProblem {
    pub(crate) camera: TofClipCamera,
    pub(crate) snapshot: Vec<f64>,
    pub(crate) truth: Vec<f64>,
}

pub(crate) fn tof_problem(n: usize, bins: usize) -> Result<TofProblem, ImagingError> {
    let mut camera = TofClipCamera::prototype(n)?;
    camera.time.bins = bins;
    let setup = TofScene::Boxes.build(&camera)?;
    let rendering = Rendering::default();
    let mut snapshot = simulate_snapshot(&setup.camera, &setup.scene, &rendering)?;
    SensorNoise::new(1.0, 0.5)?.apply(&mut snapshot, 13);
    let truth = simulate_reference_transient(&setup.camera, &setup.scene, &rendering, 0..bins)?;
    Ok(TofProblem {
        camera: setup.camera,
        snapshot,
        truth,
    })
}
