//! Image quality figures: PSNR, relative error and correlation.

use clip_operators::{RealScalar, Scalar};

/// Peak signal-to-noise ratio `10 log10(peak^2 / MSE)` in dB of `x` against `truth`, with the
/// given peak (data range; 1 for images in `[0, 1]`). Infinite for identical images.
///
/// ```
/// let truth = [0.0, 0.5, 1.0, 0.5];
/// let x = [0.1, 0.5, 0.9, 0.5];
/// let db = clip_common::metrics::psnr(&x, &truth, 1.0);
/// assert!((db - 10.0 * (1.0f64 / 0.005).log10()).abs() < 1e-12);
/// ```
pub fn psnr<T: Scalar>(x: &[T], truth: &[T], peak: f64) -> f64 {
    let n = x.len().max(1) as f64;
    let mse: f64 = x
        .iter()
        .zip(truth)
        .map(|(&a, &b)| (a - b).abs_sqr_f64())
        .sum::<f64>()
        / n;
    10.0 * (peak * peak / mse).log10()
}

/// `||x - truth|| / ||truth||` (the absolute error `||x||` when the truth is zero).
pub fn relative_error<T: Scalar>(x: &[T], truth: &[T]) -> f64 {
    let d: f64 = x
        .iter()
        .zip(truth)
        .map(|(&a, &b)| (a - b).abs_sqr_f64())
        .sum();
    let n: f64 = truth.iter().map(|&b| b.abs_sqr_f64()).sum();
    if n > 0.0 {
        (d / n).sqrt()
    } else {
        d.sqrt()
    }
}

/// Pearson's correlation of `x` and `y` (over their common length):
/// `sum (x - mean x)(y - mean y) / sqrt(sum (x - mean x)^2 sum (y - mean y)^2)`, in `[-1, 1]`;
/// 0 when either is constant. It ignores scale and offset, so it compares the shape of an image
/// with its truth's whatever their units.
///
/// ```
/// let x = [1.0, 2.0, 3.0, 4.0];
/// let y = [10.0, 20.0, 30.0, 40.0];
/// assert!((clip_common::metrics::correlation(&x, &y) - 1.0).abs() < 1e-12);
/// assert_eq!(clip_common::metrics::correlation(&x, &[5.0; 4]), 0.0);
/// ```
pub fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    if n == 0 {
        return 0.0;
    }
    let (mx, my) = (
        x[..n].iter().sum::<f64>() / n as f64,
        y[..n].iter().sum::<f64>() / n as f64,
    );
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x[..n].iter().zip(&y[..n]) {
        let (da, db) = (a - mx, b - my);
        sxy += da * db;
        sxx += da * da;
        syy += db * db;
    }
    if sxx > 0.0 && syy > 0.0 {
        sxy / (sxx * syy).sqrt()
    } else {
        0.0
    }
}

/// The entries of `x` where `mask` is true, in order (the region a metric is computed over, such
/// as the lenslets' field of view).
pub fn masked<T: Copy>(x: &[T], mask: &[bool]) -> Vec<T> {
    x.iter()
        .zip(mask)
        .filter(|(_, &m)| m)
        .map(|(&v, _)| v)
        .collect()
}

/// Converts a real vector between precisions.
pub fn cast<S: RealScalar, T: RealScalar>(x: &[S]) -> Vec<T> {
    x.iter()
        .map(|&v| T::from_f64_lossy(v.to_f64_lossy()))
        .collect()
}
