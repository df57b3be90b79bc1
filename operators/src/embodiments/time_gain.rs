//! [`TimeGain`]: time-gain compensation of `(x, y, t)` cubes.

use num_traits::Zero;
use rayon::prelude::*;

use crate::physics::SPEED_OF_LIGHT;
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// A per-time-bin gain on cubes whose last axis is time: `y[p, t] = g[t] x[p, t]`.
///
/// Real gains make it self-adjoint (`A^H = A`). Time-gain compensation offsets the `1/r^2` fall-off
/// of light returning from range `r`: [`TimeGain::range_power`] sets
/// `g[t] = r_t^q`, `r_t = c (t dt - t_0) / 2` (the one-way range of bin `t` for a round trip, time
/// zero `t_0`), and `g = 0` before time zero. `q = 2` compensates a point target, `q = 4` the two
/// diffuse bounces of NLOS.
#[derive(Debug, Clone)]
pub struct TimeGain<T: Scalar> {
    shape: Shape,
    gains: Vec<T::Real>,
}

impl<T: Scalar> TimeGain<T> {
    /// Gains `gains` (one per bin of the last axis of `shape`, finite and non-negative).
    pub fn new(shape: impl Into<Shape>, gains: &[f64]) -> Result<Self, OperatorError> {
        let shape = shape.into();
        let nt = shape.dims().last().copied().unwrap_or(0);
        if gains.len() != nt || nt == 0 {
            return Err(OperatorError::mismatch(
                "TimeGain: gains vs the time axis of the cube",
                &Shape::vector(gains.len()),
                &shape,
            ));
        }
        if let Some(g) = gains.iter().find(|g| !(g.is_finite() && **g >= 0.0)) {
            return Err(OperatorError::invalid(
                "gain",
                g,
                "must be finite and non-negative",
            ));
        }
        Ok(TimeGain {
            shape,
            gains: gains.iter().map(|&g| T::Real::from_f64_lossy(g)).collect(),
        })
    }

    /// `g[t] = (c (t dt - t_0) / 2)^power` metres^power (zero before `t_0`), for bins of `dt`
    /// seconds.
    pub fn range_power(
        shape: impl Into<Shape>,
        dt: f64,
        t_zero: f64,
        power: f64,
    ) -> Result<Self, OperatorError> {
        let shape = shape.into();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(OperatorError::invalid(
                "dt",
                dt,
                "must be positive and finite",
            ));
        }
        if !t_zero.is_finite() || !power.is_finite() {
            return Err(OperatorError::invalid(
                "t_zero / power",
                format!("{t_zero} / {power}"),
                "must be finite",
            ));
        }
        let nt = shape.dims().last().copied().unwrap_or(0);
        let gains: Vec<f64> = (0..nt)
            .map(|t| {
                let r = SPEED_OF_LIGHT * (t as f64 * dt - t_zero) / 2.0;
                if r > 0.0 {
                    r.powf(power)
                } else {
                    0.0
                }
            })
            .collect();
        TimeGain::new(shape, &gains)
    }

    /// The gains, one per time bin.
    pub fn gains(&self) -> &[T::Real] {
        &self.gains
    }
}

impl<T: Scalar> LinearOperator<T> for TimeGain<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        let nt = self.gains.len();
        out.par_chunks_mut(nt)
            .zip(x.par_chunks(nt))
            .with_min_len((1 << 14) / nt + 1)
            .for_each(|(o, x)| {
                for ((o, &v), &g) in o.iter_mut().zip(x).zip(&self.gains) {
                    *o = if g.is_zero() { T::zero() } else { v.scale(g) };
                }
            });
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.apply(out, y, scratch)
    }
    fn name(&self) -> String {
        format!("TimeGain[{}]", self.gains.len())
    }
}
