//! Cylindrical lenslets imaging onto a 1-D sensor: one lenslet ([`LensletProjection`]) and an array
//! of lenslets at distinct orientations ([`LensletArray`]), the CLIP/LIFT line-integral model.

use std::marker::PhantomData;

use super::simd_dispatch::KernelPath;
use super::splat_table::SplatTable;
use crate::operator::forward_kernels;
use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// Orientations `Angle_k` (degrees) of the 7 lenslets of the measured ToF-CLIP / LIFT camera in
/// `../shared/data`; clip's projection angle is `theta_k = Angle_k - 90`
/// ([`theta_from_lenslet_angle`], [`measured_thetas_deg`]).
pub const MEASURED_LENSLET_ANGLES_DEG: [f64; 7] = [45.9, 64.4, 77.5, 90.8, 111.8, 127.7, 138.0];

/// clip's projection angle `theta = Angle - 90` (degrees) of a lenslet whose LIFT calibration
/// orientation (`Calib_Res.Angle`) is `angle_deg`: the one mapping from a lenslet's `Angle` to
/// [`LensletArray`].
///
/// LIFT's model rotates each frame `X(i, j)` by `phi = 90 - Angle` degrees with MATLAB's
/// `imrotate` (counter-clockwise as displayed, rows down) and sums over the first index `i`, so
/// the sample of pixel `(i, j)` lands at `x cos(phi) - y sin(phi)` with `x` to the right and `y`
/// up: clip's `u = x cos(theta) + y sin(theta)` with `theta = -phi = Angle - 90`, on the same
/// array indices (clip's row `i` is MATLAB's first index). The opposite sign (`theta = 90 - Angle`)
/// gives LIFT's projection of the image flipped top to bottom.
pub fn theta_from_lenslet_angle(angle_deg: f64) -> f64 {
    angle_deg - 90.0
}

/// The projection angles `theta_k = Angle_k - 90` (degrees) of [`MEASURED_LENSLET_ANGLES_DEG`].
pub fn measured_thetas_deg() -> Vec<f64> {
    MEASURED_LENSLET_ANGLES_DEG
        .iter()
        .map(|&a| theta_from_lenslet_angle(a))
        .collect()
}

/// Which pixels a lenslet sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldOfView {
    /// Every pixel (corners may project outside the detector when it has fewer than
    /// `ceil(sqrt(ny^2 + nx^2))` bins).
    Full,
    /// Only pixels whose centre lies within `min(ny, nx) / 2` of the image centre (the inscribed
    /// circle, scikit-image `circle=True`), so every angle sees the same support.
    InscribedCircle,
}

impl FieldOfView {
    /// Whether the lenslets see pixel `(i, j)` of an `image = [ny, nx]`: every pixel for
    /// [`Full`](Self::Full); for [`InscribedCircle`](Self::InscribedCircle) those with
    /// `x^2 + y^2 <= (min(ny, nx) / 2)^2`, where `x = j - (nx - 1) / 2` and `y = (ny - 1) / 2 - i`
    /// are the pixel centre's offsets from the image centre. The one inscribed-circle test: the
    /// lenslet tables and every quality mask inside the field of view use it.
    pub fn contains(self, image: [usize; 2], i: usize, j: usize) -> bool {
        match self {
            FieldOfView::Full => true,
            FieldOfView::InscribedCircle => {
                let [ny, nx] = image;
                let y = (ny as f64 - 1.0) / 2.0 - i as f64;
                let x = j as f64 - (nx as f64 - 1.0) / 2.0;
                x * x + y * y <= (ny.min(nx) as f64 / 2.0).powi(2)
            }
        }
    }

    /// [`contains`](Self::contains) for every pixel, row-major.
    pub fn mask(self, image: [usize; 2]) -> Vec<bool> {
        let [ny, nx] = image;
        (0..ny * nx)
            .map(|p| self.contains(image, p / nx, p % nx))
            .collect()
    }
}

/// How a pixel's value is spread over a lenslet's detector bins (bins of width 1 centred on the
/// integers; `u` is where the pixel centre projects).
///
/// ```text
/// Linear     w(m) = max(0, 1 - |m - u|)                         (two bins)
/// Footprint  w(m) = int_{m - 1/2}^{m + 1/2} T_theta(s - u) ds    (up to three bins)
/// ```
///
/// `T_theta` is the projection of the unit pixel square along the lenslet: the unit-mass trapezoid
/// `box_{|cos theta|} * box_{|sin theta|}` (the distance-driven / footprint model of tomography
/// codes such as ASTRA), averaged over each bin. Both agree at `theta = 0` and `90` degrees. Against
/// exact line integrals of smooth images (Gaussian blobs integrated over each bin,
/// `operators/tests/lenslet_line_integrals.rs`) the linear splat is off by 0.3-1.0 % at most angles
/// and by 4.5-6.6 % near +-45 degrees, where a pixel's true footprint (width `sqrt 2`) is furthest
/// from the linear splat's unit triangle; the footprint is within 0.3-0.45 % at every angle. It
/// costs one more bin per pixel (measured in `BENCHMARKS.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Projector {
    /// Pixel-driven linear splatting onto the two nearest bins (the fastest).
    Linear,
    /// The pixel's exact footprint averaged over each bin (the most accurate; the default).
    #[default]
    Footprint,
}

