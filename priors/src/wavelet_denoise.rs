//! [`WaveletDenoise`]: scikit-image's `denoise_wavelet` (BayesShrink or VisuShrink thresholds,
//! the noise level estimated from the finest diagonal band when not given), on the
//! symmetric-extension or the periodized wavelet transform.

use clip_operators::transforms::{
    dwt_max_level, SymmetricWaveletTransform, Wavelet, WaveletTransform,
};
use clip_operators::{LinearOperator, Shape};

use crate::wavelet_l1::shrink_coefficient;
use crate::{PriorError, ThresholdKind};

/// How the transform treats the array's edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaveletBoundary {
    /// Half-sample symmetric extension (PyWavelets' and scikit-image's default): any lengths, no
    /// wrap-around of one edge onto the other.
    Symmetric,
    /// Periodization: the orthogonal transform, every axis divisible by `2^levels`.
    Periodization,
}

clip_operators::named_variants!(WaveletBoundary, "wavelet boundary", {
    Symmetric => "symmetric", "half-sample symmetric extension",
    Periodization => "periodic", "periodization (orthogonal)",
});

/// How the thresholds are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThresholdMethod {
    /// Per detail band `b`, `T_b = sigma^2 / sqrt(max(mean(c_b^2) - sigma^2, eps))` (Chang, Yu and
    /// Vetterli 2000; scikit-image's default).
    BayesShrink,
    /// One threshold `T = sigma sqrt(2 ln N)` for every band (Donoho and Johnstone 1994).
    VisuShrink,
}

clip_operators::named_variants!(ThresholdMethod, "threshold method", {
    BayesShrink => "bayes", "BayesShrink: a threshold per detail band from its variance",
    VisuShrink => "visu", "VisuShrink: the universal threshold sigma sqrt(2 ln N)",
});

/// What [`WaveletDenoise::denoise`] used.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveletDenoiseInfo {
    /// The noise standard deviation: given, or estimated.
    pub sigma: f64,
    /// Whether `sigma` was estimated from the data.
    pub sigma_estimated: bool,
    /// Decomposition levels.
    pub levels: usize,
    /// The threshold of every detail band, coarsest level first.
    pub thresholds: Vec<f64>,
}

/// `1 / Phi^{-1}(3/4)`'s reciprocal: the median of `|z|` for `z ~ N(0, 1)` (scipy's
/// `norm.ppf(0.75)`), which turns a median absolute value into a standard deviation.
const MAD_TO_SIGMA: f64 = 0.674_489_750_196_081_7;

/// Wavelet denoising as scikit-image's `denoise_wavelet` on float data (which it does not clip):
/// transform, threshold every detail band (the
/// approximation band is kept), reconstruct.
///
/// - Levels: by default `max(L_max - 3, 1)` with `L_max = min_axes dwt_max_level(n, F)`
///   (scikit-image's choice: the coarsest bands keep enough samples for their statistics).
/// - Noise: `sigma` given, or `median(|c|) / 0.6745` over the non-zero coefficients of the finest
///   diagonal band `d..d` (Donoho's MAD estimate).
/// - Thresholds: [`ThresholdMethod`]; soft or hard ([`ThresholdKind`]).
#[derive(Debug, Clone)]
pub struct WaveletDenoise {
    levels: usize,
    method: ThresholdMethod,
    kind: ThresholdKind,
    transform: Transform,
    /// The detail bands as coefficient index lists, coarsest level first (the finest diagonal
    /// band `d..d` last).
    bands: Vec<Vec<usize>>,
}

