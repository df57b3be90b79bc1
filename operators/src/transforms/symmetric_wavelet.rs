//! [`SymmetricWaveletTransform`]: the multi-level wavelet analysis with half-sample symmetric
//! boundary extension (PyWavelets' default `mode='symmetric'`), its exact adjoint, and
//! PyWavelets' reconstruction as a left inverse.

use super::Wavelet;
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// One band of the coefficient vector of a [`SymmetricWaveletTransform`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WaveletBand {
    /// Decomposition level: 1 is the finest; the approximation band carries the coarsest level.
    pub level: usize,
    /// Per axis, whether the band is the detail (high-pass) half along it; all `false` is the
    /// approximation band. PyWavelets' key: `d` where `true`, `a` where `false`, axis 0 first.
    pub detail: Vec<bool>,
    /// Start of the band in the coefficient vector.
    pub offset: usize,
    /// Its shape (row-major within the band).
    pub shape: Vec<usize>,
}

impl WaveletBand {
    /// Number of coefficients.
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }
    /// Whether the band has no coefficients.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Whether this is the approximation band.
    pub fn is_approximation(&self) -> bool {
        self.detail.iter().all(|&d| !d)
    }
}

/// Wavelet analysis with symmetric extension, `W: R^N -> R^M` (`M >= N`), over every axis.
///
/// One level along an axis of length `n` gives `m = floor((n + F - 1) / 2)` approximation and
/// `m` detail coefficients (`F` taps):
///
/// ```text
/// a_o = sum_j lo_j x~_{2o + 1 - j},   d_o = sum_j hi_j x~_{2o + 1 - j},   o < m,
/// x~_i = x_{r(i)},  r(i) = i mod 2n if that is < n, else 2n - 1 - (i mod 2n)
/// ```
///
/// (`x~` the half-sample symmetric extension `.. x_1 x_0 | x_0 .. x_{n-1} | x_{n-1} x_{n-2} ..`;
/// `lo`, `hi` PyWavelets' `dec_lo`, `dec_hi`). Separable over the axes, repeated on the
/// approximation for `levels` levels: the coefficients of `pywt.wavedecn(x, wavelet,
/// mode='symmetric', level=levels)`, stored band after band: the approximation, then the
/// details of the coarsest level, ..., then those of level 1 (within a level in PyWavelets' key
/// order, `a..ad`, ..., `d..d`); [`bands`](Self::bands) lists them.
///
/// `W` is a frame, not orthogonal: its adjoint `W^T` (exact, the extension folded back) is not
/// its inverse. [`reconstruct`](Self::reconstruct) is PyWavelets' `waverecn` cropped to the input
/// shape, `y_i = sum_o a_o lo_{2o + 1 - i} + d_o hi_{2o + 1 - i}` per axis and level, a left
/// inverse: `reconstruct(W x) = x`. Unlike periodization, no axis length needs to be divisible by
/// anything, and the image edges are not wrapped onto each other.
#[derive(Debug, Clone)]
pub struct SymmetricWaveletTransform<T: Scalar> {
    shape: Shape,
    range: Shape,
    wavelet: Wavelet,
    levels: usize,
    lo: Vec<T::Real>,
    hi: Vec<T::Real>,
    /// Shape of the approximation after `l` levels (`[0]` the input shape).
    approx_shapes: Vec<Vec<usize>>,
    bands: Vec<WaveletBand>,
}

/// `floor((n + F - 1) / 2)`: coefficients per half after one level along an axis of length `n`.
fn half_len(n: usize, taps: usize) -> usize {
    (n + taps - 1) / 2
}

/// PyWavelets' `dwt_max_level`: the most levels before the coarsest band is shorter than the
/// filter, `floor(log2(n / (F - 1)))` (0 when `n < F - 1`).
pub fn dwt_max_level(n: usize, wavelet: Wavelet) -> usize {
    let f = wavelet.analysis_low().len();
    if n < f - 1 {
        return 0;
    }
    // The largest L with (F - 1) 2^L <= n, in integers.
    let mut levels = 0;
    while levels < 63 && ((f - 1) << (levels + 1)) <= n {
        levels += 1;
    }
    levels
}

/// Index of the symmetric extension of a line of length `n` at `i`.
fn reflect(i: isize, n: usize) -> usize {
    let p = 2 * n as isize;
    let m = i.rem_euclid(p) as usize;
    if m < n {
        m
    } else {
        2 * n - 1 - m
    }
}

