use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// A rectangular window of an N-d array: `(C x)[i] = x[offset + i]` for `i` in the window.
///
/// Forward extracts the window (range = the window's shape), adjoint zero-pads it back into the
/// full array: `(C^T y)[j] = y[j - offset]` inside the window, `0` outside. `C C^T = I`.
#[derive(Debug, Clone)]
pub struct Crop<T: Scalar> {
    domain: Shape,
    range: Shape,
    offset: Vec<usize>,
    _scalar: std::marker::PhantomData<T>,
}

impl<T: Scalar> Crop<T> {
    /// The window of `window` dims starting at `offset` inside arrays of `domain`.
    ///
    /// # Errors
    /// When the ranks differ or the window does not fit inside the domain.
    pub fn new(
        domain: impl Into<Shape>,
        offset: &[usize],
        window: impl Into<Shape>,
    ) -> Result<Self, OperatorError> {
        let (domain, range) = (domain.into(), window.into());
        if domain.ndim() != range.ndim() || offset.len() != domain.ndim() {
            return Err(OperatorError::mismatch(
                "Crop: rank of the window vs the array",
                &range,
                &domain,
            ));
        }
        for a in 0..domain.ndim() {
            if offset[a] + range.dims()[a] > domain.dims()[a] {
                return Err(OperatorError::invalid(
                    "window",
                    format!("offset {offset:?} size {range}"),
                    format!("does not fit inside {domain}"),
                ));
            }
        }
        Ok(Crop {
            domain,
            range,
            offset: offset.to_vec(),
            _scalar: std::marker::PhantomData,
        })
    }

    /// The window's offset.
    pub fn offset(&self) -> &[usize] {
        &self.offset
    }

    /// Calls `f(window_flat_start, array_flat_start, len)` for every contiguous innermost run
    /// (no allocation: the multi-index of run `r` is decomposed on the fly).
    fn for_each_run(&self, mut f: impl FnMut(usize, usize, usize)) {
        let nd = self.range.ndim();
        if self.range.is_empty() {
            return;
        }
        let (dims, full) = (self.range.dims(), self.domain.dims());
        let inner = dims[nd - 1];
        let rows = self.range.len() / inner;
        for r in 0..rows {
            let (mut rest, mut start, mut stride) = (r, self.offset[nd - 1], full[nd - 1]);
            for a in (0..nd - 1).rev() {
                start += (self.offset[a] + rest % dims[a]) * stride;
                rest /= dims[a];
                stride *= full[a];
            }
            f(r * inner, start, inner);
        }
    }
}

impl<T: Scalar> LinearOperator<T> for Crop<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        self.for_each_run(|w, a, n| out[w..w + n].copy_from_slice(&x[a..a + n]));
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        out.fill(T::zero());
        self.for_each_run(|w, a, n| out[a..a + n].copy_from_slice(&y[w..w + n]));
    }
    fn name(&self) -> String {
        format!("Crop({} of {})", self.range, self.domain)
    }
}
