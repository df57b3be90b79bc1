use rayon::prelude::*;

use crate::{LinearOperator, OperatorError, Scalar, Shape};

/// Boundary rule of the forward difference `(D x)_i = x_{i+1} - x_i` along one axis of length `n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Boundary {
    /// Only the `n - 1` interior differences (the range is one shorter along the axis).
    Valid,
    /// `(D x)_{n-1} = 0`: zero flux, the discretisation used by Chambolle's TV.
    Neumann,
    /// `(D x)_{n-1} = x_0 - x_{n-1}`: wraps around (diagonalised by the FFT).
    Periodic,
    /// `x_n = 0`, so `(D x)_{n-1} = -x_{n-1}` (zero outside the array).
    Dirichlet,
}

/// Forward finite difference along one axis of a row-major array.
///
/// `(D x)_i = x_{i+1} - x_i` with the end row set by [`Boundary`]; the adjoint is the matching
/// negative backward difference, e.g. for `Neumann`
/// `(D^T y)_i = y_{i-1} [i >= 1] - y_i [i <= n-2]` and for `Periodic` `(D^T y)_i = y_{i-1 mod n} - y_i`.
#[derive(Debug, Clone)]
pub struct FiniteDifference {
    domain: Shape,
    range: Shape,
    axis: usize,
    boundary: Boundary,
}

impl FiniteDifference {
    /// Difference along `axis` of arrays of `shape`.
    pub fn new(
        shape: impl Into<Shape>,
        axis: usize,
        boundary: Boundary,
    ) -> Result<Self, OperatorError> {
        let domain = shape.into();
        if domain.is_empty() {
            // Found by tests/transform_sizes.rs: an empty shape built, then panicked in apply.
            return Err(OperatorError::invalid(
                "shape",
                &domain,
                "differences need at least one sample along every axis",
            ));
        }
        if axis >= domain.ndim() {
            return Err(OperatorError::invalid(
                "axis",
                axis,
                format!("not an axis of {domain}"),
            ));
        }
        let mut rdims = domain.dims().to_vec();
        if boundary == Boundary::Valid {
            if rdims[axis] < 2 {
                return Err(OperatorError::invalid(
                    "shape",
                    &domain,
                    format!("Valid differences need at least 2 samples along axis {axis}"),
                ));
            }
            rdims[axis] -= 1;
        }
        Ok(FiniteDifference {
            range: Shape::new(rdims),
            domain,
            axis,
            boundary,
        })
    }
    /// The differenced axis.
    pub fn axis(&self) -> usize {
        self.axis
    }
    /// The boundary rule.
    pub fn boundary(&self) -> Boundary {
        self.boundary
    }
}

/// `out (+)= D x` (`adjoint = false`) or `out (+)= D^T x` along `axis` of the domain `shape`.
///
/// Shared by [`FiniteDifference`] and the gradient. Parallel over lines (last axis) or over rows
/// of `inner` contiguous elements (other axes).
pub(crate) fn difference<T: Scalar>(
    out: &mut [T],
    x: &[T],
    shape: &Shape,
    axis: usize,
    boundary: Boundary,
    adjoint: bool,
    accumulate: bool,
) {
    let (_, n, inner) = shape.split_at_axis(axis);
    let (n_in, n_out) = match (boundary, adjoint) {
        (Boundary::Valid, false) => (n, n - 1),
        (Boundary::Valid, true) => (n - 1, n),
        _ => (n, n),
    };
    // Output sample i is `x[plus] - x[minus]` (either term may be absent).
    let rule = |i: usize| -> (Option<usize>, Option<usize>) {
        let periodic = boundary == Boundary::Periodic;
        if !adjoint {
            let plus = if i + 1 < n {
                Some(i + 1)
            } else {
                periodic.then_some(0)
            };
            let minus = (i + 1 < n || periodic || boundary == Boundary::Dirichlet).then_some(i);
            (plus, minus)
        } else {
            let plus = if i >= 1 {
                Some(i - 1)
            } else {
                periodic.then_some(n - 1)
            };
            let truncated = matches!(boundary, Boundary::Valid | Boundary::Neumann) && i + 1 == n;
            (plus, (!truncated).then_some(i))
        }
    };
    let store = |o: &mut T, v: T| {
        if accumulate {
            *o += v
        } else {
            *o = v
        }
    };
    let zero = T::zero();
    if inner == 1 {
        // Along the contiguous axis: the interior samples are one vectorisable difference of
        // shifted slices (`x[i + 1] - x[i]` forward, `x[i - 1] - x[i]` adjoint); the rule above
        // gives the one or two end samples.
        let value = |line: &[T], i: usize| {
            let (p, m) = rule(i);
            p.map_or(zero, |j| line[j]) - m.map_or(zero, |j| line[j])
        };
        out.par_chunks_mut(n_out)
            .zip(x.par_chunks(n_in))
            .with_min_len((1 << 13) / n_out.max(1) + 1)
            .for_each(|(o, line)| {
                let interior = if adjoint {
                    1..n_out.saturating_sub(1).max(1)
                } else {
                    0..n.saturating_sub(1)
                };
                let (lo, hi) = (interior.start.min(n_out), interior.end.min(n_out));
                for i in (0..lo).chain(hi.max(lo)..n_out) {
                    store(&mut o[i], value(line, i));
                }
                if lo < hi {
                    let (plus, minus) = if adjoint {
                        (&line[lo - 1..hi - 1], &line[lo..hi])
                    } else {
                        (&line[lo + 1..hi + 1], &line[lo..hi])
                    };
                    for ((oi, &a), &b) in o[lo..hi].iter_mut().zip(plus).zip(minus) {
                        store(oi, a - b);
                    }
                }
            });
    } else {
        out.par_chunks_mut(inner)
            .enumerate()
            .with_min_len((1 << 13) / inner + 1)
            .for_each(|(r, orow)| {
                let (blk, i) = (r / n_out, r % n_out);
                let base = blk * n_in * inner;
                let row = |j: usize| &x[base + j * inner..base + (j + 1) * inner];
                match rule(i) {
                    (Some(p), Some(m)) => {
                        for ((o, &a), &b) in orow.iter_mut().zip(row(p)).zip(row(m)) {
                            store(o, a - b);
                        }
                    }
                    (Some(p), None) => orow.iter_mut().zip(row(p)).for_each(|(o, &a)| store(o, a)),
                    (None, Some(m)) => orow.iter_mut().zip(row(m)).for_each(|(o, &b)| store(o, -b)),
                    (None, None) => orow.iter_mut().for_each(|o| store(o, zero)),
                }
            });
    }
}

impl<T: Scalar> LinearOperator<T> for FiniteDifference {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        difference(out, x, &self.domain, self.axis, self.boundary, false, false);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        difference(out, y, &self.domain, self.axis, self.boundary, true, false);
    }
    fn name(&self) -> String {
        format!("FiniteDifference(axis {}, {:?})", self.axis, self.boundary)
    }
}