crate::named_variants!(Projector, "projector", {
    Footprint => "footprint", "each pixel's footprint averaged over up to 3 bins (within 0.5 % of exact line integrals)",
    Linear => "linear", "linear splatting onto the 2 nearest bins (faster; up to 6.6 % off near 45 degrees)",
});

/// Number of detector bins that catch every pixel at every angle: `ceil(sqrt(ny^2 + nx^2))`
/// (scikit-image's padded width for `circle=False`: 177 for a 125 x 125 image).
pub fn covering_detectors(ny: usize, nx: usize) -> usize {
    ((ny * ny + nx * nx) as f64).sqrt().ceil() as usize
}

/// An array of `l` cylindrical lenslets at angles `theta_k` over one `ny x nx` image, each imaging
/// line integrals onto its own `n_det`-pixel segment of a 1-D sensor (a 7-angle parallel-beam Radon
/// transform for the measured camera).
///
/// Domain `[ny, nx]`, range `[l, n_det]`. With pixel centres `x_j = j - (nx-1)/2`,
/// `y_i = (ny-1)/2 - i` and `u_k(i, j) = x_j cos(theta_k) + y_i sin(theta_k) + (n_det-1)/2`,
/// every pixel spreads over the bins near `u_k(i, j)` with the weights `w_k` of the array's
/// [`Projector`] (the footprint by default, or the linear splat):
///
/// ```text
/// forward  y[k, u] = sum_{i,j} w_k(u - u_k(i, j)) x[i, j]
/// adjoint  x[i, j] = sum_k sum_u w_k(u - u_k(i, j)) y[k, u]     (back-projection)
/// ```
///
/// The adjoint is the exact transpose of this discretisation (not a rotation by `-theta`). Bins
/// outside `0..n_det` are dropped; the mass of a pixel whose bins all lie on the detector is
/// preserved: `sum_u y[k, u] = sum x` when `n_det >= covering_detectors(ny, nx) + 1` (a pixel's
/// footprint reaches `(1 + |cos| + |sin|) / 2` beyond its centre), `covering_detectors` for the
/// linear splat.
///
/// On `(x, y, t)` cubes ([`super::PerTimeBin`]) the batched kernels run the same weights along
/// the contiguous time axis, in L2-sized chunks of 64 bins.
#[derive(Debug, Clone)]
pub struct LensletArray<T: Scalar> {
    table: SplatTable<T::Real>,
    thetas_deg: Vec<f64>,
    projector: Projector,
    domain: Shape,
    range: Shape,
    _scalar: PhantomData<T>,
}

impl<T: Scalar> LensletArray<T> {
    /// Lenslets at `thetas_deg` (degrees, any finite value) over `image = [ny, nx]`, onto `n_det`
    /// bins each, with the default [`Projector::Footprint`].
    pub fn new(
        image: [usize; 2],
        thetas_deg: &[f64],
        n_det: usize,
        fov: FieldOfView,
    ) -> Result<Self, OperatorError> {
        Self::with_projector(image, thetas_deg, n_det, fov, Projector::default())
    }

    /// [`new`](Self::new) with the weights of `projector`.
    pub fn with_projector(
        image: [usize; 2],
        thetas_deg: &[f64],
        n_det: usize,
        fov: FieldOfView,
        projector: Projector,
    ) -> Result<Self, OperatorError> {
        Self::build(image, thetas_deg, n_det, fov, projector, None)
    }

    /// The refocused array: lenslet `k` integrates the image moved by `shifts[k] = [dy, dx]`
    /// pixels (`dy` rows down, `dx` columns right, as [`super::BilinearShear`]), behind its own
    /// field stop. Pixel `(i, j)` lands at
    ///
    /// ```text
    /// u_k(i, j) = (x_j + dx_k) cos(theta_k) + (y_i - dy_k) sin(theta_k) + (n_det - 1)/2
    /// ```
    ///
    /// with the [`Projector`]'s weights, and counts for lenslet `k` when `(x_j + dx_k, y_i - dy_k)`
    /// lies on the view's `ny x nx` image (within `nx / 2` and `ny / 2` of its centre) and in
    /// `fov`. This is the refocus model `A_k B_k(d)` of one reference image with the
    /// shear moved onto the detector: a translation moves a line integral along the detector
    /// by `delta . (cos theta, -sin theta)` in (column, row) pixels, and moves the pixel's footprint
    /// with it, so no interpolation blurs the image and no sub-aperture image is formed (one
    /// pass over the reference image per application instead of `l`). For integer shifts it
    /// equals `A_k B_k` exactly.
    ///
    /// # Errors
    /// As [`with_projector`](Self::with_projector), or shifts that are not one finite pair per
    /// lenslet.
    pub fn with_view_shifts(
        image: [usize; 2],
        thetas_deg: &[f64],
        n_det: usize,
        fov: FieldOfView,
        projector: Projector,
        shifts: &[[f64; 2]],
    ) -> Result<Self, OperatorError> {
        Self::build(image, thetas_deg, n_det, fov, projector, Some(shifts))
    }

