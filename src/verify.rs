//! The verification table of `clip verify`: every built-in operator at a representative size, in
//! each precision it supports, through [`try_check_operator`].

use std::sync::Arc;
use std::time::Instant;

use num_complex::Complex;
use operators::algebra::*;
use operators::testing::{random_vector, seeded_rng, try_check_operator, CheckOptions};
use operators::transforms::*;
use operators::{OperatorError, Scalar, SharedOperator};

/// One row of the table.
#[derive(Debug, Clone)]
pub struct VerifyRow {
    /// Operator name.
    pub name: String,
    /// Domain shape, as text.
    pub domain: String,
    /// Range shape, as text.
    pub range: String,
    /// Precision (`f32`, `f64`, `c32`, `c64`).
    pub precision: &'static str,
    /// Worst dot-test error.
    pub dot_error: f64,
    /// Tolerance it was held to.
    pub rtol: f64,
    /// Operator norm estimate.
    pub opnorm: f64,
    /// Median seconds of one forward plus one adjoint application.
    pub seconds_per_apply: f64,
    /// Failed criteria (empty when the operator passed).
    pub failures: Vec<String>,
}

impl VerifyRow {
    /// Whether every criterion held.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }
}

fn shared<T: Scalar, L: operators::LinearOperator<T> + 'static>(l: L) -> SharedOperator<T> {
    Arc::new(l)
}

/// The built-in operators over a real or complex scalar, at representative sizes (`small` shrinks
/// them for tests).
pub fn catalogue<T: Scalar + faer::traits::ComplexField>(
    small: bool,
) -> Result<Vec<SharedOperator<T>>, OperatorError> {
    let n = if small { 16 } else { 128 };
    let img = [n, n];
    let cube = if small { [8, 8, 16] } else { [32, 32, 64] };
    let mut rng = seeded_rng(42);
    let k15: Vec<T> = random_vector(if small { 25 } else { 225 }, &mut rng);
    let kside = if small { 5 } else { 15 };
    let k3: Vec<T> = random_vector(27, &mut rng);
    let conv = shared(Convolution::new(img, &k15, [kside, kside], ConvMode::Same)?);
    let grad = shared(Gradient::new(img, Boundary::Neumann)?);
    let wav = shared(WaveletTransform::<T>::new(img, Wavelet::Db4, 3)?);
    let dense_entries: Vec<T> = random_vector(64 * 96, &mut rng);
    let dense = shared(Dense::from_row_major(64, 96, &dense_entries)?);
    let diag: Vec<T> = random_vector(n * n, &mut rng);
    let views: Vec<SharedOperator<T>> = (0..7)
        .map(|k| {
            let h: Vec<T> = random_vector(9, &mut seeded_rng(100 + k));
            Convolution::new(img, &h, [3, 3], ConvMode::Same).map(shared)
        })
        .collect::<Result<_, _>>()?;
    Ok(vec![
        shared(Identity::new(img)),
        shared(Zero::new(img, [n])),
        shared(Diagonal::new(diag, img)?),
        shared(Mask::new((0..n * n).map(|i| i % 3 != 0).collect(), img)?),
        shared(Restriction::new(img, (0..n * n).step_by(5).collect())?),
        shared(Reshape::new(img, [n * n])?),
        dense.clone(),
        shared(FiniteDifference::new(cube, 2, Boundary::Valid)?),
        grad.clone(),
        shared(Gradient::new(cube, Boundary::Periodic)?),
        shared(Divergence::new(Gradient::new(img, Boundary::Neumann)?)),
        conv.clone(),
        shared(Convolution::new(cube, &k3, [3, 3, 3], ConvMode::Circular)?),
        wav.clone(),
        shared(WaveletTransform::<T>::new(cube, Wavelet::Haar, 3)?),
        shared(WaveletTransform::<T>::new(img, Wavelet::Sym4, 2)?),
        shared(Compose::new(grad.clone(), conv.clone())?),
        shared(Sum::new(vec![conv.clone(), wav.clone()])?),
        shared(Scaled::new(
            T::from_c64(Complex::new(0.5, 0.25)),
            wav.clone(),
        )),
        shared(Adjoint::new(conv.clone())),
        shared(BlockDiag::new(views.clone())?),
        shared(VStack::new(views.clone())?),
        shared(HStack::new(views)?),
        shared(Kronecker::new(dense, shared(Identity::new([4])))),
        shared(Crop::new(img, &[1, 2], [n / 2, n / 4])?),
    ]
    .into_iter()
    .chain(embodiment_catalogue::<T>(small)?)
    .collect())
}