impl WaveletDenoise {
    /// Denoising of arrays of `shape` with `wavelet`; `levels = None` picks scikit-image's default.
    ///
    /// # Errors
    /// An empty or 0-d shape (refused by the transform), `levels = Some(0)`, or (periodization) an axis not divisible by
    /// `2^levels`.
    pub fn new(
        shape: impl Into<Shape>,
        wavelet: Wavelet,
        levels: Option<usize>,
        boundary: WaveletBoundary,
        method: ThresholdMethod,
        kind: ThresholdKind,
    ) -> Result<Self, PriorError> {
        let shape = shape.into();
        let levels = match levels {
            Some(0) => {
                return Err(PriorError::invalid("levels", 0, "must be at least 1"));
            }
            Some(l) => {
                let max = Self::max_levels(&shape, wavelet);
                // The periodized transform has its own bound (every axis divisible by 2^l).
                if boundary == WaveletBoundary::Symmetric && l > max {
                    return Err(PriorError::invalid(
                        "levels",
                        l,
                        format!(
                            "must be at most {max} for shape {shape} and {wavelet} (PyWavelets' \
                             dwt_max_level: beyond it every band is boundary effects)"
                        ),
                    ));
                }
                l
            }
            None => Self::default_levels(&shape, wavelet),
        };
        let (transform, bands) = band_layout(&shape, wavelet, levels, boundary)?;
        Ok(WaveletDenoise {
            levels,
            method,
            kind,
            transform,
            bands,
        })
    }

    /// The most levels [`WaveletDenoise::new`] takes with the symmetric boundary:
    /// `max(min_axes dwt_max_level(n, F), 1)` (the periodized transform needs every axis
    /// divisible by `2^levels` instead).
    pub fn max_levels(shape: &Shape, wavelet: Wavelet) -> usize {
        shape
            .dims()
            .iter()
            .map(|&n| dwt_max_level(n, wavelet))
            .min()
            .unwrap_or(0)
            .max(1)
    }

    /// scikit-image's default levels: `max(min_axes dwt_max_level(n, F) - 3, 1)`.
    pub fn default_levels(shape: &Shape, wavelet: Wavelet) -> usize {
        let max = shape
            .dims()
            .iter()
            .map(|&n| dwt_max_level(n, wavelet))
            .min()
            .unwrap_or(0);
        max.saturating_sub(3).max(1)
    }

    /// The levels used.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// Denoises `x` into `out`, with the noise level `sigma` or (None) its estimate.
    ///
    /// # Errors
    /// Mismatched lengths, non-finite input, or a `sigma` that is not positive and finite.
    pub fn denoise(
        &self,
        out: &mut [f64],
        x: &[f64],
        sigma: Option<f64>,
    ) -> Result<WaveletDenoiseInfo, PriorError> {
        crate::error::check_lengths(
            "WaveletDenoise::denoise",
            out.len(),
            x.len(),
            Some(self.transform.len()),
        )?;
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(PriorError::invalid("input", v, "must be finite"));
        }
        if let Some(s) = sigma {
            if !(s.is_finite() && s > 0.0) {
                return Err(PriorError::invalid(
                    "sigma",
                    s,
                    "must be positive and finite",
                ));
            }
        }
        let mut c = self.transform.analyse(x);
        let finest = self.bands.last().map_or(&[][..], |b| &b[..]);
        let (sigma, estimated) = match sigma {
            Some(s) => (s, false),
            None => (mad_sigma(finest.iter().map(|&i| c[i])), true),
        };
        let var = sigma * sigma;
        let universal = sigma * (2.0 * (x.len() as f64).ln()).sqrt();
        let mut thresholds = Vec::with_capacity(self.bands.len());
        for band in &self.bands {
            let t = match self.method {
                ThresholdMethod::VisuShrink => universal,
                ThresholdMethod::BayesShrink => {
                    let dvar =
                        band.iter().map(|&i| c[i] * c[i]).sum::<f64>() / band.len().max(1) as f64;
                    var / (dvar - var).max(f64::EPSILON).sqrt()
                }
            };
            for &i in band {
                c[i] = shrink_coefficient(c[i], t, self.kind);
            }
            thresholds.push(t);
        }
        out.copy_from_slice(&self.transform.synthesise(&c)?);
        Ok(WaveletDenoiseInfo {
            sigma,
            sigma_estimated: estimated,
            levels: self.levels,
            thresholds,
        })
    }
}

