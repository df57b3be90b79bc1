use rayon::prelude::*;

use super::Wavelet;
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// Refuses a shape no wavelet transform can take: 0-d or with an empty axis.
pub(super) fn check_wavelet_shape(shape: &Shape) -> Result<(), OperatorError> {
    if shape.ndim() == 0 || shape.is_empty() {
        return Err(OperatorError::invalid(
            "shape",
            shape,
            "needs at least one non-empty axis",
        ));
    }
    Ok(())
}

/// Multi-level orthogonal discrete wavelet transform with periodization, over every axis.
///
/// One level along an axis of even length `n` maps `x` to `[a; d]` with
/// `a_k = sum_j lo_j x_{(2k + F/2 - j) mod n}` and `d_k = sum_j hi_j x_{(2k + F/2 - j) mod n}`,
/// `k < n/2` (PyWavelets' `mode='periodization'`, filters of [`Wavelet`]). Separable over the axes,
/// then repeated on the all-low-pass corner for `levels` levels. Coefficients are stored in place
/// (the Mallat layout, identical to `pywt.coeffs_to_array` of `wavedec2`/`wavedecn` in 2-D: `cA_L`
/// top-left, then per level `cH` bottom-left, `cV` top-right, `cD` bottom-right).
///
/// The transform is orthogonal, so the adjoint `W^T` is the inverse (perfect reconstruction).
/// Every axis length must be divisible by `2^levels`.
#[derive(Debug, Clone)]
pub struct WaveletTransform<T: Scalar> {
    shape: Shape,
    wavelet: Wavelet,
    levels: usize,
    lo: Vec<T::Real>,
    hi: Vec<T::Real>,
    plan: Vec<LevelPlan>,
}

/// Precomputed geometry of one level: the corner block and its lines along each axis.
#[derive(Debug, Clone)]
struct LevelPlan {
    /// Offset in the full array of each row (last-axis run) of the corner block.
    row_offsets: Vec<usize>,
    /// Length of a row.
    row: usize,
    /// `(n, inner)` of each axis of the compact corner block.
    axes: Vec<(usize, usize)>,
}

