//! [`TimeGate`]: keep only the time bins that hold signal.

use rayon::prelude::*;

use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// Restriction of cubes `[.., nt]` to the time bins `bins` (strictly increasing):
/// `y[p, k] = x[p, bins[k]]`, adjoint `x[p, bins[k]] = y[p, k]` and zero elsewhere.
///
/// Modelling only the bins that hold signal shrinks every operator applied after it (a LetterN
/// snapshot has 299 non-zero bins of 1016).
#[derive(Debug, Clone)]
pub struct TimeGate<T: Scalar> {
    domain: Shape,
    range: Shape,
    bins: Vec<usize>,
    _scalar: std::marker::PhantomData<T>,
}

impl<T: Scalar> TimeGate<T> {
    /// Keep `bins` (strictly increasing, each below the last axis of `shape`).
    pub fn new(shape: impl Into<Shape>, bins: Vec<usize>) -> Result<Self, OperatorError> {
        let domain = shape.into();
        let nt = domain.dims().last().copied().unwrap_or(0);
        if bins.is_empty() {
            return Err(OperatorError::invalid("bins", "[]", "keeps nothing"));
        }
        if bins.windows(2).any(|w| w[0] >= w[1]) || bins.last().is_some_and(|&b| b >= nt) {
            return Err(OperatorError::invalid(
                "bins",
                format!("{:?}..", &bins[..bins.len().min(8)]),
                format!("must be strictly increasing and below {nt}"),
            ));
        }
        let mut dims = domain.dims().to_vec();
        if let Some(last) = dims.last_mut() {
            *last = bins.len();
        }
        Ok(TimeGate {
            range: Shape::new(dims),
            domain,
            bins,
            _scalar: std::marker::PhantomData,
        })
    }

    /// Keep the window `start..end` of bins.
    pub fn window(
        shape: impl Into<Shape>,
        start: usize,
        end: usize,
    ) -> Result<Self, OperatorError> {
        TimeGate::new(shape, (start..end).collect())
    }

    /// Keep the bins where some pixel of `cube` (shape `shape`) exceeds `threshold` times the
    /// cube's largest magnitude (`threshold = 0` keeps every bin that is not identically zero).
    pub fn from_signal(
        shape: impl Into<Shape>,
        cube: &[T],
        threshold: f64,
    ) -> Result<Self, OperatorError> {
        let shape = shape.into();
        if cube.len() != shape.len() {
            return Err(OperatorError::mismatch(
                "TimeGate::from_signal: cube length vs shape",
                &Shape::vector(cube.len()),
                &shape,
            ));
        }
        if !(0.0..=1.0).contains(&threshold) {
            return Err(OperatorError::invalid(
                "threshold",
                threshold,
                "must lie in [0, 1]",
            ));
        }
        let nt = shape.dims().last().copied().unwrap_or(0);
        if nt == 0 {
            return Err(OperatorError::invalid("shape", &shape, "has no time bins"));
        }
        let mut peak = vec![0.0f64; nt];
        for row in cube.chunks(nt) {
            for (p, v) in peak.iter_mut().zip(row) {
                let m = v.modulus().to_f64_lossy();
                if m.is_nan() {
                    return Err(OperatorError::invalid("cube", "NaN", "must be finite"));
                }
                *p = p.max(m);
            }
        }
        let max = peak.iter().cloned().fold(0.0, f64::max);
        let bins = (0..nt)
            .filter(|&t| peak[t] > threshold * max && peak[t] > 0.0)
            .collect();
        TimeGate::new(shape, bins)
    }

    /// The kept bins.
    pub fn bins(&self) -> &[usize] {
        &self.bins
    }
}

impl<T: Scalar> LinearOperator<T> for TimeGate<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        let (nt, nk) = (self.domain.dims()[self.domain.ndim() - 1], self.bins.len());
        out.par_chunks_mut(nk)
            .zip(x.par_chunks(nt))
            .with_min_len((1 << 14) / nt + 1)
            .for_each(|(o, x)| {
                for (o, &b) in o.iter_mut().zip(&self.bins) {
                    *o = x[b];
                }
            });
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        let (nt, nk) = (self.domain.dims()[self.domain.ndim() - 1], self.bins.len());
        out.par_chunks_mut(nt)
            .zip(y.par_chunks(nk))
            .with_min_len((1 << 14) / nt + 1)
            .for_each(|(o, y)| {
                o.fill(T::zero());
                for (&v, &b) in y.iter().zip(&self.bins) {
                    o[b] = v;
                }
            });
    }
    fn name(&self) -> String {
        format!("TimeGate[{} of {}]", self.bins.len(), self.domain)
    }
}
