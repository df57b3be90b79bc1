//! [`HadamardPatterns`]: single-pixel measurements with Walsh-Hadamard patterns through the fast
//! Walsh-Hadamard transform ([`fwht`]).

use rayon::prelude::*;

use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// In-place unnormalised fast Walsh-Hadamard transform of a power-of-two length `N`:
/// `data <- H_N data` with the Sylvester matrix `H_N[i, j] = (-1)^popcount(i & j)` (so
/// `H_N^T = H_N` and `H_N H_N = N I`). `N log2 N` additions.
///
/// # Panics
/// When the length is not a power of two (zero is allowed and does nothing).
pub fn fwht<T: Scalar>(data: &mut [T]) {
    let n = data.len();
    if n == 0 {
        return;
    }
    assert!(
        n.is_power_of_two(),
        "fwht needs a power-of-two length, got {n}"
    );
    let mut h = 1;
    while h < n {
        // Blocks of 2h: (a, b) <- (a + b, a - b) for the two halves. Large blocks run in parallel.
        let butterfly = |block: &mut [T]| {
            let (lo, hi) = block.split_at_mut(h);
            for (a, b) in lo.iter_mut().zip(hi.iter_mut()) {
                let (u, v) = (*a, *b);
                *a = u + v;
                *b = u - v;
            }
        };
        if n >= 1 << 15 {
            data.par_chunks_mut(2 * h)
                .with_min_len((1 << 13) / (2 * h) + 1)
                .for_each(butterfly);
        } else {
            data.chunks_mut(2 * h).for_each(butterfly);
        }
        h *= 2;
    }
}

/// Single-pixel measurements with selected rows of the Sylvester-Hadamard matrix (`+-1` patterns)
/// over an `ny x nx` image zero-padded to `N = next_power_of_two(ny nx)` pixels:
///
/// ```text
/// forward  y[r] = (H_N pad(x))[rows[r]]          adjoint  x = crop(H_N scatter_rows(y))
/// ```
///
/// Both run one [`fwht`] (`O(N log N)` instead of `O(m N)`), exactly the transpose of each other
/// because `H_N` is symmetric. All `N` rows make a complete, orthogonal basis (`H^T H = N I`).
#[derive(Debug, Clone)]
pub struct HadamardPatterns<T: Scalar> {
    shape: Shape,
    range: Shape,
    rows: Vec<usize>,
    padded: usize,
    _scalar: std::marker::PhantomData<T>,
}

impl<T: Scalar> HadamardPatterns<T> {
    /// The patterns `rows` (each below `next_power_of_two(ny nx)`) over `image = [ny, nx]`.
    pub fn new(image: [usize; 2], rows: Vec<usize>) -> Result<Self, OperatorError> {
        let n = image[0] * image[1];
        if n == 0 {
            return Err(OperatorError::invalid(
                "image shape",
                format!("{image:?}"),
                "needs at least one pixel",
            ));
        }
        if rows.is_empty() {
            return Err(OperatorError::invalid(
                "rows",
                "[]",
                "needs at least one pattern",
            ));
        }
        let padded = n.next_power_of_two();
        if let Some(r) = rows.iter().find(|&&r| r >= padded) {
            return Err(OperatorError::invalid(
                "row",
                r,
                format!("must be below the padded size {padded}"),
            ));
        }
        Ok(HadamardPatterns {
            shape: Shape::new(image),
            range: Shape::vector(rows.len()),
            rows,
            padded,
            _scalar: std::marker::PhantomData,
        })
    }

    /// The first `m` rows in natural (Sylvester) order.
    pub fn first(image: [usize; 2], m: usize) -> Result<Self, OperatorError> {
        HadamardPatterns::new(image, (0..m).collect())
    }

    /// The selected rows.
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }

    /// The padded transform length `N`.
    pub fn padded_len(&self) -> usize {
        self.padded
    }
}

impl<T: Scalar> LinearOperator<T> for HadamardPatterns<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn scratch_len(&self) -> usize {
        self.padded
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        let buf = &mut scratch[..self.padded];
        buf[..x.len()].copy_from_slice(x);
        buf[x.len()..].fill(T::zero());
        fwht(buf);
        for (o, &r) in out.iter_mut().zip(&self.rows) {
            *o = buf[r];
        }
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        let buf = &mut scratch[..self.padded];
        buf.fill(T::zero());
        for (&v, &r) in y.iter().zip(&self.rows) {
            buf[r] += v;
        }
        fwht(buf);
        out.copy_from_slice(&buf[..out.len()]);
    }
    fn name(&self) -> String {
        format!("HadamardPatterns[{} of {}]", self.rows.len(), self.padded)
    }
}
