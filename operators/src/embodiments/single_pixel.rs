//! [`SinglePixel`]: a bucket detector behind seeded random binary codes, generated on the fly.

use std::marker::PhantomData;
use std::sync::Arc;

use rayon::prelude::*;

use super::simd_dispatch::{dispatch, KernelPath};
use crate::random::SplitMix64;
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// The values a binary code takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CodeKind {
    /// `c in {0, 1}`: a mask that lights or blocks each pixel (what a DMD or printed mask does).
    ZeroOne,
    /// `c in {-1, +1}`: the differential (complementary-pair) measurement.
    PlusMinusOne,
}

/// Where the code bits of a [`SinglePixel`] come from.
#[derive(Debug, Clone)]
enum CodeSource {
    /// The hash key `mix(SplitMix64::mix(seed, view), r)` of every code `r` (m words: memory stays O(N + m)).
    Hashed(Vec<u64>),
    /// Explicit codes, bit-packed: `words_per_code` words per code, bit `p mod 64` of word `p / 64`.
    Table {
        words: Vec<u64>,
        words_per_code: usize,
    },
}

/// A single-pixel camera view: `m` sequential binary codes `c_r` over an `ny x nx` image, each
/// integrated by one bucket detector.
///
/// ```text
/// forward  y[r] = sum_p c_r[p] x[p]          (r = 0..m)
/// adjoint  x[p] = sum_r c_r[p] y[r]
/// ```
///
/// Code bit `(r, p)` is bit `p mod 64` of the counter-based hash `mix(SplitMix64::mix(seed, view, r) ^ p / 64)`,
/// recomputed on every application, so memory is O(N) rather than O(m N), any code is reproducible
/// from `(seed, view, r)` alone, and bits are independent with probability 1/2 (to the quality of
/// the splitmix64 mixer). Views of one camera (the detector scanned along `(u, v)` splits the
/// measurements into sub-apertures) use distinct `view` indices: [`SinglePixel::views`].
/// [`SinglePixel::from_codes`] takes explicit codes instead (a measured DMD pattern set, or a
/// peer's matrix), stored bit-packed: `m N / 8` bytes, a 32x saving over a dense f64 matrix.
#[derive(Debug, Clone)]
pub struct SinglePixel<T: Scalar> {
    shape: Shape,
    range: Shape,
    kind: CodeKind,
    view: u64,
    /// Where the code bits come from.
    codes: CodeSource,
    /// Byte expansion: entry `b` holds bits `0..8` of `b` as 0/1 values, so 8 pixels are weighted
    /// by one table row (vectorised multiply-adds instead of per-bit shifts and conversions).
    bytes: Arc<[[T::Real; 8]; 256]>,
    _scalar: PhantomData<T>,
}

fn byte_table<R: RealScalar>() -> Arc<[[R; 8]; 256]> {
    Arc::new(std::array::from_fn(|b| {
        std::array::from_fn(|j| R::from_f64_lossy(((b >> j) & 1) as f64))
    }))
}

/// `acc + v r`, fused where the kernel is compiled with FMA.
#[inline(always)]
fn madd<T: Scalar, const FMA: bool>(v: T, r: T::Real, acc: T) -> T {
    if FMA {
        v.fused_scale_add(r, acc)
    } else {
        v.scale_add(r, acc)
    }
}

/// `acc[k mod 4][j] += table[byte_k(bits)][j] x64[8k + j]`: the weighted sum of 64 pixels under
/// one code word, in four accumulators of eight lanes (independent chains hide the multiply-add
/// latency; the fixed-size body is what the compiler vectorises).
#[inline(always)]
fn accumulate_word<T: Scalar, const FMA: bool>(
    acc: &mut [[T; 8]; 4],
    bits: u64,
    x64: &[T; 64],
    table: &[[T::Real; 8]; 256],
) {
    let byte = |k: usize| &table[((bits >> (8 * k)) & 0xff) as usize];
    let [a0, a1, a2, a3] = acc;
    for half in 0..2 {
        let base = 32 * half;
        let (t0, t1, t2, t3) = (
            byte(4 * half),
            byte(4 * half + 1),
            byte(4 * half + 2),
            byte(4 * half + 3),
        );
        for j in 0..8 {
            a0[j] = madd::<T, FMA>(x64[base + j], t0[j], a0[j]);
            a1[j] = madd::<T, FMA>(x64[base + 8 + j], t1[j], a1[j]);
            a2[j] = madd::<T, FMA>(x64[base + 16 + j], t2[j], a2[j]);
            a3[j] = madd::<T, FMA>(x64[base + 24 + j], t3[j], a3[j]);
        }
    }
}