/// The CLIP embodiments and time-of-flight operators at their published sizes (125 x 125 images,
/// 7 lenslets; the full 1016-bin cube is benchmarked, not verified, so cubes here are 32 x 32 x 64).
pub fn embodiment_catalogue<T: Scalar>(
    small: bool,
) -> Result<Vec<SharedOperator<T>>, OperatorError> {
    use operators::embodiments::*;
    use operators::RealScalar;
    let n = if small { 16 } else { 125 };
    let img = [n, n];
    let (cn, nt) = if small { (8, 16) } else { (32, 64) };
    let to_t = |v: &f64| T::from_real(T::Real::from_f64_lossy(*v));
    let defocus = vec![0.0, 6.0, 12.0];
    let psf_size = if small { 8 } else { 32 };
    let psfs: Vec<T> = caustic_psf(&CausticParams {
        size: [psf_size, psf_size],
        defocus,
        ..CausticParams::default()
    })?
    .iter()
    .map(to_t)
    .collect();
    let thetas = measured_thetas_deg();
    let lenslet_views: Vec<SharedOperator<T>> = thetas
        .iter()
        .map(|&t| LensletProjection::new(img, t, n, FieldOfView::InscribedCircle).map(shared))
        .collect::<Result<_, _>>()?;
    // ToF-CLIP geometry: 7 views over a 15 mm baseline, 30 mm field of view at 60 mm.
    let geometry = ViewGeometry::linear(
        7,
        0.015 / 6.0,
        0.025,
        0.03 * 0.025 / (0.06 * n as f64),
        0.06,
    )?;
    let code_views: Vec<SharedOperator<T>> =
        SinglePixel::views(img, 7, 7, CodeKind::ZeroOne, 2022)?
            .into_iter()
            .map(shared)
            .collect();
    let irf_long: Vec<T> = (0..60).map(|j| to_t(&(-(j as f64) / 9.0).exp())).collect();
    Ok(vec![
        lenslet_views[0].clone(),
        shared(LensletArray::measured(n)?),
        shared(LensletArray::new(
            img,
            &thetas,
            covering_detectors(n, n),
            FieldOfView::Full,
        )?),
        shared(SinglePixel::new(img, 7, CodeKind::ZeroOne, 1, 0)?),
        shared(SinglePixel::new(img, 49, CodeKind::PlusMinusOne, 1, 0)?),
        shared(HadamardPatterns::first(img, n * n / 20)?),
        shared(Diffuser::new(
            img,
            &psfs,
            [3, psf_size, psf_size],
            [n / 8, n / 8],
            [3 * n / 4, 3 * n / 4],
        )?),
        shared(CameraArray::with_random_codes(
            img,
            [3, 3],
            [n / 2, n / 2],
            16,
            CodeKind::ZeroOne,
            3,
        )?),
        shared(BilinearShear::new(img, [0.37, -2.61])?),
        shared(BilinearShear::new(img, [3.0 * n as f64, 0.5])?),
        shared(FourierShear::new(img, [0.37, -2.61])?),
        shared(light_field_model(lenslet_views.clone())?),
        shared(refocus_model(
            lenslet_views.clone(),
            &geometry,
            img,
            0.05,
            ShearKind::Bilinear,
        )?),
        shared(refocus_model(
            code_views,
            &geometry,
            img,
            0.08,
            ShearKind::Fourier,
        )?),
        shared(PerTimeBin::new(shared(LensletArray::measured(cn)?), nt)?),
        shared(PerTimeBin::new(
            shared(BilinearShear::new([cn, cn], [0.5, 1.25])?),
            nt,
        )?),
        shared(TimeGain::range_power([cn, cn, nt], 4e-12, 1e-11, 2.0)?),
        shared(TemporalResponse::gaussian([cn, cn, nt], 2.0)?),
        shared(TemporalResponse::new([cn, cn, nt], &irf_long, 5)?),
        shared(TimeGate::window([cn, cn, nt], nt / 4, 3 * nt / 4)?),
    ])
}