    fn build(
        image: [usize; 2],
        thetas_deg: &[f64],
        n_det: usize,
        fov: FieldOfView,
        projector: Projector,
        shifts: Option<&[[f64; 2]]>,
    ) -> Result<Self, OperatorError> {
        let radians: Vec<f64> = thetas_deg.iter().map(|t| t.to_radians()).collect();
        let table = SplatTable::new(image[0], image[1], n_det, &radians, fov, projector, shifts)?;
        Ok(LensletArray {
            table,
            thetas_deg: thetas_deg.to_vec(),
            projector,
            domain: Shape::new(image),
            range: Shape::new([thetas_deg.len(), n_det]),
            _scalar: PhantomData,
        })
    }

    /// The measured 7-lenslet camera ([`measured_thetas_deg`]) over an `n x n` image onto `n` bins
    /// per lenslet with the inscribed-circle field of view (the published 125 x 125 geometry).
    pub fn measured(n: usize) -> Result<Self, OperatorError> {
        LensletArray::new(
            [n, n],
            &measured_thetas_deg(),
            n,
            FieldOfView::InscribedCircle,
        )
    }

    /// The projection angles, degrees.
    pub fn thetas_deg(&self) -> &[f64] {
        &self.thetas_deg
    }

    /// How pixels are spread over the bins.
    pub fn projector(&self) -> Projector {
        self.projector
    }
}

impl<T: Scalar> LinearOperator<T> for LensletArray<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn scratch_len(&self) -> usize {
        self.table.scratch_len(1)
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.table.forward(KernelPath::detect(), out, x, 1, scratch);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.table.adjoint(KernelPath::detect(), out, y, 1, scratch);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.table.scratch_len(batch)
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        self.table
            .forward(KernelPath::detect(), out, x, batch, scratch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        self.table
            .adjoint(KernelPath::detect(), out, y, batch, scratch);
    }
    fn name(&self) -> String {
        format!("LensletArray[{}]", self.thetas_deg.len())
    }
}

/// One cylindrical lenslet: line integrals of an `ny x nx` image at angle `theta` onto `n_det`
/// sensor pixels. Domain `[ny, nx]`, range `[n_det]`; the discretisation (the footprint
/// [`Projector`], exact transpose) is that of [`LensletArray`] with one angle:
///
/// ```text
/// forward  y[u] = sum_{i,j} w(u - u(i, j)) x[i, j],   adjoint  x[i, j] = sum_u w(u - u(i, j)) y[u]
/// ```
#[derive(Debug, Clone)]
pub struct LensletProjection<T: Scalar> {
    array: LensletArray<T>,
    range: Shape,
}

impl<T: Scalar> LensletProjection<T> {
    /// A lenslet at `theta_deg` over `image`, onto `n_det` bins.
    pub fn new(
        image: [usize; 2],
        theta_deg: f64,
        n_det: usize,
        fov: FieldOfView,
    ) -> Result<Self, OperatorError> {
        Self::with_projector(image, theta_deg, n_det, fov, Projector::default())
    }

    /// [`new`](Self::new) with the weights of `projector`.
    pub fn with_projector(
        image: [usize; 2],
        theta_deg: f64,
        n_det: usize,
        fov: FieldOfView,
        projector: Projector,
    ) -> Result<Self, OperatorError> {
        Ok(LensletProjection {
            array: LensletArray::with_projector(image, &[theta_deg], n_det, fov, projector)?,
            range: Shape::vector(n_det),
        })
    }

    /// The projection angle, degrees.
    pub fn theta_deg(&self) -> f64 {
        self.array.thetas_deg[0]
    }

    /// The image shape `[ny, nx]`.
    pub fn image(&self) -> [usize; 2] {
        self.array.table.image()
    }
}

impl<T: Scalar> LinearOperator<T> for LensletProjection<T> {
    fn domain(&self) -> &Shape {
        &self.array.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    // The array of one lenslet has range [1, n_det]: the same data, so its checks and kernels
    // apply unchanged.
    forward_kernels!(s => s.array);
    fn name(&self) -> String {
        format!("LensletProjection({}deg)", self.theta_deg())
    }
}
