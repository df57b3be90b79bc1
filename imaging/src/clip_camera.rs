//! [`ClipCamera`]: a CLIP camera as library code: its per-view measurement operators, the view
//! geometry that turns depth into shears, its refocus and layered models, its field of view and
//! the simulation of its measurements of a scene.

use std::sync::Arc;

use operators::algebra::HStack;
use operators::embodiments::{
    light_field_model, measured_thetas_deg, refocus_model, FieldOfView, LensletProjection,
    ShearKind, ViewGeometry,
};
use operators::{LinearOperator, RealScalar, SharedOperator};

use crate::noise::SensorNoise;
use crate::scene::LayeredScene;
use crate::ImagingError;

/// Views of the built-in lenslet camera.
const DEMO_VIEWS: usize = 7;
/// Spacing of its views along the row, metres (a 15 mm baseline over 7 views).
const DEMO_VIEW_SPACING_M: f64 = 2.5e-3;
/// Its focal length, metres.
const DEMO_FOCAL_LENGTH_M: f64 = 25e-3;
/// Its pixel pitch at 128 x 128, metres (scaled with the image size so the parallax in pixels
/// scales with it).
const DEMO_PITCH_AT_128_M: f64 = 20e-6;

/// A CLIP camera: one measurement operator per view over the reference image, and the view
/// geometry that maps depth to per-view shears.
#[derive(Debug, Clone)]
pub struct ClipCamera<T: RealScalar> {
    /// `A_k`, each over the `[rows, cols]` image.
    pub views: Vec<SharedOperator<T>>,
    /// Baselines, focal length, pixel pitch, focus distance.
    pub geometry: ViewGeometry,
    /// Reference image shape.
    pub image: [usize; 2],
    /// How the shears interpolate.
    pub shear: ShearKind,
    /// The pixels the views see.
    pub field_of_view: FieldOfView,
}

impl<T: RealScalar> ClipCamera<T> {
    /// The built-in 7-lenslet camera of `clip demo`: the 7 measured lenslet angles
    /// ([`measured_thetas_deg`]) over an `n x n` image onto `n` bins each, inscribed-circle field
    /// of view, a 15 mm row of views, f = 25 mm, 20 um pixels at n = 128 (the pitch scales with
    /// `128 / n`), focused at infinity, bilinear shears.
    ///
    /// # Errors
    /// `n = 0`.
    pub fn demo_lenslets(n: usize) -> Result<Self, ImagingError> {
        let views = measured_thetas_deg()
            .into_iter()
            .map(|t| -> Result<SharedOperator<T>, ImagingError> {
                Ok(Arc::new(LensletProjection::new(
                    [n, n],
                    t,
                    n,
                    FieldOfView::InscribedCircle,
                )?))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let geometry = ViewGeometry::linear(
            DEMO_VIEWS,
            DEMO_VIEW_SPACING_M,
            DEMO_FOCAL_LENGTH_M,
            DEMO_PITCH_AT_128_M * 128.0 / n as f64,
            f64::INFINITY,
        )?;
        Ok(ClipCamera {
            views,
            geometry,
            image: [n, n],
            shear: ShearKind::Bilinear,
            field_of_view: FieldOfView::InscribedCircle,
        })
    }

    /// The pixels inside the field of view, row-major (where quality figures are measured).
    pub fn field_of_view_mask(&self) -> Vec<bool> {
        self.field_of_view.mask(self.image)
    }

    /// The refocus model `F(d)` at `depth`.
    ///
    /// # Errors
    /// From [`refocus_model`].
    pub fn model(&self, depth: f64) -> Result<SharedOperator<T>, ImagingError> {
        Ok(Arc::new(refocus_model(
            self.views.clone(),
            &self.geometry,
            self.image,
            depth,
            self.shear,
        )?))
    }

    /// The layered model `f = sum_j F(d_j) h_j` over a `[layers, rows, cols]` stack: the scene as
    /// fronto-parallel layers at `depths` (an [`HStack`] of refocus models). Its all-in-focus
    /// image is the sum of the layers.
    ///
    /// # Errors
    /// No depths, or a depth the geometry refuses.
    pub fn layered_model(&self, depths: &[f64]) -> Result<SharedOperator<T>, ImagingError> {
        if depths.is_empty() {
            return Err(ImagingError::invalid(
                "depths",
                0,
                "the layered model needs at least one depth",
            ));
        }
        let parts = depths
            .iter()
            .map(|&d| self.model(d))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Arc::new(HStack::new(parts)?))
    }
}

impl ClipCamera<f64> {
    /// The measurements of `scene`: its light field under the camera's geometry (occlusion
    /// included) through the light-field model `f = blockdiag(A_1, .., A_l) P`, plus sensor noise
    /// drawn from `seed`.
    ///
    /// # Errors
    /// A scene whose shape is not the camera's image, or whose depths the geometry refuses.
    pub fn simulate(
        &self,
        scene: &LayeredScene,
        noise: &SensorNoise,
        seed: u64,
    ) -> Result<Vec<f64>, ImagingError> {
        if scene.shape() != self.image {
            return Err(ImagingError::invalid(
                "scene",
                format!("{:?}", scene.shape()),
                format!("the camera images {:?}", self.image),
            ));
        }
        let light_field = scene.light_field(&self.geometry)?;
        let model = light_field_model(self.views.clone())?;
        let mut f = model.apply_alloc(&light_field);
        noise.apply(&mut f, seed);
        Ok(f)
    }
}
