//! [`SymmetricWaveletTransform`]: the multi-level wavelet analysis with half-sample symmetric
//! boundary extension (PyWavelets' default `mode='symmetric'`), its exact adjoint, and
//! PyWavelets' reconstruction as a left inverse.

use super::wavelet::check_wavelet_shape;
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
    bands: Vec<WaveletBand>,
    /// Per level (finest first), the geometry its kernels walk.
    plan: Vec<LevelPlan>,
    /// Length of each of the two working arrays in the scratch buffer.
    work_len: usize,
    /// Length of each of the two line buffers in the scratch buffer.
    line_len: usize,
}

/// One 1-D pass over an array: `outer` blocks of `n` lines of `inner` interleaved samples each,
/// written as lines of `out_len`.
#[derive(Debug, Clone, Copy)]
struct Pass {
    outer: usize,
    n: usize,
    inner: usize,
    out_len: usize,
}

/// The geometry of one level: its input is the compact approximation `a` (dims `n_i`); the
/// analysis passes (axes in order) turn it into a block of dims `2 m_i` whose corner of each
/// half per axis is one band (Mallat layout, `m_i` coefficients per half); the synthesis passes
/// (axes in reverse) turn such a block back into dims `n_i`.
#[derive(Debug, Clone)]
struct LevelPlan {
    analysis: Vec<Pass>,
    synthesis: Vec<Pass>,
    /// Per band key (`0` the approximation, bit `nd - 1 - a` set: detail along axis `a`): the
    /// `(block offset, band offset)` of each run of `run` contiguous samples.
    runs: Vec<Vec<(usize, usize)>>,
    run: usize,
}

