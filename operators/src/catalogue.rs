//! The catalogue of every built-in operator: one list, built at any image size, that `clip verify`,
//! the no-allocation test, the property tests and the size tests all iterate over.
//!
//! Adding an operator to clip is its file plus one entry here; a test reads the crate's sources and
//! fails when a type that implements [`LinearOperator`] has no entry.
//!
//! ```
//! use clip_operators::catalogue::{builtin, CatalogueSizes};
//! let entries = builtin::<f64>(&CatalogueSizes::small(), 1);
//! assert!(entries.iter().any(|e| e.kind == "CodedAperture"));
//! for e in &entries {
//!     assert!(e.operator.is_ok(), "{}: {:?}", e.label, e.operator.as_ref().err());
//! }
//! ```

use std::sync::Arc;

use faer::traits::ComplexField;
use num_complex::Complex;

use crate::algebra::{
    Adjoint, Compose, Crop, Dense, Diagonal, Identity, Kronecker, Mask, Reshape, Restriction,
    Scaled, Stack, Zero,
};
use crate::embodiments::{
    caustic_psf, covering_detectors, light_field_model, measured_thetas_deg, refocus_model,
    BilinearShear, CameraArray, CausticParams, CodeKind, CodedAperture, Diffuser, FieldOfView,
    FourierShear, HadamardPatterns, LensletArray, LensletProjection, PerTimeBin, ShearKind,
    SinglePixel, TemporalResponse, TimeGain, TimeGate, ViewGeometry,
};
use crate::random::Xoshiro256PlusPlus;
use crate::transforms::{
    Boundary, ConvMode, Convolution, Divergence, Fft, FftNorm, FiniteDifference, Gradient, RealFft,
    SymmetricWaveletTransform, Wavelet, WaveletTransform,
};
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, SharedOperator};

/// The sizes the catalogue is built at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CatalogueSizes {
    /// The image shape `[ny, nx]` of every image operator (any size, 1 x 1 included: operators
    /// that cannot take it say so with an error).
    pub image: [usize; 2],
    /// Time bins of the `(x, y, t)` cubes `[ny, nx, bins]`.
    pub bins: usize,
}

impl CatalogueSizes {
    /// 16 x 16 images, 16 bins: what the test suite checks.
    pub fn small() -> Self {
        CatalogueSizes {
            image: [16, 16],
            bins: 16,
        }
    }

    /// 128 x 128 images, 64 bins: representative sizes for `clip verify`.
    pub fn representative() -> Self {
        CatalogueSizes {
            image: [128, 128],
            bins: 64,
        }
    }

    fn cube(&self) -> [usize; 3] {
        [self.image[0], self.image[1], self.bins]
    }

    fn pixels(&self) -> usize {
        self.image[0] * self.image[1]
    }

    /// The larger image side.
    fn side(&self) -> usize {
        self.image[0].max(self.image[1])
    }
}

/// The family an entry belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// The lazy algebra (`clip_operators::algebra`).
    Algebra,
    /// The transforms (`clip_operators::transforms`).
    Transform,
    /// The CLIP cameras and time-of-flight operators (`clip_operators::embodiments`).
    Embodiment,
}

/// One configuration of one built-in operator.
#[derive(Debug, Clone)]
pub struct Entry<T: Scalar> {
    /// The type that implements [`LinearOperator`], derived from the operator's type (what the
    /// coverage test matches).
    pub kind: &'static str,
    /// What this configuration is (`"Gradient periodic cube"`, `"refocus_model lenslets"`).
    pub label: String,
    /// Its family.
    pub family: Family,
    /// The operator, or why these sizes are refused (a wavelet on an odd size, a window larger
    /// than a 1 x 1 image): a typed error, never a panic.
    pub operator: Result<SharedOperator<T>, OperatorError>,
}

fn shared<T: Scalar, L: LinearOperator<T> + 'static>(l: L) -> SharedOperator<T> {
    Arc::new(l)
}

/// The last path segment of `L`'s name without its generic arguments:
/// `clip_operators::algebra::stack::Stack<f64>` gives `Stack`. The kind of a catalogue entry
/// (here and in the priors' catalogue), as a source scan finds it in an `impl .. for Kind`.
pub fn kind_of<L: ?Sized>() -> &'static str {
    let full = std::any::type_name::<L>();
    let path = full.split('<').next().unwrap_or(full);
    path.rsplit("::").next().unwrap_or(path)
}

/// A list being built: `add` records a result under its label, its kind derived from its type.
struct Builder<T: Scalar> {
    entries: Vec<Entry<T>>,
}