/// Applies `line(out_line, in_line)` along `axis` of the row-major array `src` (dims `dims`),
/// writing `dst` (same dims except `out_len` along `axis`).
fn along_axis<T: Scalar>(
    dst: &mut [T],
    src: &[T],
    dims: &[usize],
    axis: usize,
    out_len: usize,
    mut line: impl FnMut(&mut [T], &[T]),
) {
    let n = dims[axis];
    let inner: usize = dims[axis + 1..].iter().product();
    let outer: usize = dims[..axis].iter().product();
    let (mut xin, mut xout) = (vec![T::zero(); n], vec![T::zero(); out_len]);
    for o in 0..outer {
        for i in 0..inner {
            let sbase = o * n * inner + i;
            for (k, v) in xin.iter_mut().enumerate() {
                *v = src[sbase + k * inner];
            }
            line(&mut xout, &xin);
            let dbase = o * out_len * inner + i;
            for (k, v) in xout.iter().enumerate() {
                dst[dbase + k * inner] = *v;
            }
        }
    }
}

impl<T: Scalar> SymmetricWaveletTransform<T> {
    /// `levels` levels of `wavelet` with symmetric extension on arrays of `shape` (any rank, any
    /// lengths).
    ///
    /// # Errors
    /// An empty shape, or `levels = 0`.
    pub fn new(
        shape: impl Into<Shape>,
        wavelet: Wavelet,
        levels: usize,
    ) -> Result<Self, OperatorError> {
        let shape = shape.into();
        if shape.ndim() == 0 || shape.is_empty() {
            return Err(OperatorError::invalid(
                "shape",
                &shape,
                "needs at least one non-empty axis",
            ));
        }
        if levels == 0 || levels > 64 {
            return Err(OperatorError::invalid("levels", levels, "must be 1 to 64"));
        }
        let lo64 = wavelet.analysis_low();
        let f = lo64.len();
        let nd = shape.ndim();
        let mut approx_shapes = vec![shape.dims().to_vec()];
        for l in 0..levels {
            let next: Vec<usize> = approx_shapes[l].iter().map(|&n| half_len(n, f)).collect();
            approx_shapes.push(next);
        }
        // Layout: approximation, then levels coarsest to finest, keys in binary order.
        let mut bands = Vec::new();
        let mut offset = 0;
        let coarse = approx_shapes[levels].clone();
        bands.push(WaveletBand {
            level: levels,
            detail: vec![false; nd],
            offset,
            shape: coarse.clone(),
        });
        offset += coarse.iter().product::<usize>();
        for level in (1..=levels).rev() {
            let s = approx_shapes[level].clone();
            for key in 1..(1usize << nd) {
                bands.push(WaveletBand {
                    level,
                    detail: (0..nd).map(|a| key >> (nd - 1 - a) & 1 == 1).collect(),
                    offset,
                    shape: s.clone(),
                });
                offset += s.iter().product::<usize>();
            }
        }
        let conv = |v: Vec<f64>| v.into_iter().map(T::Real::from_f64_lossy).collect();
        Ok(SymmetricWaveletTransform {
            range: Shape::new([offset]),
            lo: conv(lo64),
            hi: conv(wavelet.analysis_high()),
            shape,
            wavelet,
            levels,
            approx_shapes,
            bands,
        })
    }

    /// The wavelet.
    pub fn wavelet(&self) -> Wavelet {
        self.wavelet
    }
    /// The number of levels.
    pub fn levels(&self) -> usize {
        self.levels
    }
    /// The bands of the coefficient vector, in storage order (the approximation first).
    pub fn bands(&self) -> &[WaveletBand] {
        &self.bands
    }

    /// One level's split of `x` (dims `dims`) into its `2^nd` bands, in key order.
    fn split(&self, x: &[T], dims: &[usize]) -> Vec<Vec<T>> {
        let f = self.lo.len();
        let mut parts = vec![(x.to_vec(), dims.to_vec())];
        for axis in 0..dims.len() {
            let mut next = Vec::with_capacity(parts.len() * 2);
            for (p, pd) in parts {
                let n = pd[axis];
                let m = half_len(n, f);
                let mut od = pd.clone();
                od[axis] = m;
                let len: usize = od.iter().product();
                for filt in [&self.lo, &self.hi] {
                    let mut out = vec![T::zero(); len];
                    along_axis(&mut out, &p, &pd, axis, m, |o, line| {
                        for (k, ok) in o.iter_mut().enumerate() {
                            let mut acc = T::zero();
                            for (j, &c) in filt.iter().enumerate() {
                                let i = 2 * k as isize + 1 - j as isize;
                                acc += line[reflect(i, n)].scale(c);
                            }
                            *ok = acc;
                        }
                    });
                    next.push((out, od.clone()));
                }
            }
            parts = next;
        }
        parts.into_iter().map(|(p, _)| p).collect()
    }

