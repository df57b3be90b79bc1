//! [`WaveletShrinkage`]: thresholding of the detail coefficients of an orthogonal wavelet
//! transform (VisuShrink and friends), optionally cycle-spun.

use clip_operators::transforms::Wavelet;
use clip_operators::{LinearOperator, RealScalar, Scalar, Shape};

use crate::error::{check_lengths, check_step, check_weight, real_parts};
use crate::{ApproximationBand, Denoiser, PriorError, PriorResult, Prox, ThresholdKind, WaveletL1};

/// Wavelet shrinkage `x -> W^T S_T(W x)`: the orthogonal periodized transform `W` of
/// `clip_operators::transforms` (PyWavelets' `wavedecn(mode='periodization')` coefficients), the
/// threshold `S_T` on every detail band, the approximation band kept.
///
/// With `cycle_spins = k > 1` the result is averaged over the `k^ndim` circular shifts
/// `0..k` along every axis (translation-invariant denoising, Coifman and Donoho 1995).
///
/// As a prior it is [`WaveletL1`] with the approximation band kept, `f(x) = lambda
/// ||detail(W x)||_1`, whose prox (for orthogonal `W`) is the soft shrinkage at `tau lambda`
/// (without cycle spinning, which is not a prox). As a
/// [`Denoiser`] it uses the VisuShrink threshold `T = sigma sqrt(2 ln N)` (Donoho and Johnstone
/// 1994; `N` the number of samples).
#[derive(Debug, Clone)]
pub struct WaveletShrinkage {
    l1: WaveletL1<f64>,
    shape: Shape,
    kind: ThresholdKind,
    cycle_spins: usize,
}

impl WaveletShrinkage {
    /// Shrinkage over `levels` levels of `wavelet` on arrays of `shape` (every axis divisible by
    /// `2^levels`), with prior weight `lambda` (used by [`Prox`]) and no cycle spinning.
    pub fn new(
        shape: impl Into<Shape>,
        wavelet: Wavelet,
        levels: usize,
        kind: ThresholdKind,
        lambda: f64,
    ) -> Result<Self, PriorError> {
        let shape = shape.into();
        let l1 = WaveletL1::new(
            shape.clone(),
            wavelet,
            levels,
            lambda,
            ApproximationBand::Kept,
        )?;
        Ok(WaveletShrinkage {
            l1,
            shape,
            kind,
            cycle_spins: 1,
        })
    }

    /// Averages over `k^ndim` circular shifts (`1 <= k <= 2^levels`; 1 = none). A circular
    /// shift by `2^levels` moves every band of the periodized transform by whole coefficients,
    /// so spins beyond `2^levels` repeat earlier shifts at `k^ndim` cost and are refused.
    pub fn with_cycle_spins(mut self, k: usize) -> Result<Self, PriorError> {
        if k == 0 {
            return Err(PriorError::invalid("cycle spins", 0, "must be at least 1"));
        }
        let levels = self.l1.transform().levels();
        let distinct = 1usize.checked_shl(levels as u32).unwrap_or(usize::MAX);
        if k > distinct {
            return Err(PriorError::invalid(
                "cycle spins",
                k,
                format!(
                    "{levels} levels have only {distinct} distinct shifts per axis (more repeat them at spins^{} cost); use at most {distinct}",
                    self.shape.ndim()
                ),
            ));
        }
        self.cycle_spins = k;
        Ok(self)
    }

    /// The VisuShrink threshold `sigma sqrt(2 ln N)` for this shape.
    pub fn visushrink_threshold(&self, sigma: f64) -> f64 {
        sigma * (2.0 * (self.shape.len() as f64).ln()).sqrt()
    }

    /// `out = W^T S_t(W x)` without cycle spinning.
    fn shrink_once(
        &self,
        out: &mut [f64],
        x: &[f64],
        t: f64,
        coeffs: &mut [f64],
        scratch: &mut [f64],
    ) {
        let transform = self.l1.transform();
        transform.apply(coeffs, x, scratch);
        self.l1.threshold(coeffs, t, self.kind);
        transform.apply_adjoint(out, coeffs, scratch);
    }

