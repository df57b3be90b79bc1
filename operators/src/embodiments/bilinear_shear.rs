//! [`BilinearShear`]: the sub-pixel shift `B_k(d)` relating view `k` to the reference image.

use std::marker::PhantomData;

use num_traits::Zero;
use rayon::prelude::*;

use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// Sub-pixel translation of an `ny x nx` image by `(dy, dx)` pixels with bilinear interpolation and
/// zero outside the image: `(B h)[i, j] = h(i - dy, j - dx)`, content moves `dy` rows down and `dx`
/// columns right.
///
/// With `dy = iy + fy`, `dx = ix + fx` (`iy = floor(dy)`, `fy` in `[0, 1)`) and weights
/// `w_0 = 1 - f`, `w_1 = f`:
///
/// ```text
/// forward  (B h)[i, j]   = sum_{a,b in {0,1}} wy_a wx_b h[i - iy - a, j - ix - b]
/// adjoint  (B^T y)[k, l] = sum_{a,b in {0,1}} wy_a wx_b y[k + iy + a, l + ix + b]
/// ```
///
/// (terms outside the image are zero). The adjoint is the exact transpose, i.e. the shift by
/// `-(dy, dx)` of the *same* taps, not a re-interpolation. A shift of `n` pixels or more leaves no
/// overlap and the operator is zero. On batches (time bins innermost) every tap is one contiguous
/// axpy per image row.
#[derive(Debug, Clone)]
pub struct BilinearShear<T: Scalar> {
    shape: Shape,
    shift: [f64; 2],
    /// `(row shift, column shift, weight)` of the four taps.
    taps: [(i64, i64, T::Real); 4],
    _scalar: PhantomData<T>,
}

impl<T: Scalar> BilinearShear<T> {
    /// Shift of `image = [ny, nx]` by `shift = [dy, dx]` pixels (any finite values).
    pub fn new(image: [usize; 2], shift: [f64; 2]) -> Result<Self, OperatorError> {
        if image[0] == 0 || image[1] == 0 {
            return Err(OperatorError::invalid(
                "image shape",
                format!("{image:?}"),
                "needs at least one pixel",
            ));
        }
        if let Some(s) = shift.iter().find(|s| !s.is_finite() || s.abs() > 1e15) {
            return Err(OperatorError::invalid(
                "shift",
                s,
                "must be finite (and below 1e15 pixels)",
            ));
        }
        let (iy, fy) = (shift[0].floor(), shift[0] - shift[0].floor());
        let (ix, fx) = (shift[1].floor(), shift[1] - shift[1].floor());
        let w = |f: f64, a: usize| T::Real::from_f64_lossy(if a == 0 { 1.0 - f } else { f });
        let mut taps = [(0, 0, T::Real::zero()); 4];
        for a in 0..2 {
            for b in 0..2 {
                taps[2 * a + b] = (
                    iy as i64 + a as i64,
                    ix as i64 + b as i64,
                    w(fy, a) * w(fx, b),
                );
            }
        }
        Ok(BilinearShear {
            shape: Shape::new(image),
            shift,
            taps,
            _scalar: PhantomData,
        })
    }

    /// The shift `[dy, dx]` in pixels.
    pub fn shift(&self) -> [f64; 2] {
        self.shift
    }

    /// `out[i, j] = sum_taps w in[i - s_y, j - s_x]` on elements of `width` contiguous values, with
    /// the tap shifts negated for the adjoint.
    fn run(&self, out: &mut [T], input: &[T], width: usize, adjoint: bool) {
        let (ny, nx) = (self.shape.dims()[0] as i64, self.shape.dims()[1] as i64);
        let row = nx as usize * width;
        if row == 0 {
            return;
        }
        let sign = if adjoint { -1 } else { 1 };
        out.par_chunks_mut(row)
            .enumerate()
            .with_min_len((4096 / row.max(1)).max(1))
            .for_each(|(i, o)| {
                o.fill(T::zero());
                for &(sy, sx, w) in &self.taps {
                    let (sy, sx) = (sign * sy, sign * sx);
                    let src = i as i64 - sy;
                    if w == T::Real::zero() || src < 0 || src >= ny || sx.abs() >= nx {
                        continue;
                    }
                    let src_row = &input[src as usize * row..(src as usize + 1) * row];
                    // o[j] += w src[j - sx] for the j with 0 <= j - sx < nx.
                    let (o_part, s_part) = if sx >= 0 {
                        let s = sx as usize * width;
                        (&mut o[s..], &src_row[..row - s])
                    } else {
                        let s = (-sx) as usize * width;
                        (&mut o[..row - s], &src_row[s..])
                    };
                    for (o, &v) in o_part.iter_mut().zip(s_part) {
                        *o += v.scale(w);
                    }
                }
            });
    }
}

impl<T: Scalar> LinearOperator<T> for BilinearShear<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        self.run(out, x, 1, false);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        self.run(out, y, 1, true);
    }
    fn batch_scratch_len(&self, _batch: usize) -> usize {
        0
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, _scratch: &mut [T]) {
        self.run(out, x, batch, false);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        _scratch: &mut [T],
    ) {
        self.run(out, y, batch, true);
    }
    fn name(&self) -> String {
        format!("BilinearShear({:.3}, {:.3})", self.shift[0], self.shift[1])
    }
}
