//! Helpers shared by the solver tests: random dense operators, relative errors, dense
//! reference solutions and the small problems several solvers are checked on.
#![allow(dead_code)]

use clip_operators::algebra::{Dense, Identity};
use clip_operators::analysis::to_dense;
use clip_operators::testing::{random_vector, seeded_rng};
use clip_operators::transforms::{Wavelet, WaveletTransform};
use clip_operators::{LinearOperator, Scalar};
use clip_priors::PriorResult;
use clip_priors::{GroupL21, Prox, TotalVariation};
use clip_solvers::*;
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;

pub fn dense_random<T: Scalar + faer::traits::ComplexField>(
    rows: usize,
    cols: usize,
    seed: u64,
) -> Dense<T> {
    let mut rng = seeded_rng(seed);
    let v: Vec<T> = random_vector(rows * cols, &mut rng);
    Dense::from_row_major(rows, cols, &v).unwrap()
}

pub fn rel_err<T: Scalar>(a: &[T], b: &[T]) -> f64 {
    let d: f64 = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| (x - y).to_c64().norm_sqr())
        .sum();
    let n: f64 = b.iter().map(|&y| y.to_c64().norm_sqr()).sum();
    (d / n.max(1e-300)).sqrt()
}

pub fn qr_solution<T: Scalar + faer::traits::ComplexField>(a: &Dense<T>, y: &[T]) -> Vec<T> {
    let rhs = Mat::from_fn(y.len(), 1, |i, _| y[i]);
    let x = a.matrix().qr().solve_lstsq(&rhs);
    (0..x.nrows()).map(|i| x[(i, 0)]).collect()
}

/// `A^H A + shift I` from a random dense `A`: Hermitian positive definite.
pub fn spd<T: Scalar + faer::traits::ComplexField>(
    n: usize,
    seed: u64,
    shift: f64,
) -> (Dense<T>, Mat<T>) {
    let a: Dense<T> = dense_random(n + 5, n, seed);
    let id = Identity::new([n]);
    let normal =
        NormalSystem::new(Some((&a as &dyn LinearOperator<T>, 1.0)), vec![&id], shift).unwrap();
    let m = to_dense(&normal);
    (Dense::new(m.clone()), m)
}

/// An orthogonal operator: a 2-level db2 wavelet transform on 16 x 16.
pub fn orthogonal() -> WaveletTransform<f64> {
    WaveletTransform::new([16, 16], Wavelet::Db2, 2).unwrap()
}

/// The indicator of `{p : |p_i|_2 <= 1}` (its prox is the group projection): the constraint of the
/// TV dual.
#[derive(Debug)]
pub struct UnitGroupBall(pub GroupL21);

impl Prox<f64> for UnitGroupBall {
    fn value_unchecked(&self, _x: &[f64]) -> PriorResult<f64> {
        Ok(0.0)
    }
    fn prox_unchecked(&self, out: &mut [f64], x: &[f64], _tau: f64) -> PriorResult {
        self.0.prox_conjugate(out, x, 1.0)
    }
}

pub fn tv_problem() -> (Vec<f64>, [usize; 2], f64) {
    let shape = [12, 14];
    let b: Vec<f64> = (0..168)
        .map(|i| {
            let (r, c) = (i / 14, i % 14);
            let step = if r > 5 && c > 4 { 1.0 } else { 0.0 };
            step + 0.2 * ((i * 7919 % 97) as f64 / 97.0 - 0.5)
        })
        .collect();
    (b, shape, 0.15)
}

/// `lambda h` from `h` (a test helper: the prox step scales).
#[derive(Debug)]
pub struct ScaledProx<'a>(pub &'a TotalVariation, pub f64);
impl Prox<f64> for ScaledProx<'_> {
    fn value_unchecked(&self, x: &[f64]) -> PriorResult<f64> {
        Ok(self.1 * self.0.value(x)?)
    }
    fn prox_unchecked(&self, out: &mut [f64], x: &[f64], tau: f64) -> PriorResult {
        self.0.prox(out, x, tau * self.1)
    }
}
