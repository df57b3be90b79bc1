//! The separable 2-D block transforms of BM3D, the Haar transform along a group, and the
//! Kaiser aggregation window.

use crate::PriorError;

/// The 2-D transform applied to every block of a group (separably, rows then columns).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlockTransformKind {
    /// The biorthogonal spline wavelet bior1.5, fully decomposed over an 8-point block with
    /// periodic extension: the hard-thresholding transform of the 'np' profile. Tabulated for
    /// 8 x 8 blocks only; its rows are not unit-norm, and the thresholds account for that.
    Bior15,
    /// The orthonormal DCT-II: the Wiener transform of the 'np' profile; any block size.
    Dct,
}

/// The bior1.5 analysis matrix for 8 samples (row `i` is basis function `i`), as tabulated in
/// the BM3D reference implementation (Dabov et al. 2007; Makinen et al. 2020): the level-3
/// periodized decomposition [cA3, cD3, cD2 (2), cD1 (4)]. Rows 0-3 are tabulated here; the
/// four finest-scale rows are the Haar differences of sample pairs (see [`bior15_8`]).
const BIOR15_COARSE_ROWS: [[f64; 8]; 4] = [
    [0.343550200747110; 8],
    [
        -0.225454819240296,
        -0.461645582253923,
        -0.461645582253923,
        -0.225454819240296,
        0.225454819240296,
        0.461645582253923,
        0.461645582253923,
        0.225454819240296,
    ],
    [
        0.569359398342840,
        0.402347308162280,
        -0.402347308162280,
        -0.569359398342840,
        -0.083506045090280,
        0.083506045090280,
        -0.083506045090280,
        0.083506045090280,
    ],
    [
        -0.083506045090280,
        0.083506045090280,
        -0.083506045090280,
        0.083506045090280,
        0.569359398342840,
        0.402347308162280,
        -0.402347308162280,
        -0.569359398342840,
    ],
];

/// The full bior1.5 8-point analysis matrix, row-major: the tabulated coarse rows, then row
/// `4 + k` = `(e_{2k} - e_{2k+1}) / sqrt(2)`.
fn bior15_8() -> Vec<f64> {
    let mut m: Vec<f64> = BIOR15_COARSE_ROWS.iter().flatten().copied().collect();
    for k in 0..4 {
        let mut row = [0.0; 8];
        row[2 * k] = std::f64::consts::FRAC_1_SQRT_2;
        row[2 * k + 1] = -std::f64::consts::FRAC_1_SQRT_2;
        m.extend(row);
    }
    m
}

/// A separable `n x n` block transform `C = F B F^T` with its exact inverse `B = G C G^T`,
/// `G = F^{-1}`, and the noise standard deviation of every coefficient under unit white noise,
/// `||f_i|| ||f_j||`.
#[derive(Debug, Clone)]
pub(crate) struct BlockTransform {
    n: usize,
    forward: Vec<f32>,
    inverse: Vec<f32>,
    coefficient_std: Vec<f32>,
}