/// Complex-only operators (the FFTs).
pub fn complex_catalogue<R: operators::RealScalar>(
    small: bool,
) -> Result<Vec<SharedOperator<Complex<R>>>, OperatorError>
where
    Complex<R>: Scalar<Real = R>,
{
    let n = if small { 16 } else { 128 };
    let cube = if small { [8, 8, 16] } else { [32, 32, 64] };
    Ok(vec![
        shared(Fft::<R>::all_axes([n, n], FftNorm::Unitary)?),
        shared(Fft::<R>::all_axes([n, n], FftNorm::Unnormalised)?),
        shared(Fft::<R>::new(cube, &[2], FftNorm::Unitary)?),
        shared(Fft::<R>::all_axes(cube, FftNorm::Unitary)?),
    ])
}

fn median_apply_seconds<T: Scalar>(op: &dyn operators::LinearOperator<T>) -> f64 {
    let x: Vec<T> = random_vector(op.domain().len(), &mut seeded_rng(1));
    let y: Vec<T> = random_vector(op.range().len(), &mut seeded_rng(2));
    let mut out = vec![T::zero(); op.range().len()];
    let mut back = vec![T::zero(); op.domain().len()];
    let mut scratch = vec![T::zero(); op.scratch_len()];
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            op.apply(&mut out, &x, &mut scratch);
            op.apply_adjoint(&mut back, &y, &mut scratch);
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// Checks every operator of `ops` and measures its apply time.
pub fn verify_all<T: Scalar>(ops: &[SharedOperator<T>]) -> Vec<VerifyRow> {
    let options = CheckOptions {
        dense_limit: 1 << 14,
        ..CheckOptions::default()
    };
    ops.iter()
        .map(|op| {
            let (report, failures) = match try_check_operator(&**op, &options) {
                Ok(r) => (r, Vec::new()),
                Err(e) => (e.report, e.failures),
            };
            VerifyRow {
                name: report.name,
                domain: report.domain.to_string(),
                range: report.range.to_string(),
                precision: report.precision,
                dot_error: report.dot_error,
                rtol: report.rtol,
                opnorm: report.opnorm.norm,
                seconds_per_apply: median_apply_seconds(&**op),
                failures,
            }
        })
        .collect()
}

/// Every built-in operator in every precision it supports.
pub fn verify_builtin(small: bool) -> Result<Vec<VerifyRow>, OperatorError> {
    let mut rows = verify_all(&catalogue::<f32>(small)?);
    rows.extend(verify_all(&catalogue::<f64>(small)?));
    rows.extend(verify_all(&complex_catalogue::<f32>(small)?));
    rows.extend(verify_all(&complex_catalogue::<f64>(small)?));
    rows.extend(verify_all(&catalogue::<Complex<f32>>(small)?));
    rows.extend(verify_all(&catalogue::<Complex<f64>>(small)?));
    Ok(rows)
}

/// Formats the rows as an aligned text table.
pub fn format_table(rows: &[VerifyRow]) -> String {
    let mut s = format!(
        "{:<44} {:<14} {:<14} {:<4} {:>10} {:>8} {:>11} {:>12}  {}\n",
        "operator", "domain", "range", "prec", "dot err", "rtol", "||A||", "fwd+adj ms", "status"
    );
    for r in rows {
        let name: String = r.name.chars().take(44).collect();
        s.push_str(&format!(
            "{:<44} {:<14} {:<14} {:<4} {:>10.2e} {:>8.0e} {:>11.4e} {:>12.3}  {}\n",
            name,
            r.domain,
            r.range,
            r.precision,
            r.dot_error,
            r.rtol,
            r.opnorm,
            r.seconds_per_apply * 1e3,
            if r.passed() {
                "ok".to_string()
            } else {
                format!("FAIL: {}", r.failures.join("; "))
            }
        ));
    }
    s
}
