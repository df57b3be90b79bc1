//! [`caustic_psf`]: simulated diffuser PSFs (random caustics) at several depths.

use num_complex::Complex;

use crate::transforms::{Fft, FftNorm};
use crate::OperatorError;

/// Parameters of [`caustic_psf`].
#[derive(Debug, Clone, PartialEq)]
pub struct CausticParams {
    /// PSF size `[ky, kx]` (the FFT grid).
    pub size: [usize; 2],
    /// Peak-to-peak scale of the random phase screen, radians (larger: finer, brighter caustics).
    pub phase_strength: f64,
    /// Correlation length of the phase screen as a fraction of the pupil diameter.
    pub correlation: f64,
    /// Defocus of each depth plane: the quadratic phase `alpha rho^2` across the pupil (`rho = 1` at
    /// its edge), radians; one PSF per entry.
    pub defocus: Vec<f64>,
    /// Seed of the phase screen.
    pub seed: u64,
}

impl Default for CausticParams {
    fn default() -> Self {
        CausticParams {
            size: [64, 64],
            phase_strength: 60.0,
            correlation: 0.12,
            defocus: vec![0.0],
            seed: 7,
        }
    }
}

/// Simulated diffuser PSFs: `h_z = |F{ P(u) exp(i (phi(u) + alpha_z |u|^2)) }|^2`, normalised to unit
/// sum, with a circular pupil `P` of half the grid, a smooth random phase screen `phi` (white noise
/// low-passed by a Gaussian of the given correlation length, scaled to `phase_strength`) and a
/// defocus term per depth. A strong smooth phase focuses light into the bright curved lines of a
/// caustic, as a real diffuser does; defocus changes the pattern with depth.
///
/// Returns the row-major stack `[nz, ky, kx]` (centred, ready for [`super::Diffuser::new`]).
pub fn caustic_psf(params: &CausticParams) -> Result<Vec<f64>, OperatorError> {
    let [ky, kx] = params.size;
    if ky < 2 || kx < 2 {
        return Err(OperatorError::invalid(
            "psf size",
            format!("{:?}", params.size),
            "needs at least 2 x 2",
        ));
    }
    if params.defocus.is_empty() {
        return Err(OperatorError::invalid(
            "defocus",
            "[]",
            "needs at least one plane",
        ));
    }
    for (name, v) in [
        ("phase strength", params.phase_strength),
        ("correlation", params.correlation),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(OperatorError::invalid(
                name,
                v,
                "must be positive and finite",
            ));
        }
    }
    if let Some(a) = params.defocus.iter().find(|a| !a.is_finite()) {
        return Err(OperatorError::invalid("defocus", a, "must be finite"));
    }
    let n = ky * kx;
    let fft = Fft::<f64>::all_axes([ky, kx], FftNorm::Unnormalised)?;
    let mut scratch = vec![Complex::new(0.0, 0.0); fft.complex_scratch_len()];
    // Phase screen: white noise, low-passed in the Fourier domain.
    let mut rng = crate::random::Xoshiro256PlusPlus::seed_from_u64(params.seed);
    let mut screen: Vec<Complex<f64>> = (0..n)
        .map(|_| Complex::new(rng.uniform_in(-1.0, 1.0), 0.0))
        .collect();
    fft.transform_in_place(&mut screen, &mut scratch, false);
    let pupil_radius = 0.25 * ky.min(kx) as f64; // pupil diameter: half the grid
    let sigma_f = 1.0 / (2.0 * std::f64::consts::PI * params.correlation * 2.0 * pupil_radius);
    for (p, v) in screen.iter_mut().enumerate() {
        let (i, j) = (p / kx, p % kx);
        let fy = (if 2 * i > ky {
            i as f64 - ky as f64
        } else {
            i as f64
        }) / ky as f64;
        let fx = (if 2 * j > kx {
            j as f64 - kx as f64
        } else {
            j as f64
        }) / kx as f64;
        *v *= (-(fy * fy + fx * fx) / (2.0 * sigma_f * sigma_f)).exp();
    }
    fft.transform_in_place(&mut screen, &mut scratch, true);
    let phase: Vec<f64> = screen.iter().map(|v| v.re).collect();
    let (lo, hi) = phase
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = (hi - lo).max(f64::MIN_POSITIVE);
    let (cy, cx) = (ky as f64 / 2.0, kx as f64 / 2.0);
    let mut out = Vec::with_capacity(params.defocus.len() * n);
    let mut field = vec![Complex::new(0.0, 0.0); n];
    for &alpha in &params.defocus {
        for (p, f) in field.iter_mut().enumerate() {
            let (dy, dx) = ((p / kx) as f64 - cy, (p % kx) as f64 - cx);
            let rho2 = (dy * dy + dx * dx) / (pupil_radius * pupil_radius);
            *f = if rho2 <= 1.0 {
                let phi = params.phase_strength * (phase[p] - lo) / span + alpha * rho2;
                Complex::from_polar(1.0, phi)
            } else {
                Complex::new(0.0, 0.0)
            };
        }
        fft.transform_in_place(&mut field, &mut scratch, false);
        // Intensity, shifted so the zero-frequency (on-axis) point sits at the kernel centre.
        let mut psf = vec![0.0; n];
        for (p, f) in field.iter().enumerate() {
            let (i, j) = (p / kx, p % kx);
            let (si, sj) = ((i + ky / 2) % ky, (j + kx / 2) % kx);
            psf[si * kx + sj] = f.norm_sqr();
        }
        let total: f64 = psf.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(OperatorError::invalid("psf", total, "has no finite energy"));
        }
        out.extend(psf.iter().map(|v| v / total));
    }
    Ok(out)
}