impl<T: Scalar> Builder<T> {
    fn add<L: LinearOperator<T> + 'static>(
        &mut self,
        label: &str,
        family: Family,
        op: Result<L, OperatorError>,
    ) {
        self.entries.push(Entry {
            kind: kind_of::<L>(),
            label: label.to_string(),
            family,
            operator: op.map(shared),
        });
    }
}

/// A window of about half by a quarter of `image`, placed inside it.
fn window(image: [usize; 2]) -> ([usize; 2], [usize; 2]) {
    let size = [(image[0] / 2).max(1), (image[1] / 4).max(1)];
    let offset = [
        (image[0].saturating_sub(size[0])) / 2,
        (image[1].saturating_sub(size[1])) / 3,
    ];
    (offset, size)
}

/// Every built-in operator over a real or complex scalar, at `sizes`, with random parameters
/// (kernels, codes, diagonals) drawn from `seed`. The FFTs act on complex vectors only: see
/// [`builtin_complex`]; the real-input FFT on real vectors only: see [`builtin_real`].
pub fn builtin<T: Scalar + ComplexField>(sizes: &CatalogueSizes, seed: u64) -> Vec<Entry<T>> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut b = Builder {
        entries: Vec::new(),
    };
    algebra(&mut b, sizes, &mut rng);
    transforms(&mut b, sizes, &mut rng);
    embodiments(&mut b, sizes, seed);
    b.entries
}

fn algebra<T: Scalar + ComplexField>(
    b: &mut Builder<T>,
    sizes: &CatalogueSizes,
    rng: &mut Xoshiro256PlusPlus,
) {
    use Family::Algebra as A;
    let img = sizes.image;
    let n = sizes.pixels();
    b.add::<Identity>("Identity", A, Ok(Identity::new(img)));
    b.add::<Zero>("Zero", A, Ok(Zero::new(img, [img[0]])));
    b.add(
        "Diagonal",
        A,
        Diagonal::new(rng.uniform_vector::<T>(n), img),
    );
    b.add(
        "Mask",
        A,
        Mask::new((0..n).map(|i| i % 3 != 0).collect(), img),
    );
    b.add(
        "Restriction",
        A,
        Restriction::new(img, (0..n).step_by(5).collect()),
    );
    b.add("Reshape", A, Reshape::new(img, [n]));
    let dense = Dense::from_row_major(64, 96, &rng.uniform_vector::<T>(64 * 96));
    b.add("Dense 64 x 96", A, dense.clone());
    let conv: Result<SharedOperator<T>, OperatorError> =
        Convolution::new(img, &rng.uniform_vector::<T>(9), [3, 3], ConvMode::Same).map(shared);
    let grad: Result<SharedOperator<T>, OperatorError> =
        Gradient::new(img, Boundary::Neumann).map(shared);
    let views: Result<Vec<SharedOperator<T>>, OperatorError> = (0..7)
        .map(|_| {
            Convolution::new(img, &rng.uniform_vector::<T>(9), [3, 3], ConvMode::Same).map(shared)
        })
        .collect();
    let both = |a: &Result<SharedOperator<T>, OperatorError>,
                c: &Result<SharedOperator<T>, OperatorError>| {
        Ok::<_, OperatorError>((a.clone()?, c.clone()?))
    };
    b.add(
        "Compose(Gradient, Convolution)",
        A,
        both(&grad, &conv).and_then(|(g, c)| Compose::new(g, c)),
    );
    b.add(
        "Sum(Convolution, Identity)",
        A,
        conv.clone()
            .and_then(|c| Stack::sum(vec![c, shared(Identity::new(img))])),
    );
    b.add(
        "Scaled(0.5 + 0.25i, Convolution)",
        A,
        conv.clone()
            .map(|c| Scaled::new(T::from_c64(Complex::new(0.5, 0.25)), c)),
    );
    b.add("Adjoint(Convolution)", A, conv.clone().map(Adjoint::new));
    b.add(
        "BlockDiag of 7 convolutions",
        A,
        views.clone().and_then(Stack::block_diagonal),
    );
    b.add(
        "VStack of 7 convolutions",
        A,
        views.clone().and_then(Stack::vertical),
    );
    b.add(
        "HStack of 7 convolutions",
        A,
        views.and_then(Stack::horizontal),
    );
    b.add(
        "Kronecker(Dense, Identity 4)",
        A,
        dense.map(|d| Kronecker::new(shared(d), shared(Identity::new([4])))),
    );
    let (offset, size) = window(img);
    b.add("Crop", A, Crop::<T>::new(img, &offset, size));
}