impl BlockTransform {
    /// The transform of `kind` for `n x n` blocks.
    pub(crate) fn new(kind: BlockTransformKind, n: usize) -> Result<Self, PriorError> {
        let matrix: Vec<f64> = match kind {
            BlockTransformKind::Bior15 if n == 8 => bior15_8(),
            BlockTransformKind::Bior15 => {
                return Err(PriorError::invalid(
                    "block_size",
                    n,
                    "the bior1.5 block transform is tabulated for 8 x 8 blocks; use Dct",
                ))
            }
            BlockTransformKind::Dct => dct_matrix(n),
        };
        let inverse = invert(&matrix, n).ok_or_else(|| {
            PriorError::invalid("block_transform", format!("{kind:?}"), "singular")
        })?;
        let norms: Vec<f64> = (0..n)
            .map(|i| {
                matrix[i * n..(i + 1) * n]
                    .iter()
                    .map(|v| v * v)
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        let coefficient_std = (0..n * n)
            .map(|k| (norms[k / n] * norms[k % n]) as f32)
            .collect();
        Ok(BlockTransform {
            n,
            forward: matrix.iter().map(|&v| v as f32).collect(),
            inverse: inverse.iter().map(|&v| v as f32).collect(),
            coefficient_std,
        })
    }

    /// The standard deviation of coefficient `(i, j)` (flat index `i n + j`) under unit white noise.
    pub(crate) fn coefficient_std(&self) -> &[f32] {
        &self.coefficient_std
    }

    /// `out = F B F^T` for the block of `data` whose top-left sample is `origin` (row stride
    /// `stride`); `tmp` holds `n * n` values.
    pub(crate) fn forward(
        &self,
        data: &[f32],
        origin: usize,
        stride: usize,
        out: &mut [f32],
        tmp: &mut [f32],
    ) {
        let n = self.n;
        // tmp[r][j] = sum_k B[r][k] F[j][k]
        for r in 0..n {
            let row = &data[origin + r * stride..origin + r * stride + n];
            for j in 0..n {
                let f = &self.forward[j * n..(j + 1) * n];
                tmp[r * n + j] = row.iter().zip(f).map(|(a, b)| a * b).sum();
            }
        }
        left_multiply(&self.forward, tmp, out, n);
    }

    /// `out = G C G^T` (the inverse transform of coefficients `c`); `tmp` holds `n * n` values.
    pub(crate) fn inverse(&self, c: &[f32], out: &mut [f32], tmp: &mut [f32]) {
        let n = self.n;
        // tmp = G C, then out = tmp G^T.
        left_multiply(&self.inverse, c, tmp, n);
        for r in 0..n {
            for j in 0..n {
                let g = &self.inverse[j * n..(j + 1) * n];
                out[r * n + j] = tmp[r * n..(r + 1) * n]
                    .iter()
                    .zip(g)
                    .map(|(a, b)| a * b)
                    .sum();
            }
        }
    }
}

/// `out = M X` for `n x n` row-major matrices, written as row updates so it vectorises.
fn left_multiply(m: &[f32], x: &[f32], out: &mut [f32], n: usize) {
    for i in 0..n {
        let dst = &mut out[i * n..(i + 1) * n];
        dst.fill(0.0);
        for k in 0..n {
            let w = m[i * n + k];
            if w != 0.0 {
                for (d, &v) in dst.iter_mut().zip(&x[k * n..(k + 1) * n]) {
                    *d += w * v;
                }
            }
        }
    }
}

/// The orthonormal DCT-II matrix: `F[i][k] = c_i cos(pi (2k + 1) i / (2n))`,
/// `c_0 = sqrt(1/n)`, `c_i = sqrt(2/n)`.
fn dct_matrix(n: usize) -> Vec<f64> {
    let mut m = vec![0.0; n * n];
    for i in 0..n {
        let c = if i == 0 {
            (1.0 / n as f64).sqrt()
        } else {
            (2.0 / n as f64).sqrt()
        };
        for k in 0..n {
            m[i * n + k] =
                c * (std::f64::consts::PI * (2 * k + 1) as f64 * i as f64 / (2 * n) as f64).cos();
        }
    }
    m
}

/// Gauss-Jordan inverse with partial pivoting; `None` if singular.
fn invert(a: &[f64], n: usize) -> Option<Vec<f64>> {
    let mut m = a.to_vec();
    let mut inv: Vec<f64> = (0..n * n)
        .map(|k| if k / n == k % n { 1.0 } else { 0.0 })
        .collect();
    for col in 0..n {
        let pivot =
            (col..n).max_by(|&p, &q| m[p * n + col].abs().total_cmp(&m[q * n + col].abs()))?;
        if m[pivot * n + col].abs() < 1e-12 {
            return None;
        }
        for k in 0..n {
            m.swap(col * n + k, pivot * n + k);
            inv.swap(col * n + k, pivot * n + k);
        }
        let d = m[col * n + col];
        for k in 0..n {
            m[col * n + k] /= d;
            inv[col * n + k] /= d;
        }
        for r in 0..n {
            if r != col {
                let f = m[r * n + col];
                if f != 0.0 {
                    for k in 0..n {
                        m[r * n + k] -= f * m[col * n + k];
                        inv[r * n + k] -= f * inv[col * n + k];
                    }
                }
            }
        }
    }
    Some(inv)
}

/// The orthonormal Haar transform along a group of `len` (a power of two) coefficient vectors
/// of `width` values each, in place (`group[k * width + c]`), fully decomposed: after it, index 0
/// holds the group mean times `sqrt(len)`.
pub(crate) fn haar_forward(group: &mut [f32], len: usize, width: usize, tmp: &mut [f32]) {
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let mut half_len = len;
    while half_len > 1 {
        let h = half_len / 2;
        tmp[..half_len * width].copy_from_slice(&group[..half_len * width]);
        for k in 0..h {
            let (a, b) = (2 * k * width, (2 * k + 1) * width);
            for c in 0..width {
                let (x, y) = (tmp[a + c], tmp[b + c]);
                group[k * width + c] = s * (x + y);
                group[(h + k) * width + c] = s * (x - y);
            }
        }
        half_len = h;
    }
}

/// The inverse of [`haar_forward`].
pub(crate) fn haar_inverse(group: &mut [f32], len: usize, width: usize, tmp: &mut [f32]) {
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let mut half_len = 2;
    while half_len <= len {
        let h = half_len / 2;
        tmp[..half_len * width].copy_from_slice(&group[..half_len * width]);
        for k in 0..h {
            for c in 0..width {
                let (a, d) = (tmp[k * width + c], tmp[(h + k) * width + c]);
                group[2 * k * width + c] = s * (a + d);
                group[(2 * k + 1) * width + c] = s * (a - d);
            }
        }
        half_len *= 2;
    }
}

/// The 2-D Kaiser window `w(r) w(c)` with `w(k) = I0(beta sqrt(1 - (2k/(n-1) - 1)^2)) / I0(beta)`
/// (numpy's `kaiser(n, beta)`).
pub(crate) fn kaiser_window(n: usize, beta: f64) -> Vec<f32> {
    let w: Vec<f64> = (0..n)
        .map(|k| {
            if n == 1 {
                1.0
            } else {
                let t = 2.0 * k as f64 / (n - 1) as f64 - 1.0;
                bessel_i0(beta * (1.0 - t * t).max(0.0).sqrt()) / bessel_i0(beta)
            }
        })
        .collect();
    (0..n * n).map(|k| (w[k / n] * w[k % n]) as f32).collect()
}

/// The modified Bessel function `I0(x) = sum_k ((x/2)^k / k!)^2`, summed to convergence.
fn bessel_i0(x: f64) -> f64 {
    let q = x * x / 4.0;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    fn roundtrip_error(kind: BlockTransformKind, n: usize) -> f32 {
        let t = BlockTransform::new(kind, n).unwrap();
        let block: Vec<f32> = (0..n * n).map(|k| ((k * 37) % 11) as f32 - 5.0).collect();
        let (mut c, mut back, mut tmp) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
        t.forward(&block, 0, n, &mut c, &mut tmp);
        t.inverse(&c, &mut back, &mut tmp);
        block
            .iter()
            .zip(&back)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f32::max)
    }

    #[test]
    fn block_transforms_invert_exactly() {
        assert!(roundtrip_error(BlockTransformKind::Bior15, 8) < 1e-5);
        for n in [1, 4, 7, 8, 16] {
            assert!(
                roundtrip_error(BlockTransformKind::Dct, n) < 1e-5,
                "dct {n}"
            );
        }
        assert!(BlockTransform::new(BlockTransformKind::Bior15, 4).is_err());
    }

    #[test]
    fn dct_coefficients_have_unit_noise_and_bior_does_not() {
        let dct = BlockTransform::new(BlockTransformKind::Dct, 8).unwrap();
        assert!(dct
            .coefficient_std()
            .iter()
            .all(|&s| (s - 1.0).abs() < 1e-6));
        let bior = BlockTransform::new(BlockTransformKind::Bior15, 8).unwrap();
        // Row 0 of bior1.5 has norm sqrt(8) * 0.34355 = 0.9717.
        assert!((bior.coefficient_std()[0] - 0.9717 * 0.9717).abs() < 1e-3);
    }

    #[test]
    fn haar_along_group_is_orthonormal_and_inverts() {
        for len in [1, 2, 4, 16, 32] {
            let width = 3;
            let x: Vec<f32> = (0..len * width).map(|k| (k as f32 * 0.7).sin()).collect();
            let mut g = x.clone();
            let mut tmp = vec![0.0; len * width];
            haar_forward(&mut g, len, width, &mut tmp);
            let e0: f32 = x.iter().map(|v| v * v).sum();
            let e1: f32 = g.iter().map(|v| v * v).sum();
            assert!((e0 - e1).abs() < 1e-4 * e0.max(1.0), "energy, len {len}");
            // Index 0 of each column is sqrt(len) times the column mean.
            let mean0: f32 = (0..len).map(|k| x[k * width]).sum::<f32>() / len as f32;
            assert!((g[0] - mean0 * (len as f32).sqrt()).abs() < 1e-5);
            haar_inverse(&mut g, len, width, &mut tmp);
            for (a, b) in x.iter().zip(&g) {
                assert!((a - b).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn kaiser_window_matches_numpy() {
        // numpy.kaiser(8, 2.0) = [0.43868, 0.68132, 0.87684, 0.98582, 0.98582, 0.87684, ...]
        // (the 'np' profile's tabulated 2-D window is its outer product rounded to 4 digits).
        let w = kaiser_window(8, 2.0);
        let np = [0.43868, 0.68132, 0.87684, 0.98582];
        for (k, &v) in np.iter().enumerate() {
            assert!((w[k * 8 + k] - v * v).abs() < 2e-5, "k {k}");
        }
        assert!((w[0] - 0.1924).abs() < 1e-4 && (w[3 * 8 + 3] - 0.9718).abs() < 1e-4);
    }
}