    /// Merges `2^nd` bands (dims `band_dims`) into an array of dims `out_dims`: the adjoint of
    /// [`split`](Self::split) (`adjoint`), or PyWavelets' synthesis cropped to `out_dims`.
    fn merge(
        &self,
        mut parts: Vec<Vec<T>>,
        band_dims: &[usize],
        out_dims: &[usize],
        adjoint: bool,
    ) -> Vec<T> {
        let nd = band_dims.len();
        let mut dims = band_dims.to_vec();
        for axis in (0..nd).rev() {
            let (m, n) = (dims[axis], out_dims[axis]);
            let mut od = dims.clone();
            od[axis] = n;
            let len: usize = od.iter().product();
            let mut next = Vec::with_capacity(parts.len() / 2);
            for pair in parts.chunks(2) {
                let mut out = vec![T::zero(); len];
                for (band, filt) in pair.iter().zip([&self.lo, &self.hi]) {
                    let mut part = vec![T::zero(); len];
                    along_axis(&mut part, band, &dims, axis, n, |o, c| {
                        o.iter_mut().for_each(|v| *v = T::zero());
                        for (k, &ck) in c.iter().enumerate().take(m) {
                            for (j, &fj) in filt.iter().enumerate() {
                                let i = 2 * k as isize + 1 - j as isize;
                                if adjoint {
                                    o[reflect(i, n)] += ck.scale(fj);
                                } else if (0..n as isize).contains(&i) {
                                    o[i as usize] += ck.scale(fj);
                                }
                            }
                        }
                    });
                    for (a, b) in out.iter_mut().zip(&part) {
                        *a += *b;
                    }
                }
                next.push(out);
            }
            parts = next;
            dims = od;
        }
        parts.pop().unwrap_or_default()
    }

    /// `W^T c` (`adjoint`) or PyWavelets' reconstruction of `c`.
    fn synthesise(&self, c: &[T], adjoint: bool) -> Vec<T> {
        let nd = self.shape.ndim();
        let mut approx = c[..self.bands[0].len()].to_vec();
        let mut next_band = 1;
        for level in (1..=self.levels).rev() {
            let band_dims = &self.approx_shapes[level];
            let mut parts = vec![approx];
            for band in &self.bands[next_band..next_band + (1 << nd) - 1] {
                parts.push(c[band.offset..band.offset + band.len()].to_vec());
            }
            next_band += (1 << nd) - 1;
            approx = self.merge(parts, band_dims, &self.approx_shapes[level - 1], adjoint);
        }
        approx
    }

    /// PyWavelets' `waverecn(coeffs, wavelet)` cropped to the input shape (as scikit-image does):
    /// the left inverse of `W`, `reconstruct(W x) = x` to rounding.
    ///
    /// # Errors
    /// `coeffs` of the wrong length.
    pub fn reconstruct(&self, coeffs: &[T]) -> Result<Vec<T>, OperatorError> {
        if coeffs.len() != self.range.len() {
            return Err(OperatorError::invalid(
                "coefficients",
                coeffs.len(),
                format!(
                    "must be {} for {} levels on {}",
                    self.range.len(),
                    self.levels,
                    self.shape
                ),
            ));
        }
        Ok(self.synthesise(coeffs, false))
    }
}

impl<T: Scalar> LinearOperator<T> for SymmetricWaveletTransform<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        let nd = self.shape.ndim();
        let mut approx = x.to_vec();
        let mut next_band = self.bands.len();
        for level in 1..=self.levels {
            let parts = self.split(&approx, &self.approx_shapes[level - 1]);
            // This level's details sit just before those of the finer levels.
            next_band -= (1 << nd) - 1;
            for (band, p) in self.bands[next_band..next_band + (1 << nd) - 1]
                .iter()
                .zip(&parts[1..])
            {
                out[band.offset..band.offset + band.len()].copy_from_slice(p);
            }
            approx = parts.into_iter().next().unwrap_or_default();
        }
        out[..self.bands[0].len()].copy_from_slice(&approx);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        out.copy_from_slice(&self.synthesise(y, true));
    }
    fn name(&self) -> String {
        format!("SymmetricWavelet({}, {} levels)", self.wavelet, self.levels)
    }
}
