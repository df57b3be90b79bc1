//! [`WaveletL1`]: the sparsity prior `lambda ||W x||_1` of an orthogonal wavelet transform, with
//! or without the approximation band.

use clip_operators::transforms::{Wavelet, WaveletTransform};
use clip_operators::{LinearOperator, RealScalar, Scalar, Shape};

use crate::error::check_weight;
use crate::{soft_threshold, PriorError, PriorResult, Prox};

/// Which coefficients the penalty counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ApproximationBand {
    /// Every coefficient, the coarsest approximation band included (PyLops' convention; what a
    /// strongly compressive forward model needs, or smooth components in its null space drift).
    Penalised,
    /// Only the detail bands (wavelet denoising, PyWavelets' shrinkage: the local means are
    /// kept).
    Kept,
}

/// How a coefficient above or below the threshold is shrunk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThresholdKind {
    /// `c max(0, 1 - T / |c|)` (PyWavelets `mode='soft'`; the prox of the L1 norm).
    Soft,
    /// `c [|c| > T]` (PyWavelets `mode='hard'`).
    Hard,
}

/// One coefficient through the threshold rule `kind` at `t`.
pub(crate) fn shrink_coefficient<T: Scalar>(c: T, t: T::Real, kind: ThresholdKind) -> T {
    match kind {
        ThresholdKind::Soft => soft_threshold(c, t),
        ThresholdKind::Hard => {
            if c.modulus() > t {
                c
            } else {
                T::zero()
            }
        }
    }
}

/// `f(x) = lambda sum_{i in P} |(W x)_i|` for the orthogonal periodized transform `W` of
/// `clip_operators::transforms` (PyWavelets' `wavedecn(mode='periodization')` coefficients), where `P`
/// is every coefficient or only the detail bands ([`ApproximationBand`]). Because `W` is
/// orthogonal the prox is exact:
///
/// ```text
/// prox_{tau f}(x) = W^T S_{tau lambda}(W x)        (S: soft threshold on the coefficients in P)
/// ```
#[derive(Debug, Clone)]
pub struct WaveletL1<T: Scalar> {
    transform: WaveletTransform<T>,
    lambda: f64,
    band: ApproximationBand,
    /// Approximation block size along each axis.
    approx: Vec<usize>,
}

impl<T: Scalar> WaveletL1<T> {
    /// `lambda ||W x||_1` over `levels` levels of `wavelet` on arrays of `shape` (every axis
    /// divisible by `2^levels`).
    ///
    /// # Errors
    /// A negative or non-finite `lambda`, or a shape the transform refuses.
    pub fn new(
        shape: impl Into<Shape>,
        wavelet: Wavelet,
        levels: usize,
        lambda: f64,
        band: ApproximationBand,
    ) -> Result<Self, PriorError> {
        check_weight("lambda", lambda)?;
        let shape = shape.into();
        let transform = WaveletTransform::new(shape.clone(), wavelet, levels)
            .map_err(|e| PriorError::invalid("wavelet", &shape, e.to_string()))?;
        let approx = shape.dims().iter().map(|&d| d >> levels).collect();
        Ok(WaveletL1 {
            transform,
            lambda,
            band,
            approx,
        })
    }

    /// The transform `W`.
    pub fn transform(&self) -> &WaveletTransform<T> {
        &self.transform
    }

    /// The weight `lambda`.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Whether coefficient `i` (flat index) is penalised.
    fn penalised(&self, mut i: usize) -> bool {
        if self.band == ApproximationBand::Penalised {
            return true;
        }
        let dims = self.transform.domain().dims();
        for a in (0..dims.len()).rev() {
            if i % dims[a] >= self.approx[a] {
                return true;
            }
            i /= dims[a];
        }
        false
    }

    /// Shrinks the penalised coefficients of `coeffs` at threshold `t`.
    pub(crate) fn threshold(&self, coeffs: &mut [T], t: T::Real, kind: ThresholdKind) {
        for (i, c) in coeffs.iter_mut().enumerate() {
            if self.penalised(i) {
                *c = shrink_coefficient(*c, t, kind);
            }
        }
    }
}

impl<T: Scalar> Prox<T> for WaveletL1<T> {
    /// The length of the transform's domain.
    fn input_len(&self) -> Option<usize> {
        Some(self.transform.domain().len())
    }

    fn value_unchecked(&self, x: &[T]) -> PriorResult<f64> {
        let c = self.transform.apply_alloc(x);
        let l1: f64 = c
            .iter()
            .enumerate()
            .filter(|(i, _)| self.penalised(*i))
            .map(|(_, v)| v.modulus().to_f64_lossy())
            .sum();
        Ok(self.lambda * l1)
    }

    fn prox_unchecked(&self, out: &mut [T], x: &[T], tau: T::Real) -> PriorResult {
        let t = tau.to_f64_lossy();
        let mut c = self.transform.apply_alloc(x);
        self.threshold(
            &mut c,
            T::Real::from_f64_lossy(t * self.lambda),
            ThresholdKind::Soft,
        );
        let mut scratch = vec![T::zero(); self.transform.scratch_len()];
        self.transform.apply_adjoint(out, &c, &mut scratch);
        Ok(())
    }
}
