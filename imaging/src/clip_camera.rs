//! [`ClipCamera`]: a CLIP camera as library code: its per-view measurement operators, the view
//! geometry that turns depth into shears, its refocus and layered models, its field of view and
//! the simulation of its measurements of a scene.

use std::sync::Arc;

use clip_operators::algebra::Stack;
use clip_operators::embodiments::{
    light_field_model, measured_thetas_deg, refocus_model, FieldOfView, LensletProjection,
    Projector, ShearKind, ViewGeometry,
};
use clip_operators::{LinearOperator, RealScalar, SharedOperator};

use crate::noise::SensorNoise;
use crate::scene::LayeredScene;
use crate::ImagingError;

/// The length of the built-in camera's row of views, metres (7 views 2.5 mm apart).
const DEMO_BASELINE_M: f64 = 15e-3;
/// Its focal length, metres.
const DEMO_FOCAL_LENGTH_M: f64 = 25e-3;
/// Its pixel pitch at 128 x 128, metres (scaled with the image size so the parallax in pixels
/// scales with it).
const DEMO_PITCH_AT_128_M: f64 = 20e-6;

/// Which measured lenslet angle ([`measured_thetas_deg`], in their listed order) sits at each
/// position of the demo camera's row of views, left to right. In the listed order the angle falls
/// steadily along the row, so the pattern of projection shifts that a change of depth causes
/// (`b_k cos theta_k` per dioptre) is 99.1 % the pattern of a vertical translation of the image
/// (`sin theta_k`): refocusing then moves an object instead of blurring it, and depth is all but
/// unobservable. In this order no translation explains any of it
/// ([`ClipCamera::depth_translation_ambiguity`] is below 1e-4).
pub const DEMO_VIEW_ORDER: [usize; 7] = [5, 0, 3, 4, 2, 1, 6];

/// A CLIP camera: one measurement operator per view over the reference image, and the view
/// geometry that maps depth to per-view shears.
#[derive(Debug, Clone)]
pub struct ClipCamera<T: RealScalar> {
    /// `A_k`, each over the `[rows, cols]` image.
    pub views: Vec<SharedOperator<T>>,
    /// The line-integral angle `theta_k` of each view, degrees (its detector runs along
    /// `(cos theta_k, sin theta_k)`).
    pub thetas_deg: Vec<f64>,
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
    /// ([`measured_thetas_deg`]) over an `n x n` image onto `n` bins each, placed along the row in
    /// the order that keeps depth observable (see [`depth_translation_ambiguity`](Self::depth_translation_ambiguity)),
    /// inscribed-circle field of view, a 15 mm row of views, f = 25 mm, 20 um pixels at n = 128
    /// (the pitch scales with `128 / n`), focused at infinity, bilinear shears.
    ///
    /// # Errors
    /// `n = 0`.
    pub fn demo_lenslets(n: usize) -> Result<Self, ImagingError> {
        let measured = measured_thetas_deg();
        let thetas: Vec<f64> = DEMO_VIEW_ORDER.iter().map(|&i| measured[i]).collect();
        Self::lenslet_row(n, &thetas)
    }

    /// The demo camera's optics with the lenslet angles `thetas_deg` along its row of views, left
    /// to right (one view per angle, evenly spaced over the 15 mm baseline), discretised by the
    /// linear splat ([`Projector::Linear`]). The demo simulates its measurements with the same
    /// discretisation, so the footprint's accuracy against continuous line integrals buys nothing
    /// here, and its wider kernel blurs what the focus measure sees: at n = 64 the square's depth
    /// map falls from 100 % to 89 % of pixels within one sweep step.
    ///
    /// # Errors
    /// `n = 0` or no angles.
    pub fn lenslet_row(n: usize, thetas_deg: &[f64]) -> Result<Self, ImagingError> {
        let views = thetas_deg
            .iter()
            .map(|&t| -> Result<SharedOperator<T>, ImagingError> {
                Ok(Arc::new(LensletProjection::with_projector(
                    [n, n],
                    t,
                    n,
                    FieldOfView::InscribedCircle,
                    Projector::Linear,
                )?))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let geometry = ViewGeometry::linear(
            thetas_deg.len(),
            DEMO_BASELINE_M / (thetas_deg.len().max(2) - 1) as f64,
            DEMO_FOCAL_LENGTH_M,
            DEMO_PITCH_AT_128_M * 128.0 / n as f64,
            f64::INFINITY,
        )?;
        Ok(ClipCamera {
            views,
            thetas_deg: thetas_deg.to_vec(),
            geometry,
            image: [n, n],
            shear: ShearKind::Bilinear,
            field_of_view: FieldOfView::InscribedCircle,
        })
    }

    /// How much of the effect of depth on the measurements an image translation mimics, in
    /// `[0, 1]`. Refocusing by `1/d` dioptres moves view `k`'s image by `delta_k = -(f/p) b_k / d`,
    /// which moves its 1-D projection by `u_k = delta_k . n_k`, `n_k = (cos theta_k, sin theta_k)`
    /// its detector direction; translating the image by `v` moves it by `v . n_k`. This is the
    /// fraction of `||u||^2` that the best `v` explains (least squares over the views):
    ///
    /// ```text
    /// ambiguity = 1 - min_v ||u - N v||^2 / ||u||^2,    N = [n_1; ..; n_l]
    /// ```
    ///
    /// Near 1, a wrong refocus depth is explained by a moved sharp copy of each object, and
    /// refocusing cannot tell depths apart; near 0, a wrong depth can only be explained by
    /// ghosts, which the prior penalises. The measured angles in their listed order give 0.991;
    /// the demo camera's order 0.000. `0` when no view has a baseline.
    pub fn depth_translation_ambiguity(&self) -> f64 {
        // The normal equations of min_v ||u - N v||^2: (N^T N) v = N^T u; the part of ||u||^2
        // the fit explains is (N^T u) . v.
        let (mut normal, mut rhs, mut total) = ([[0.0f64; 2]; 2], [0.0f64; 2], 0.0);
        for (k, &t) in self.thetas_deg.iter().enumerate() {
            let (s, c) = t.to_radians().sin_cos();
            // The shear per dioptre, (rows, cols); rows point down, y up: only the sign of the
            // fitted v_y depends on it.
            let d = self.geometry.shear(k, 1.0).unwrap_or([0.0, 0.0]);
            let d0 = self.geometry.shear(k, f64::INFINITY).unwrap_or([0.0, 0.0]);
            let uk = (d[1] - d0[1]) * c - (d[0] - d0[0]) * s;
            let n = [c, s];
            total += uk * uk;
            for a in 0..2 {
                rhs[a] += n[a] * uk;
                for b in 0..2 {
                    normal[a][b] += n[a] * n[b];
                }
            }
        }
        let det = normal[0][0] * normal[1][1] - normal[0][1] * normal[1][0];
        if total == 0.0 || det.abs() <= f64::EPSILON * (normal[0][0] + normal[1][1]).powi(2) {
            return 0.0;
        }
        let v = [
            (normal[1][1] * rhs[0] - normal[0][1] * rhs[1]) / det,
            (normal[0][0] * rhs[1] - normal[1][0] * rhs[0]) / det,
        ];
        ((rhs[0] * v[0] + rhs[1] * v[1]) / total).clamp(0.0, 1.0)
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
    /// fronto-parallel layers at `depths` (a horizontal [`Stack`] of refocus models). Its all-in-focus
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
        Ok(Arc::new(Stack::horizontal(parts)?))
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