/// `o64[8k + j] += y table[byte_k(bits)][j]`: adds `y` times one code word to 64 outputs.
#[inline(always)]
fn spread_word<T: Scalar, const FMA: bool>(
    o64: &mut [T; 64],
    bits: u64,
    y: T,
    table: &[[T::Real; 8]; 256],
) {
    for k in 0..8 {
        let t = &table[((bits >> (8 * k)) & 0xff) as usize];
        for j in 0..8 {
            o64[8 * k + j] = madd::<T, FMA>(y, t[j], o64[8 * k + j]);
        }
    }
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
        let view_key =
            SplitMix64::mix(seed ^ SplitMix64::mix(view.wrapping_add(0x9e37_79b9_7f4a_7c15)));
        let keys = (0..codes as u64)
            .map(|r| SplitMix64::mix(view_key ^ r.wrapping_mul(0xd1b5_4a32_d192_ed03)))
            .collect();
        Ok(SinglePixel {
            shape: Shape::new(image),
            range: Shape::vector(codes),
            kind,
            view,
            codes: CodeSource::Hashed(keys),
            bytes: byte_table(),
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

    /// Explicit codes over `image`: `bits[r * N + p]` is bit `(r, p)` (row-major, one row per
    /// code; for `PlusMinusOne` a set bit is `+1`, a clear one `-1`).
    ///
    /// # Errors
    /// An empty image, no codes, or `bits.len()` not a multiple of the pixel count.
    pub fn from_codes(
        image: [usize; 2],
        bits: &[bool],
        kind: CodeKind,
    ) -> Result<Self, OperatorError> {
        let n = image[0] * image[1];
        if n == 0 {
            return Err(OperatorError::invalid(
                "image shape",
                format!("{image:?}"),
                "needs at least one pixel",
            ));
        }
        if bits.is_empty() || !bits.len().is_multiple_of(n) {
            return Err(OperatorError::invalid(
                "codes",
                bits.len(),
                format!("must be a positive multiple of the {n} pixels"),
            ));
        }
        let m = bits.len() / n;
        let words_per_code = n.div_ceil(64);
        let mut words = vec![0u64; m * words_per_code];
        for (r, code) in bits.chunks(n).enumerate() {
            for (p, &b) in code.iter().enumerate() {
                if b {
                    words[r * words_per_code + p / 64] |= 1 << (p % 64);
                }
            }
        }
        Ok(SinglePixel {
            shape: Shape::new(image),
            range: Shape::vector(m),
            kind,
            view: 0,
            codes: CodeSource::Table {
                words,
                words_per_code,
            },
            bytes: byte_table(),
            _scalar: PhantomData,
        })
    }

    /// Bits `64 w .. 64 w + 63` of code `r` (bit `i` for pixel `64 w + i`).
    #[inline(always)]
    fn word(&self, r: usize, w: usize) -> u64 {
        match &self.codes {
            CodeSource::Hashed(keys) => {
                SplitMix64::mix(keys[r] ^ (w as u64).wrapping_mul(0x8cb9_2ba7_2f3d_8dd7))
            }
            CodeSource::Table {
                words,
                words_per_code,
            } => words[r * words_per_code + w],
        }
    }

    /// Code `r` as 0/1 flags over the pixels (for inspection and tests).
    pub fn code(&self, r: usize) -> Vec<bool> {
        (0..self.shape.len())
            .map(|p| (self.word(r, p / 64) >> (p % 64)) & 1 == 1)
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
                    any |= self.word(r, w);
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

    /// `sum_p b_r[p] x[p]` (the lit pixels of code `r`).
    #[inline(always)]
    fn lit_sum_with<const FMA: bool>(&self, r: usize, x: &[T]) -> T {
        let mut acc = [[T::zero(); 8]; 4];
        let mut words = x.chunks_exact(64);
        for (w, x64) in words.by_ref().enumerate() {
            let x64: &[T; 64] = x64.try_into().expect("chunks of 64");
            accumulate_word::<T, FMA>(&mut acc, self.word(r, w), x64, &self.bytes);
        }
        let tail = words.remainder();
        let mut sum: T = acc.iter().flatten().copied().sum();
        if !tail.is_empty() {
            let bits = self.word(r, x.len() / 64);
            for (i, &v) in tail.iter().enumerate() {
                if (bits >> i) & 1 == 1 {
                    sum += v;
                }
            }
        }
        sum
    }

    /// [`Self::lit_sum_with`] for codes `r` and `r + 1` at once: each 8-pixel load of `x` feeds
    /// both codes' multiply-adds.
    #[inline(always)]
    fn lit_sum_pair_with<const FMA: bool>(&self, r: usize, x: &[T]) -> [T; 2] {
        let table = &self.bytes;
        // Two accumulators per code (even and odd bytes) keep four independent chains.
        let (mut a0, mut a1, mut b0, mut b1) = (
            [T::zero(); 8],
            [T::zero(); 8],
            [T::zero(); 8],
            [T::zero(); 8],
        );
        let mut chunks = x.chunks_exact(64);
        for (w, x64) in chunks.by_ref().enumerate() {
            let x64: &[T; 64] = x64.try_into().expect("64 pixels");
            let (wa, wb) = (self.word(r, w), self.word(r + 1, w));
            for k in 0..4 {
                let (e, o) = (2 * k, 2 * k + 1);
                let tae = &table[((wa >> (8 * e)) & 0xff) as usize];
                let tbe = &table[((wb >> (8 * e)) & 0xff) as usize];
                let tao = &table[((wa >> (8 * o)) & 0xff) as usize];
                let tbo = &table[((wb >> (8 * o)) & 0xff) as usize];
                for j in 0..8 {
                    let (xe, xo) = (x64[8 * e + j], x64[8 * o + j]);
                    a0[j] = madd::<T, FMA>(xe, tae[j], a0[j]);
                    b0[j] = madd::<T, FMA>(xe, tbe[j], b0[j]);
                    a1[j] = madd::<T, FMA>(xo, tao[j], a1[j]);
                    b1[j] = madd::<T, FMA>(xo, tbo[j], b1[j]);
                }
            }
        }
        let acc = [[a0, a1], [b0, b1]];
        let mut sums = [0, 1].map(|i| acc[i].iter().flatten().copied().sum::<T>());
        let tail = chunks.remainder();
        if !tail.is_empty() {
            let w = x.len() / 64;
            for (s, rr) in sums.iter_mut().zip([r, r + 1]) {
                let bits = self.word(rr, w);
                for (i, &v) in tail.iter().enumerate() {
                    if (bits >> i) & 1 == 1 {
                        *s += v;
                    }
                }
            }
        }
        sums
    }

    fn lit_sum_pair(&self, r: usize, x: &[T]) -> [T; 2] {
        self.lit_sum_pair_with::<false>(r, x)
    }

    /// [`Self::lit_sum_pair`] compiled for AVX2 + FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn lit_sum_pair_wide(&self, r: usize, x: &[T]) -> [T; 2] {
        self.lit_sum_pair_with::<true>(r, x)
    }

    fn lit_sum(&self, r: usize, x: &[T]) -> T {
        self.lit_sum_with::<false>(r, x)
    }

    /// [`Self::lit_sum`] compiled for AVX2 + FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn lit_sum_wide(&self, r: usize, x: &[T]) -> T {
        self.lit_sum_with::<true>(r, x)
    }

    /// `os[i] = sum_r b_r[64 w + i] y[r]` for the 64 pixels of word `w`.
    #[inline(always)]
    fn spread_with<const FMA: bool>(&self, w: usize, os: &mut [T], y: &[T]) {
        os.fill(T::zero());
        if let Ok(o64) = <&mut [T; 64]>::try_from(&mut *os) {
            for (r, &yr) in y.iter().enumerate() {
                spread_word::<T, FMA>(o64, self.word(r, w), yr, &self.bytes);
            }
        } else {
            for (r, &yr) in y.iter().enumerate() {
                let bits = self.word(r, w);
                for (i, o) in os.iter_mut().enumerate() {
                    if (bits >> i) & 1 == 1 {
                        *o += yr;
                    }
                }
            }
        }
    }

    fn spread(&self, w: usize, os: &mut [T], y: &[T]) {
        self.spread_with::<false>(w, os, y)
    }

    /// [`Self::spread`] compiled for AVX2 + FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn spread_wide(&self, w: usize, os: &mut [T], y: &[T]) {
        self.spread_with::<true>(w, os, y)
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
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        self.forward_with(KernelPath::detect(), out, x)
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        self.adjoint_with(KernelPath::detect(), out, y)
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

impl<T: Scalar> SinglePixel<T> {
    /// `out = A x` through the kernels of `path`.
    fn forward_with(&self, path: KernelPath, out: &mut [T], x: &[T]) {
        // +-1 codes: sum_p (2 b - 1) x[p] = 2 sum_{b = 1} x[p] - sum_p x[p].
        let total: T = if self.signed() {
            x.iter().copied().sum()
        } else {
            T::zero()
        };
        let two = T::Real::from_f64_lossy(2.0);
        // Codes in pairs: both rows share every load of x (the kernel is load-bound).
        out.par_chunks_mut(2)
            .enumerate()
            .with_min_len(2)
            .for_each(|(pair, o)| {
                let r = 2 * pair;
                let lit = if o.len() == 2 {
                    dispatch!(path, self.lit_sum_pair / lit_sum_pair_wide(r, x))
                } else {
                    [
                        dispatch!(path, self.lit_sum / lit_sum_wide(r, x)),
                        T::zero(),
                    ]
                };
                for (o, l) in o.iter_mut().zip(lit) {
                    *o = if self.signed() {
                        l.scale(two) - total
                    } else {
                        l
                    };
                }
            });
    }

    /// `out = A^H y` through the kernels of `path`.
    fn adjoint_with(&self, path: KernelPath, out: &mut [T], y: &[T]) {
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
                dispatch!(path, self.spread / spread_wide(w, os, y));
                if self.signed() {
                    for o in os.iter_mut() {
                        *o = o.scale(two) - total;
                    }
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{random_vector, seeded_rng};

    /// The AVX2 + FMA kernels and the baseline ones, each asked for by name, give the same
    /// products (to rounding: FMA skips one rounding per multiply-add), so CPUs without AVX2 run
    /// tested code.
    #[test]
    fn wide_and_baseline_kernels_agree() {
        if crate::testing::skip_without_instructions(KernelPath::wide_available(), "AVX2 + FMA") {
            return;
        }
        let op = SinglePixel::<f32>::new([24, 40], 33, CodeKind::PlusMinusOne, 5, 1).unwrap();
        let x: Vec<f32> = random_vector(960, &mut seeded_rng(1));
        let y: Vec<f32> = random_vector(33, &mut seeded_rng(2));
        let run = |path: KernelPath| {
            let (mut f, mut a) = (vec![0.0; 33], vec![0.0; 960]);
            op.forward_with(path, &mut f, &x);
            op.adjoint_with(path, &mut a, &y);
            (f, a)
        };
        let ((fw, aw), (fb, ab)) = (run(KernelPath::Wide), run(KernelPath::Baseline));
        for (a, b) in fw.iter().zip(&fb).chain(aw.iter().zip(&ab)) {
            assert!((a - b).abs() <= 1e-4 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }
}