/// The transform and its detail bands (coarsest level first).
type BandLayout = (Transform, Vec<Vec<usize>>);

/// The transform of `levels` levels of `wavelet` on `shape` with `boundary`, and its detail
/// bands as coefficient index lists, coarsest level first.
fn band_layout(
    shape: &Shape,
    wavelet: Wavelet,
    levels: usize,
    boundary: WaveletBoundary,
) -> Result<BandLayout, PriorError> {
    let bad =
        |e: clip_operators::OperatorError| PriorError::invalid("wavelet", levels, e.to_string());
    match boundary {
        WaveletBoundary::Symmetric => {
            let w = SymmetricWaveletTransform::<f64>::new(shape.clone(), wavelet, levels)
                .map_err(bad)?;
            let bands: Vec<Vec<usize>> = w
                .bands()
                .iter()
                .filter(|b| !b.is_approximation())
                .map(|b| (b.offset..b.offset + b.len()).collect())
                .collect();
            Ok((Transform::Symmetric(w), bands))
        }
        WaveletBoundary::Periodization => {
            let w = WaveletTransform::<f64>::new(shape.clone(), wavelet, levels).map_err(bad)?;
            let dims = shape.dims().to_vec();
            let nd = dims.len();
            let strides = shape.strides();
            let mut bands = Vec::new();
            for level in (1..=levels).rev() {
                for key in 1..(1usize << nd) {
                    // Along axis a: the detail half [n >> l, n >> (l - 1)) or the low half.
                    let ranges: Vec<(usize, usize)> = (0..nd)
                        .map(|a| {
                            let (lo, hi) = (dims[a] >> level, dims[a] >> (level - 1));
                            if key >> (nd - 1 - a) & 1 == 1 {
                                (lo, hi)
                            } else {
                                (0, lo)
                            }
                        })
                        .collect();
                    let mut idx = vec![0usize];
                    for (a, &(lo, hi)) in ranges.iter().enumerate() {
                        idx = idx
                            .iter()
                            .flat_map(|&base| {
                                let st = strides[a];
                                (lo..hi).map(move |i| base + i * st)
                            })
                            .collect();
                    }
                    bands.push(idx);
                }
            }
            Ok((Transform::Periodized(w), bands))
        }
    }
}

/// The transform behind a [`WaveletDenoise`].
#[derive(Debug, Clone)]
enum Transform {
    Symmetric(SymmetricWaveletTransform<f64>),
    Periodized(WaveletTransform<f64>),
}

impl Transform {
    /// Samples of the arrays it transforms.
    fn len(&self) -> usize {
        match self {
            Transform::Symmetric(w) => w.domain().len(),
            Transform::Periodized(w) => w.domain().len(),
        }
    }
    fn analyse(&self, x: &[f64]) -> Vec<f64> {
        match self {
            Transform::Symmetric(w) => w.apply_alloc(x),
            Transform::Periodized(w) => w.apply_alloc(x),
        }
    }
    fn synthesise(&self, c: &[f64]) -> Result<Vec<f64>, PriorError> {
        match self {
            Transform::Symmetric(w) => w
                .reconstruct(c)
                .map_err(|e| PriorError::invalid("coefficients", c.len(), e.to_string())),
            // Orthogonal: the adjoint is the inverse.
            Transform::Periodized(w) => Ok(w.apply_adjoint_alloc(c)),
        }
    }
}

/// `median(|c|) / 0.6745` over the non-zero `c` (NumPy's median: the mean of the two middle
/// values for an even count); 0 when all are zero.
fn mad_sigma(c: impl Iterator<Item = f64>) -> f64 {
    let mut a: Vec<f64> = c.filter(|&v| v != 0.0).map(f64::abs).collect();
    if a.is_empty() {
        return 0.0;
    }
    a.sort_by(f64::total_cmp);
    let m = a.len();
    let median = if m % 2 == 1 {
        a[m / 2]
    } else {
        0.5 * (a[m / 2 - 1] + a[m / 2])
    };
    median / MAD_TO_SIGMA
}