fn transforms<T: Scalar + ComplexField>(
    b: &mut Builder<T>,
    sizes: &CatalogueSizes,
    rng: &mut Xoshiro256PlusPlus,
) {
    use Family::Transform as X;
    let (img, cube) = (sizes.image, sizes.cube());
    b.add(
        "FiniteDifference valid, time axis",
        X,
        FiniteDifference::new(cube, 2, Boundary::Valid),
    );
    b.add("Gradient Neumann", X, Gradient::new(img, Boundary::Neumann));
    b.add(
        "Gradient periodic cube",
        X,
        Gradient::new(cube, Boundary::Periodic),
    );
    b.add(
        "Divergence Neumann",
        X,
        Gradient::new(img, Boundary::Neumann).map(Divergence::new),
    );
    let side = if sizes.side() >= 64 { 15 } else { 5 };
    b.add(
        "Convolution same",
        X,
        Convolution::new(
            img,
            &rng.uniform_vector::<T>(side * side),
            [side, side],
            ConvMode::Same,
        ),
    );
    b.add(
        "Convolution circular cube",
        X,
        Convolution::new(
            cube,
            &rng.uniform_vector::<T>(27),
            [3, 3, 3],
            ConvMode::Circular,
        ),
    );
    b.add(
        "WaveletTransform db4, 3 levels",
        X,
        WaveletTransform::<T>::new(img, Wavelet::Db4, 3),
    );
    b.add(
        "WaveletTransform haar cube, 3 levels",
        X,
        WaveletTransform::<T>::new(cube, Wavelet::Haar, 3),
    );
    b.add(
        "WaveletTransform sym4, 2 levels",
        X,
        WaveletTransform::<T>::new(img, Wavelet::Sym4, 2),
    );
    // Symmetric extension takes any lengths: odd ones here, so the extension's folds are tested.
    let odd = [img[0] | 1, (img[1] + 2) | 1];
    b.add(
        "SymmetricWaveletTransform db4 odd sizes, 2 levels",
        X,
        SymmetricWaveletTransform::<T>::new(odd, Wavelet::Db4, 2),
    );
    b.add(
        "SymmetricWaveletTransform haar cube, 2 levels",
        X,
        SymmetricWaveletTransform::<T>::new(cube, Wavelet::Haar, 2),
    );
}

