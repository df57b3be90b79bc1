//! [`MpiScalar`]: the scalars that cross ranks.

use clip_operators::{Complex, Scalar};
use mpi::traits::Equivalence;

/// A [`Scalar`] with an MPI datatype (`f32`, `f64`, `Complex<f32>`, `Complex<f64>`, as
/// `MPI_FLOAT`, `MPI_DOUBLE` and the C complex types), summed by `MPI_SUM`.
pub trait MpiScalar: Scalar + Equivalence {}

impl MpiScalar for f32 {}
impl MpiScalar for f64 {}
impl MpiScalar for Complex<f32> {}
impl MpiScalar for Complex<f64> {}