impl LevelPlan {
    fn new(n: &[usize], m: &[usize]) -> Self {
        let nd = n.len();
        let product = |d: &[usize]| d.iter().product::<usize>();
        let pass = |dims: &[usize], a: usize, out_len: usize| Pass {
            outer: product(&dims[..a]),
            n: dims[a],
            inner: product(&dims[a + 1..]),
            out_len,
        };
        let block: Vec<usize> = m.iter().map(|&v| 2 * v).collect();
        let analysis = (0..nd)
            .map(|a| {
                let dims: Vec<usize> = (0..nd)
                    .map(|i| if i < a { block[i] } else { n[i] })
                    .collect();
                pass(&dims, a, block[a])
            })
            .collect();
        let synthesis = (0..nd)
            .rev()
            .map(|a| {
                let dims: Vec<usize> = (0..nd)
                    .map(|i| if i <= a { block[i] } else { n[i] })
                    .collect();
                pass(&dims, a, n[a])
            })
            .collect();
        let run = m[nd - 1];
        let rows = product(&m[..nd - 1]);
        let runs = (0..1usize << nd)
            .map(|key| {
                (0..rows)
                    .map(|r| {
                        // Row r of the band: its multi-index over the leading axes.
                        let (mut rem, mut at, mut stride) = (r, 0, block[nd - 1]);
                        at += (key & 1) * m[nd - 1];
                        for a in (0..nd - 1).rev() {
                            let i = rem % m[a];
                            rem /= m[a];
                            let half = key >> (nd - 1 - a) & 1;
                            at += (half * m[a] + i) * stride;
                            stride *= block[a];
                        }
                        (at, r * run)
                    })
                    .collect()
            })
            .collect();
        LevelPlan {
            analysis,
            synthesis,
            runs,
            run,
        }
    }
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

/// Runs `line(in_line, out_line)` over every line of `pass` from `src` into `dst`, through the
/// line buffers `xin` (`pass.n`) and `xout` (`pass.out_len`).
fn along_axis<T: Scalar>(
    dst: &mut [T],
    src: &[T],
    pass: Pass,
    xin: &mut [T],
    xout: &mut [T],
    mut line: impl FnMut(&[T], &mut [T]),
) {
    let Pass {
        outer,
        n,
        inner,
        out_len,
    } = pass;
    let (xin, xout) = (&mut xin[..n], &mut xout[..out_len]);
    for o in 0..outer {
        for i in 0..inner {
            let sbase = o * n * inner + i;
            for (k, v) in xin.iter_mut().enumerate() {
                *v = src[sbase + k * inner];
            }
            line(xin, xout);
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
    /// An empty shape, or `levels` outside `1..=64`.
    pub fn new(
        shape: impl Into<Shape>,
        wavelet: Wavelet,
        levels: usize,
    ) -> Result<Self, OperatorError> {
        let shape = shape.into();
        check_wavelet_shape(&shape)?;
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
        let plan: Vec<LevelPlan> = (0..levels)
            .map(|l| LevelPlan::new(&approx_shapes[l], &approx_shapes[l + 1]))
            .collect();
        // Each level's block (2 m_i >= n_i per axis) is the largest array of its passes; levels
        // grow when the filter is longer than the axis, so take the largest over all of them.
        let blocks = || approx_shapes[1..].iter().map(|m| m.iter().map(|&v| 2 * v));
        let work_len = blocks().map(|b| b.product()).max().unwrap_or(0);
        let line_len = blocks().flatten().max().unwrap_or(0);
        let conv = |v: Vec<f64>| v.into_iter().map(T::Real::from_f64_lossy).collect();
        Ok(SymmetricWaveletTransform {
            range: Shape::new([offset]),
            lo: conv(lo64),
            hi: conv(wavelet.analysis_high()),
            shape,
            wavelet,
            levels,
            bands,
            plan,
            work_len,
            line_len,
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

    /// The band of `key` at `level` (1 the finest) in [`bands`](Self::bands).
    fn band(&self, level: usize, key: usize) -> &WaveletBand {
        let per_level = (1usize << self.shape.ndim()) - 1;
        if key == 0 {
            &self.bands[0]
        } else {
            &self.bands[1 + (self.levels - level) * per_level + key - 1]
        }
    }

    /// Splits the scratch buffer into the two working arrays and the two line buffers.
    fn buffers<'s>(&self, scratch: &'s mut [T]) -> [&'s mut [T]; 4] {
        let (a, rest) = scratch.split_at_mut(self.work_len);
        let (b, rest) = rest.split_at_mut(self.work_len);
        let (xin, rest) = rest.split_at_mut(self.line_len);
        [a, b, xin, &mut rest[..self.line_len]]
    }

    /// `W^T c` (`adjoint`) or PyWavelets' reconstruction of `c`, into `out`.
    fn synthesise(&self, out: &mut [T], c: &[T], adjoint: bool, scratch: &mut [T]) {
        let [mut cur, mut nxt, xin, xout] = self.buffers(scratch);
        let (lo, hi) = (&self.lo[..], &self.hi[..]);
        let coarse = self.bands[0].len();
        cur[..coarse].copy_from_slice(&c[..coarse]);
        for level in (1..=self.levels).rev() {
            let plan = &self.plan[level - 1];
            // The block: this level's approximation (compact in `cur`) and its details.
            for (key, runs) in plan.runs.iter().enumerate() {
                let band = self.band(level, key);
                let src: &[T] = if key == 0 { cur } else { &c[band.offset..] };
                for &(at, from) in runs {
                    nxt[at..at + plan.run].copy_from_slice(&src[from..from + plan.run]);
                }
            }
            std::mem::swap(&mut cur, &mut nxt);
            for &pass in &plan.synthesis {
                let (m, n) = (pass.n / 2, pass.out_len);
                along_axis(nxt, cur, pass, xin, xout, |x, o| {
                    o.iter_mut().for_each(|v| *v = T::zero());
                    for k in 0..m {
                        let (a, d) = (x[k], x[m + k]);
                        for (j, (&l, &h)) in lo.iter().zip(hi).enumerate() {
                            let i = 2 * k as isize + 1 - j as isize;
                            let v = a.scale(l) + d.scale(h);
                            if adjoint {
                                o[reflect(i, n)] += v;
                            } else if (0..n as isize).contains(&i) {
                                o[i as usize] += v;
                            }
                        }
                    }
                });
                std::mem::swap(&mut cur, &mut nxt);
            }
        }
        out.copy_from_slice(&cur[..out.len()]);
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
        let mut out = vec![T::zero(); self.shape.len()];
        let mut scratch = vec![T::zero(); self.scratch_len()];
        self.synthesise(&mut out, coeffs, false, &mut scratch);
        Ok(out)
    }
}

impl<T: Scalar> LinearOperator<T> for SymmetricWaveletTransform<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn scratch_len(&self) -> usize {
        2 * (self.work_len + self.line_len)
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        let [mut cur, mut nxt, xin, xout] = self.buffers(scratch);
        let (lo, hi) = (&self.lo[..], &self.hi[..]);
        cur[..x.len()].copy_from_slice(x);
        for level in 1..=self.levels {
            let plan = &self.plan[level - 1];
            for &pass in &plan.analysis {
                let (n, m) = (pass.n, pass.out_len / 2);
                along_axis(nxt, cur, pass, xin, xout, |x, o| {
                    for k in 0..m {
                        let (mut a, mut d) = (T::zero(), T::zero());
                        for (j, (&l, &h)) in lo.iter().zip(hi).enumerate() {
                            let v = x[reflect(2 * k as isize + 1 - j as isize, n)];
                            a += v.scale(l);
                            d += v.scale(h);
                        }
                        o[k] = a;
                        o[m + k] = d;
                    }
                });
                std::mem::swap(&mut cur, &mut nxt);
            }
            // The details go out; the approximation, compact, is the next level's input.
            for (key, runs) in plan.runs.iter().enumerate() {
                let band = self.band(level, key);
                let dst: &mut [T] = if key == 0 {
                    &mut *nxt
                } else {
                    &mut out[band.offset..]
                };
                for &(at, to) in runs {
                    dst[to..to + plan.run].copy_from_slice(&cur[at..at + plan.run]);
                }
            }
            std::mem::swap(&mut cur, &mut nxt);
        }
        let coarse = self.bands[0].len();
        out[..coarse].copy_from_slice(&cur[..coarse]);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.synthesise(out, y, true, scratch);
    }
    fn name(&self) -> String {
        format!("SymmetricWavelet({}, {} levels)", self.wavelet, self.levels)
    }
}