fn embodiments<T: Scalar>(b: &mut Builder<T>, sizes: &CatalogueSizes, seed: u64) {
    use Family::Embodiment as E;
    let (img, cube) = (sizes.image, sizes.cube());
    let (n, side) = (sizes.pixels(), sizes.side());
    let to_t = |v: &f64| T::from_real(T::Real::from_f64_lossy(*v));
    let thetas = measured_thetas_deg();
    let lenslets: Result<Vec<SharedOperator<T>>, OperatorError> = thetas
        .iter()
        .map(|&t| LensletProjection::new(img, t, side, FieldOfView::InscribedCircle).map(shared))
        .collect();
    b.add(
        "LensletProjection",
        E,
        LensletProjection::<T>::new(img, thetas[0], side, FieldOfView::InscribedCircle),
    );
    b.add(
        "LensletArray, 7 measured angles",
        E,
        LensletArray::<T>::new(img, &thetas, side, FieldOfView::InscribedCircle),
    );
    b.add(
        "LensletArray, covering detectors",
        E,
        LensletArray::<T>::new(
            img,
            &thetas,
            covering_detectors(img[0], img[1]),
            FieldOfView::Full,
        ),
    );
    b.add(
        "SinglePixel 0/1 codes",
        E,
        SinglePixel::<T>::new(img, 7, CodeKind::ZeroOne, seed, 0),
    );
    b.add(
        "SinglePixel +-1 codes",
        E,
        SinglePixel::<T>::new(img, 49, CodeKind::PlusMinusOne, seed, 0),
    );
    let mut bits = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5e);
    let codes: Vec<bool> = (0..5 * n).map(|_| bits.bernoulli(0.5)).collect();
    b.add(
        "SinglePixel explicit codes",
        E,
        SinglePixel::<T>::from_codes(img, &codes, CodeKind::ZeroOne),
    );
    b.add(
        "HadamardPatterns",
        E,
        HadamardPatterns::<T>::first(img, (n / 20).max(1)),
    );
    let psf_side = if side >= 64 { 32 } else { 8 };
    let sensor = [(3 * img[0] / 4).max(1), (3 * img[1] / 4).max(1)];
    let offset = [img[0] / 8, img[1] / 8];
    let psfs: Result<Vec<T>, OperatorError> = caustic_psf(&CausticParams {
        size: [psf_side, psf_side],
        defocus: vec![0.0, 6.0, 12.0],
        ..CausticParams::default()
    })
    .map(|p| p.iter().map(to_t).collect());
    b.add(
        "Diffuser, 3 planes",
        E,
        psfs.and_then(|p| Diffuser::new(img, &p, [3, psf_side, psf_side], offset, sensor)),
    );
    b.add(
        "CodedAperture, random mask",
        E,
        CodedAperture::<T>::random(img, [5, 5], seed, offset, sensor),
    );
    b.add(
        "CameraArray 3 x 3",
        E,
        CameraArray::<T>::with_random_codes(
            img,
            [3, 3],
            [(img[0] / 2).max(1), (img[1] / 2).max(1)],
            16,
            CodeKind::ZeroOne,
            seed,
        ),
    );
    b.add(
        "BilinearShear",
        E,
        BilinearShear::<T>::new(img, [0.37, -2.61]),
    );
    b.add(
        "BilinearShear beyond the image",
        E,
        BilinearShear::<T>::new(img, [3.0 * side as f64, 0.5]),
    );
    b.add(
        "FourierShear",
        E,
        FourierShear::<T>::new(img, [0.37, -2.61]),
    );
    // ToF-CLIP geometry: 7 views over a 15 mm baseline, 30 mm field of view at 60 mm.
    let geometry = ViewGeometry::linear(
        7,
        0.015 / 6.0,
        0.025,
        0.03 * 0.025 / (0.06 * side as f64),
        0.06,
    );
    b.add(
        "light_field_model of 7 lenslets",
        E,
        lenslets.clone().and_then(light_field_model),
    );
    b.add(
        "refocus_model of 7 lenslets, bilinear",
        E,
        lenslets
            .clone()
            .and_then(|v| refocus_model(v, &geometry.clone()?, img, 0.05, ShearKind::Bilinear)),
    );
    let code_views: Result<Vec<SharedOperator<T>>, OperatorError> =
        SinglePixel::views(img, 7, 7, CodeKind::ZeroOne, seed)
            .map(|v| v.into_iter().map(shared).collect());
    b.add(
        "refocus_model of 7 single-pixel views, Fourier",
        E,
        code_views.and_then(|v| refocus_model(v, &geometry?, img, 0.08, ShearKind::Fourier)),
    );
    b.add(
        "PerTimeBin(LensletArray)",
        E,
        LensletArray::<T>::new(img, &thetas, side, FieldOfView::InscribedCircle)
            .and_then(|a| PerTimeBin::new(shared(a), sizes.bins)),
    );
    b.add(
        "PerTimeBin(BilinearShear)",
        E,
        BilinearShear::<T>::new(img, [0.5, 1.25])
            .and_then(|s| PerTimeBin::new(shared(s), sizes.bins)),
    );
    b.add(
        "TimeGain r^2",
        E,
        TimeGain::<T>::range_power(cube, 4e-12, 1e-11, 2.0),
    );
    b.add(
        "TemporalResponse gaussian",
        E,
        TemporalResponse::<T>::gaussian(cube, 2.0),
    );
    let irf: Vec<T> = (0..60).map(|j| to_t(&(-(j as f64) / 9.0).exp())).collect();
    b.add(
        "TemporalResponse, 60-tap response",
        E,
        TemporalResponse::new(cube, &irf, 5),
    );
    b.add(
        "TimeGate",
        E,
        TimeGate::<T>::window(cube, sizes.bins / 4, (3 * sizes.bins / 4).max(1)),
    );
}

/// The complex-only operators (the FFTs) at `sizes`.
pub fn builtin_complex<R: RealScalar>(sizes: &CatalogueSizes) -> Vec<Entry<Complex<R>>>
where
    Complex<R>: Scalar<Real = R>,
{
    let (img, cube) = (sizes.image, sizes.cube());
    let mut b = Builder {
        entries: Vec::new(),
    };
    let t = Family::Transform;
    b.add("Fft unitary", t, Fft::<R>::all_axes(img, FftNorm::Unitary));
    b.add(
        "Fft unnormalised",
        t,
        Fft::<R>::all_axes(img, FftNorm::Unnormalised),
    );
    b.add(
        "Fft time axis",
        t,
        Fft::<R>::new(cube, &[2], FftNorm::Unitary),
    );
    b.add("Fft cube", t, Fft::<R>::all_axes(cube, FftNorm::Unitary));
    b.entries
}

/// The real-only operators (the real-input FFT, whose range is a half spectrum) at `sizes`.
pub fn builtin_real<R: RealScalar>(sizes: &CatalogueSizes) -> Vec<Entry<R>> {
    let (img, cube) = (sizes.image, sizes.cube());
    let mut b = Builder {
        entries: Vec::new(),
    };
    let t = Family::Transform;
    b.add(
        "RealFft unitary",
        t,
        RealFft::<R>::new(img, FftNorm::Unitary),
    );
    b.add(
        "RealFft cube unnormalised",
        t,
        RealFft::<R>::new(cube, FftNorm::Unnormalised),
    );
    b.entries
}
