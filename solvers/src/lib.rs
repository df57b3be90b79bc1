//! # clip solvers
//!
//! Reconstruction algorithms over the [`operators`] and [`priors`] of clip, each with a
//! `XxxParams` (with `Default`), a `XxxInfo` (iterations, stop reason, history) and typed errors:
//!
//! | solver | problem |
//! |---|---|
//! | [`cg`] | `M x = b`, `M` Hermitian positive definite (optional preconditioner) |
//! | [`cgls`] | `min ||A x - y||^2 + lambda ||x||^2` |
//! | [`fista`] | `min f(x) + h(x)`, `f` smooth ([`LeastSquares`]), `h` with a prox |
//! | [`pdhg`] | `min f(x) + g(K x)` (Chambolle-Pock) |
//! | [`admm`] | `min w/2 ||A x - y||^2 + sum_i g_i(K_i x)` with a pluggable [`XUpdate`] |
//! | [`red`] | regularisation by denoising, fixed-point or steepest descent |
//! | [`PlugAndPlay`] | a denoiser as the prox of [`fista`] or [`admm`] |
//!
//! Data terms: [`LeastSquares`] (smooth), [`L2Data`] and [`L1Data`] (`||F h - f||_1`, the
//! published CLIP objective) as proxes for splitting. Every solver takes `x` as its warm start,
//! records a history into a [`Monitor`] (objective, residuals, time, error against a reference),
//! calls the monitor's observer after every iteration, honours a tolerance and an iteration cap,
//! and never returns a NaN image: non-finite iterates are [`SolverError::Diverged`].
//!
//! ```
//! use operators::algebra::Diagonal;
//! use priors::L1Norm;
//! use solvers::{fista, FistaParams, LeastSquares, Monitor};
//! // LASSO with A = I: the solution is the soft threshold of y.
//! let a = Diagonal::new(vec![1.0f64; 4], [4]).unwrap();
//! let y = [3.0, -0.2, 0.5, -2.0];
//! let f = LeastSquares::new(&a, &y).unwrap();
//! let mut x = vec![0.0; 4];
//! let info = fista(&f, &L1Norm::new(0.5).unwrap(), &mut x, &FistaParams::default(), &mut Monitor::new()).unwrap();
//! assert!(info.summary.converged());
//! for (xi, want) in x.iter().zip([2.5, 0.0, 0.0, -1.5]) {
//!     assert!((xi - want).abs() < 1e-6);
//! }
//! ```

#![warn(missing_docs)]

mod admm;
mod cg;
mod cgls;
mod data_term;
mod error;
mod fista;
mod least_squares;
mod monitor;
mod normal_system;
mod pdhg;
mod plug_and_play;
mod red;
mod separable_sum;
mod vector;
mod x_update;

pub use admm::{admm, AdmmInfo, AdmmParams, AdmmTerm};
pub use cg::{cg, CgInfo, CgParams};
pub use cgls::{cgls, CglsInfo, CglsParams};
pub use data_term::{L1Data, L2Data};
pub use error::{AdmmError, CgError, CglsError, FistaError, PdhgError, RedError, SolverError};
pub use fista::{fista, FistaInfo, FistaParams, Restart};
pub use least_squares::{LeastSquares, Smooth};
pub use monitor::{IterationRecord, Monitor, Observer, SolveSummary, StopReason};
pub use normal_system::NormalSystem;
pub use operators;
pub use pdhg::{pdhg, PdhgInfo, PdhgParams};
pub use plug_and_play::PlugAndPlay;
pub use priors;
pub use red::{red, RedInfo, RedParams, RedVariant};
pub use separable_sum::SeparableSum;
pub use x_update::{CgXUpdate, DenseXUpdate, FftXUpdate, XUpdate};