impl<T: Scalar> WaveletTransform<T> {
    /// `levels` levels of `wavelet` on arrays of `shape` (1-D, 2-D, 3-D or more).
    pub fn new(
        shape: impl Into<Shape>,
        wavelet: Wavelet,
        levels: usize,
    ) -> Result<Self, OperatorError> {
        let shape = shape.into();
        check_wavelet_shape(&shape)?;
        let block = 1usize.checked_shl(levels as u32).unwrap_or(0);
        if let Some(&d) = shape.dims().iter().find(|&&d| block == 0 || d % block != 0) {
            return Err(OperatorError::invalid(
                "levels",
                levels,
                format!("axis length {d} of {shape} is not divisible by 2^{levels}"),
            ));
        }
        let conv = |v: Vec<f64>| v.into_iter().map(T::Real::from_f64_lossy).collect();
        let fstr = shape.strides();
        let plan = (0..levels)
            .map(|l| {
                let dims: Vec<usize> = shape.dims().iter().map(|&d| d >> l).collect();
                let nd = dims.len();
                let rows: usize = dims[..nd - 1].iter().product();
                let row_offsets = (0..rows)
                    .map(|r| {
                        let (mut rem, mut pos) = (r, 0);
                        for a in (0..nd - 1).rev() {
                            pos += (rem % dims[a]) * fstr[a];
                            rem /= dims[a];
                        }
                        pos
                    })
                    .collect();
                let compact = Shape::new(dims.clone());
                let axes = (0..nd).map(|a| {
                    let (_, n, inner) = compact.split_at_axis(a);
                    (n, inner)
                });
                LevelPlan {
                    row_offsets,
                    row: dims[nd - 1],
                    axes: axes.collect(),
                }
            })
            .collect();
        Ok(WaveletTransform {
            plan,
            lo: conv(wavelet.analysis_low()),
            hi: conv(wavelet.analysis_high()),
            shape,
            wavelet,
            levels,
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

    /// One level along `axis` of the compact array `dims`: analysis `src -> dst` or synthesis.
    fn level_along_axis(
        &self,
        dst: &mut [T],
        src: &[T],
        (n, inner): (usize, usize),
        synthesis: bool,
    ) {
        let half = n / 2;
        let f = self.lo.len();
        let (lo, hi) = (&self.lo[..], &self.hi[..]);
        // index of input sample for output k and tap j: (2k + F/2 - j) mod n
        let wrap = |v: isize| -> usize { v.rem_euclid(n as isize) as usize };
        if inner == 1 {
            dst.par_chunks_mut(n)
                .zip(src.par_chunks(n))
                .with_min_len((1 << 12) / n + 1)
                .for_each(|(o, x)| {
                    if synthesis {
                        synth_line(o, x, lo, hi, n);
                    } else {
                        for k in 0..half {
                            let (mut a, mut d) = (T::zero(), T::zero());
                            let top = 2 * k + f / 2;
                            if top < n && top + 1 >= f {
                                for j in 0..f {
                                    let v = x[top - j];
                                    a += v.scale(lo[j]);
                                    d += v.scale(hi[j]);
                                }
                            } else {
                                for j in 0..f {
                                    let v = x[wrap(top as isize - j as isize)];
                                    a += v.scale(lo[j]);
                                    d += v.scale(hi[j]);
                                }
                            }
                            o[k] = a;
                            o[half + k] = d;
                        }
                    }
                });
        } else {
            dst.par_chunks_mut(inner)
                .enumerate()
                .with_min_len((1 << 12) / inner + 1)
                .for_each(|(r, orow)| {
                    let (blk, m) = (r / n, r % n);
                    let base = blk * n * inner;
                    let row = |i: usize| &src[base + i * inner..base + (i + 1) * inner];
                    orow.iter_mut().for_each(|v| *v = T::zero());
                    if synthesis {
                        for j in 0..f {
                            let s = m as isize + j as isize - (f / 2) as isize;
                            if s.rem_euclid(2) != 0 {
                                continue;
                            }
                            let k = wrap(s) / 2;
                            for ((o, &a), &d) in orow.iter_mut().zip(row(k)).zip(row(half + k)) {
                                *o += a.scale(lo[j]) + d.scale(hi[j]);
                            }
                        }
                    } else {
                        let (k, filt) = if m < half { (m, lo) } else { (m - half, hi) };
                        for (j, &c) in filt.iter().enumerate() {
                            let i = wrap((2 * k + f / 2) as isize - j as isize);
                            for (o, &v) in orow.iter_mut().zip(row(i)) {
                                *o += v.scale(c);
                            }
                        }
                    }
                });
        }
    }

    fn run(&self, out: &mut [T], input: &[T], scratch: &mut [T], synthesis: bool) {
        let total = self.shape.len();
        let (a, b) = scratch.split_at_mut(total);
        let b = &mut b[..total];
        out.copy_from_slice(input);
        for l in 0..self.levels {
            let level = if synthesis { self.levels - 1 - l } else { l };
            let plan = &self.plan[level];
            let len = plan.row * plan.row_offsets.len();
            copy_corner(&mut a[..len], out, plan, true);
            let (mut cur, mut nxt) = (&mut a[..len], &mut b[..len]);
            let nd = plan.axes.len();
            for k in 0..nd {
                let axis = if synthesis { nd - 1 - k } else { k };
                self.level_along_axis(nxt, cur, plan.axes[axis], synthesis);
                std::mem::swap(&mut cur, &mut nxt);
            }
            copy_corner(cur, out, plan, false);
        }
    }
}

/// Synthesis of one contiguous line: `x_m = sum_{j, k: (2k + F/2 - j) = m mod n} lo_j a_k + hi_j d_k`.
fn synth_line<T: Scalar>(o: &mut [T], x: &[T], lo: &[T::Real], hi: &[T::Real], n: usize) {
    let half = n / 2;
    let f = lo.len();
    o.iter_mut().for_each(|v| *v = T::zero());
    for k in 0..half {
        let (a, d) = (x[k], x[half + k]);
        let top = 2 * k + f / 2;
        for j in 0..f {
            let m = (top + n * f - j) % n;
            o[m] += a.scale(lo[j]) + d.scale(hi[j]);
        }
    }
}

/// Copies the corner block of a level into the compact buffer (`to_block`) or back.
fn copy_corner<T: Scalar>(block: &mut [T], full: &mut [T], plan: &LevelPlan, to_block: bool) {
    let row = plan.row;
    for (r, &pos) in plan.row_offsets.iter().enumerate() {
        let (b, f) = (
            &mut block[r * row..(r + 1) * row],
            &mut full[pos..pos + row],
        );
        if to_block {
            b.copy_from_slice(f)
        } else {
            f.copy_from_slice(b)
        }
    }
}

impl<T: Scalar> LinearOperator<T> for WaveletTransform<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    /// 1: the transform is orthogonal.
    fn norm_bound(&self) -> Option<f64> {
        Some(1.0)
    }
    fn scratch_len(&self) -> usize {
        2 * self.shape.len()
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.run(out, x, scratch, false);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.run(out, y, scratch, true);
    }
    fn name(&self) -> String {
        format!("Wavelet({}, {} levels)", self.wavelet, self.levels)
    }
}
