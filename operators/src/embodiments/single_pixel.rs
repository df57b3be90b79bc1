//! [`SinglePixel`]: a bucket detector behind seeded random binary codes, generated on the fly.

use std::marker::PhantomData;

use rayon::prelude::*;

use crate::operator::check_lengths;
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// The values a binary code takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CodeKind {
    /// `c in {0, 1}`: a mask that lights or blocks each pixel (what a DMD or printed mask does).
    ZeroOne,
    /// `c in {-1, +1}`: the differential (complementary-pair) measurement.
    PlusMinusOne,
}

/// The splitmix64 finaliser: a bijective 64-bit mixer (Steele, Lea and Flood 2014).
#[inline(always)]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A single-pixel camera view: `m` sequential binary codes `c_r` over an `ny x nx` image, each
/// integrated by one bucket detector.
///
/// ```text
/// forward  y[r] = sum_p c_r[p] x[p]          (r = 0..m)
/// adjoint  x[p] = sum_r c_r[p] y[r]
/// ```
///
/// Code bit `(r, p)` is bit `p mod 64` of the counter-based hash `mix(mix(seed, view, r) ^ p / 64)`,
/// recomputed on every application, so memory is O(N) rather than O(m N), any code is reproducible
/// from `(seed, view, r)` alone, and bits are independent with probability 1/2 (to the quality of
/// the splitmix64 mixer). Views of one camera (the detector scanned along `(u, v)` splits the
/// measurements into sub-apertures) use distinct `view` indices: [`SinglePixel::views`].
#[derive(Debug, Clone)]
pub struct SinglePixel<T: Scalar> {
    shape: Shape,
    range: Shape,
    kind: CodeKind,
    view: u64,
    /// The hash key `mix(mix(seed, view), r)` of every code `r` (m words: memory stays O(N + m)).
    keys: Vec<u64>,
    _scalar: PhantomData<T>,
}

impl<T: Scalar> SinglePixel<T> {
    /// `codes` random codes of `kind` over `image = [ny, nx]`, from `seed` and the view index `view`.
    pub fn new(
        image: [usize; 2],
        codes: usize,
        kind: CodeKind,
        seed: u64,
        view: u64,
    ) -> Result<Self, OperatorError> {
        if image[0] == 0 || image[1] == 0 {
            return Err(OperatorError::invalid(
                "image shape",
                format!("{image:?}"),
                "needs at least one pixel",
            ));
        }
        if codes == 0 {
            return Err(OperatorError::invalid(
                "codes",
                0,
                "needs at least one code",
            ));
        }
        let view_key = mix(seed ^ mix(view.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        let keys = (0..codes as u64)
            .map(|r| mix(view_key ^ r.wrapping_mul(0xd1b5_4a32_d192_ed03)))
            .collect();
        Ok(SinglePixel {
            shape: Shape::new(image),
            range: Shape::vector(codes),
            kind,
            view,
            keys,
            _scalar: PhantomData,
        })
    }

    /// The `l` views of one camera, `codes_per_view` codes each (view indices `0..l`).
    pub fn views(
        image: [usize; 2],
        codes_per_view: usize,
        views: usize,
        kind: CodeKind,
        seed: u64,
    ) -> Result<Vec<Self>, OperatorError> {
        (0..views as u64)
            .map(|v| SinglePixel::new(image, codes_per_view, kind, seed, v))
            .collect()
    }

    /// Bits `64 w .. 64 w + 63` of code `r` (bit `i` for pixel `64 w + i`).
    #[inline(always)]
    fn word(key: u64, w: usize) -> u64 {
        mix(key ^ (w as u64).wrapping_mul(0x8cb9_2ba7_2f3d_8dd7))
    }

    /// Code `r` as 0/1 flags over the pixels (for inspection and tests).
    pub fn code(&self, r: usize) -> Vec<bool> {
        let key = self.keys[r];
        (0..self.shape.len())
            .map(|p| (Self::word(key, p / 64) >> (p % 64)) & 1 == 1)
            .collect()
    }

    /// The fraction of pixels that at least one code lights (`c = 1`): the coverage that the CLIP
    /// paper's "about 7 binary measurements per view" refers to. Expected `1 - 2^-m` for `m` codes.
    pub fn coverage(&self) -> f64 {
        let n = self.shape.len();
        let words = n.div_ceil(64);
        let covered: u64 = (0..words)
            .map(|w| {
                let mut any = 0u64;
                for r in 0..self.range.len() {
                    any |= Self::word(self.keys[r], w);
                }
                let valid = if (w + 1) * 64 <= n {
                    u64::MAX
                } else {
                    (1u64 << (n - w * 64)) - 1
                };
                (any & valid).count_ones() as u64
            })
            .sum();
        covered as f64 / n as f64
    }

    fn signed(&self) -> bool {
        self.kind == CodeKind::PlusMinusOne
    }
}

impl<T: Scalar> LinearOperator<T> for SinglePixel<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        check_lengths(self, out, x, scratch, false);
        // +-1 codes: sum_p (2 b - 1) x[p] = 2 sum_{b = 1} x[p] - sum_p x[p].
        let total: T = if self.signed() {
            x.iter().copied().sum()
        } else {
            T::zero()
        };
        let two = T::Real::from_f64_lossy(2.0);
        out.par_iter_mut()
            .enumerate()
            .with_min_len(4)
            .for_each(|(r, o)| {
                let key = self.keys[r];
                let mut lit = T::zero();
                for (w, xs) in x.chunks(64).enumerate() {
                    let bits = Self::word(key, w);
                    for (i, &v) in xs.iter().enumerate() {
                        let b = T::Real::from_f64_lossy(((bits >> i) & 1) as f64);
                        lit += v.scale(b);
                    }
                }
                *o = if self.signed() {
                    lit.scale(two) - total
                } else {
                    lit
                };
            });
    }
    fn apply_adjoint(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        check_lengths(self, out, y, scratch, true);
        let total: T = if self.signed() {
            y.iter().copied().sum()
        } else {
            T::zero()
        };
        let two = T::Real::from_f64_lossy(2.0);
        out.par_chunks_mut(64)
            .enumerate()
            .with_min_len(16)
            .for_each(|(w, os)| {
                os.fill(T::zero());
                for (r, &yr) in y.iter().enumerate() {
                    let bits = Self::word(self.keys[r], w);
                    for (i, o) in os.iter_mut().enumerate() {
                        let b = T::Real::from_f64_lossy(((bits >> i) & 1) as f64);
                        *o += yr.scale(b);
                    }
                }
                if self.signed() {
                    for o in os.iter_mut() {
                        *o = o.scale(two) - total;
                    }
                }
            });
    }
    fn name(&self) -> String {
        format!(
            "SinglePixel[{} {:?} codes, view {}]",
            self.range.len(),
            self.kind,
            self.view
        )
    }
}
