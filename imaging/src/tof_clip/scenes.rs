//! The built-in ToF-CLIP scenes ([`TofScene`]): texture-less boxes, patches and a letter between
//! 0.5 and 5 m, with a partial occluder, with an object hidden from the central view, and a
//! flash-LiDAR depth-of-field chart.

use nalgebra::{Point3, Vector3};

use super::TofClipCamera;
use crate::time_axis::TimeAxis;
use crate::tof::{FlashScene, Patch};
use crate::ImagingError;

/// A built-in scene, selectable by [`name`](Self::name).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TofScene {
    /// A box (front face at 0.9 m) and a letter "L" (1.1 m) before a wall (1.3 m): the default.
    Boxes,
    /// A box at 1.2 m behind a thin post at 0.6 m that hides the middle third of it from the
    /// central view, before a wall at 1.5 m.
    Occluder,
    /// A small box at 2.0 m fully hidden from the central view by a post at 0.5 m (the outer
    /// views see around it), before a wall at 2.4 m.
    Hidden,
    /// Five patches at 0.5, 1, 2, 3.5 and 5 m side by side: the depth-of-field chart of a flash
    /// LiDAR.
    Lidar,
}

clip_operators::named_variants!(TofScene, "ToF scene", {
    Boxes => "boxes", "a box (0.9 m) and a letter L (1.1 m) before a wall (1.3 m)",
    Occluder => "occluder", "a box at 1.2 m partly behind a post at 0.6 m",
    Hidden => "hidden", "a box at 2 m hidden from the central view by a post at 0.5 m",
    Lidar => "lidar", "patches at 0.5, 1, 2, 3.5 and 5 m (flash LiDAR depth of field)",
});

/// A scene with the time window that holds it.
#[derive(Debug, Clone)]
pub struct SceneSetup {
    /// Everything the camera sees.
    pub scene: FlashScene,
    /// The camera with its time axis moved to cover the scene (the same number of bins).
    pub camera: TofClipCamera,
    /// The object of interest alone (the occluded or hidden object), when the scene has one.
    pub target: Option<FlashScene>,
    /// The ranges `[near, far]` of the object of interest, metres.
    pub target_ranges: Option<[f64; 2]>,
    /// The depths of the scene's distinct objects, metres (for depth-of-field figures).
    pub object_depths: Vec<f64>,
}

/// A fronto-parallel rectangle centred at `(x, y, z)` with half-sizes `(hx, hy)`.
fn front_patch(
    x: f64,
    y: f64,
    z: f64,
    hx: f64,
    hy: f64,
    albedo: f64,
) -> Result<Patch, ImagingError> {
    Patch::new(
        Point3::new(x, y, z),
        Vector3::new(hx, 0.0, 0.0),
        Vector3::new(0.0, hy, 0.0),
        albedo,
    )
}

impl TofScene {
    /// The scene for `camera` (whose field of view it is laid out in: about 0.1 rad across for
    /// the prototype), and the camera with a time window over the scene's ranges.
    ///
    /// # Errors
    /// An invalid camera.
    pub fn build(self, camera: &TofClipCamera) -> Result<SceneSetup, ImagingError> {
        camera.validate()?;
        let wall = |z: f64, albedo: f64| front_patch(0.0, 0.0, z, 0.2 * z, 0.2 * z, albedo);
        let (scene, target, target_ranges, window, depths) = match self {
            TofScene::Boxes => {
                let mut scene = FlashScene::new(vec![
                    wall(1.3, 0.5)?,
                    // The letter L: a stem and a foot.
                    front_patch(0.025, -0.005, 1.1, 0.005, 0.025, 0.8)?,
                    front_patch(0.035, 0.015, 1.1, 0.015, 0.005, 0.8)?,
                ]);
                scene.add_box(
                    Point3::new(-0.02, 0.0, 0.95),
                    Vector3::new(0.018, 0.022, 0.05),
                    0.9,
                )?;
                (scene, None, None, [0.85, 1.4], vec![0.9, 1.1, 1.3])
            }
            TofScene::Occluder => {
                let mut target = FlashScene::default();
                target.add_box(
                    Point3::new(0.0, 0.0, 1.23),
                    Vector3::new(0.025, 0.025, 0.03),
                    0.9,
                )?;
                let mut patches = target.patches().to_vec();
                patches.push(front_patch(0.0, 0.0, 0.6, 0.004, 0.1, 0.6)?);
                patches.push(wall(1.5, 0.5)?);
                (
                    FlashScene::new(patches),
                    Some(target),
                    Some([1.19, 1.27]),
                    [0.55, 1.55],
                    vec![0.6, 1.2, 1.5],
                )
            }
            TofScene::Hidden => {
                let mut target = FlashScene::default();
                target.add_box(
                    Point3::new(0.0, 0.0, 2.01),
                    Vector3::new(0.008, 0.02, 0.01),
                    0.9,
                )?;
                let mut patches = target.patches().to_vec();
                patches.push(front_patch(0.0, 0.0, 0.5, 0.0025, 0.05, 0.6)?);
                patches.push(wall(2.4, 0.5)?);
                (
                    FlashScene::new(patches),
                    Some(target),
                    Some([1.98, 2.04]),
                    [0.45, 2.45],
                    vec![0.5, 2.0, 2.4],
                )
            }
            TofScene::Lidar => {
                let depths = [0.5, 1.0, 2.0, 3.5, 5.0];
                let patches = depths
                    .iter()
                    .enumerate()
                    .map(|(j, &z)| {
                        let angle = -0.04 + 0.02 * j as f64;
                        let half_height = 0.02 + 0.004 * j as f64;
                        front_patch(angle * z, 0.0, z, 0.007 * z, half_height * z, 0.8)
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                (
                    FlashScene::new(patches),
                    None,
                    None,
                    [0.45, 5.2],
                    depths.to_vec(),
                )
            }
        };
        let mut camera = camera.clone();
        camera.time = TimeAxis::covering(window[0], window[1], camera.time.bins)?;
        Ok(SceneSetup {
            scene,
            camera,
            target,
            target_ranges,
            object_depths: depths,
        })
    }
}