    /// `out = shrinkage of x` at threshold `t >= 0` (cycle-spun when configured).
    ///
    /// # Errors
    /// A negative or non-finite threshold, non-finite input, or mismatched lengths.
    pub fn shrink(&self, out: &mut [f64], x: &[f64], t: f64) -> PriorResult {
        check_lengths(
            "WaveletShrinkage::shrink",
            out.len(),
            x.len(),
            Some(self.shape.len()),
        )?;
        check_weight("threshold", t)?;
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(PriorError::invalid("input", v, "must be finite"));
        }
        let n = x.len();
        let mut coeffs = vec![0.0; n];
        let mut scratch = vec![0.0; self.l1.transform().scratch_len()];
        let k = self.cycle_spins;
        if k == 1 {
            self.shrink_once(out, x, t, &mut coeffs, &mut scratch);
            return Ok(());
        }
        let dims = self.shape.dims().to_vec();
        let nd = dims.len();
        let shifts = k.pow(nd as u32);
        let (mut shifted, mut result) = (vec![0.0; n], vec![0.0; n]);
        out.fill(0.0);
        for s in 0..shifts {
            let shift: Vec<usize> = (0..nd).map(|a| (s / k.pow(a as u32)) % k).collect();
            roll(&mut shifted, x, &dims, &shift, false);
            self.shrink_once(&mut result, &shifted, t, &mut coeffs, &mut scratch);
            roll(&mut coeffs, &result, &dims, &shift, true);
            for (o, &v) in out.iter_mut().zip(&coeffs) {
                *o += v / shifts as f64;
            }
        }
        Ok(())
    }
}

/// Circular shift of `x` (shape `dims`) by `shift` along every axis (`back` undoes it).
fn roll(out: &mut [f64], x: &[f64], dims: &[usize], shift: &[usize], back: bool) {
    let nd = dims.len();
    let mut idx = vec![0usize; nd];
    for &v in x {
        let mut dst = 0;
        for a in 0..nd {
            let s = if back {
                dims[a] - shift[a] % dims[a]
            } else {
                shift[a]
            };
            dst = dst * dims[a] + (idx[a] + s) % dims[a];
        }
        out[dst] = v;
        for a in (0..nd).rev() {
            idx[a] += 1;
            if idx[a] < dims[a] {
                break;
            }
            idx[a] = 0;
        }
    }
}

impl<T: Scalar> Prox<T> for WaveletShrinkage {
    /// The image's number of pixels.
    fn input_len(&self) -> Option<usize> {
        Some(self.shape.len())
    }
    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        self.l1.value(&real_parts_f64(x)?)
    }
    /// Soft shrinkage at `tau lambda` (the exact prox for orthogonal `W`). Real data only; an
    /// error for hard thresholding or cycle spinning, which are not proximal maps of this `f`.
    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        if self.kind != ThresholdKind::Soft || self.cycle_spins != 1 {
            return Err(PriorError::invalid(
                "shrinkage",
                format!("{:?}, {} cycle spins", self.kind, self.cycle_spins),
                "only soft shrinkage without cycle spinning is a prox",
            ));
        }
        let f = real_parts_f64(x)?;
        let mut u = vec![0.0; f.len()];
        self.shrink(&mut u, &f, tau.to_f64_lossy() * self.l1.lambda())?;
        for (o, v) in out.iter_mut().zip(u) {
            *o = T::from_real(T::Real::from_f64_lossy(v));
        }
        Ok(())
    }
}

impl Denoiser<f64> for WaveletShrinkage {
    /// VisuShrink: shrinkage at `sigma sqrt(2 ln N)`.
    fn denoise(&self, out: &mut [f64], x: &[f64], sigma: f64) -> PriorResult {
        check_step("sigma", sigma)?;
        self.shrink(out, x, self.visushrink_threshold(sigma))
    }
}

/// The real parts of `x` in f64 (the precision of the shrinkage).
fn real_parts_f64<T: Scalar>(x: &[T]) -> Result<Vec<f64>, PriorError> {
    Ok(real_parts(x)?
        .into_iter()
        .map(|v| v.to_f64_lossy())
        .collect())
}
