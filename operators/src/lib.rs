//! # clip operators
//!
//! Matrix-free linear operators with exact adjoints for computational imaging: the
//! [`LinearOperator`] trait (real and complex, f32 and f64), a lazy [`algebra`] of composites,
//! [`transforms`] (FFT, FFT convolution, finite differences, orthogonal wavelets), the CLIP camera
//! [`embodiments`] (lenslets, single-pixel codes, diffusers, camera arrays, per-view shears, the
//! refocus and light-field models, time-of-flight operators on `(x, y, t)` cubes), [`analysis`]
//! (operator norms, dense matrices, condition numbers), seeded generators ([`random`]), the
//! [`catalogue`] of every built-in operator, and a verification kit (`testing`, feature
//! `testing`: dot tests, full operator checks, random vectors; proptest strategies with the feature
//! `proptest`) that any new camera embodiment gets for free.
//!
//! Implementors write the kernels (`apply_unchecked`, `apply_adjoint_unchecked`); the public
//! `apply`/`apply_adjoint` and their batched forms are provided by the trait and check every length
//! first (see [`LinearOperator`]).
//!
//! ```
//! use std::sync::Arc;
//! use clip_operators::{algebra::{Compose, Diagonal}, transforms::{Boundary, Gradient}, LinearOperator};
//! // TV-style analysis operator of a weighted 8 x 8 image: grad(w .* x)
//! let w = Diagonal::new(vec![2.0f64; 64], [8, 8]).unwrap();
//! let g = Gradient::new([8, 8], Boundary::Neumann).unwrap();
//! let op = Compose::new(Arc::new(g), Arc::new(w)).unwrap();
//! assert_eq!(op.range().dims(), &[2, 8, 8]);
//! let y = op.apply_alloc(&vec![1.0; 64]);
//! assert!(y.iter().all(|&v| v == 0.0)); // constant image: zero gradient
//! ```

#![warn(missing_docs)]

pub mod algebra;
pub mod analysis;
mod batch;
mod bin_sharing;
pub mod catalogue;
pub mod embodiments;
mod error;
mod layout;
pub mod named_variants;
mod operator;
pub mod physics;
mod prefetch;
pub mod random;
mod scalar;
mod shape;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
pub mod transforms;
mod vector_space;

pub use bin_sharing::{BinSharing, WholeCube};
pub use error::{LengthError, OperatorError, ParameterError};
pub use num_complex::Complex;
pub use operator::{short_type_name, LinearOperator, SharedOperator};
pub use scalar::{
    axpy, copy_parallel, distance_f64, for_each_chunk_mut, inner_c64, norm_f64, norm_sq_f64,
    real_inner_f64, reduce_blocks_f64, LaneSum, RealScalar, Scalar, PARALLEL_MIN_LEN,
    REDUCTION_BLOCKS, SUM_LANES,
};
pub use shape::Shape;
pub use vector_space::{LocalSpace, VectorSpace};
