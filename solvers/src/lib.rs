//! # clip solvers
//!
//! Reconstruction algorithms over the [`operators`](clip_operators) and
//! [`priors`](clip_priors) of clip, each with a `XxxParams` (with `Default`), a `XxxInfo`
//! (iterations, stop reason, history) and the one error type [`SolverError`]:
//!
//! | solver | problem |
//! |---|---|
//! | [`cg`] | `M x = b`, `M` Hermitian positive definite (optional preconditioner) |
//! | [`cgls`] | `min ||A x - y||^2 + lambda ||x||^2` |
//! | [`fista`] | `min f(x) + h(x)`, `f` [`Smooth`](clip_priors::Smooth) (least squares), `h` with a prox |
//! | [`pdhg`] | `min f(x) + sum_i g_i(K_i x)` (Chambolle-Pock) |
//! | [`admm`] | `min w/2 ||A x - y||^2 + sum_i g_i(K_i x)` with a pluggable [`XUpdate`] |
//! | [`red`] | regularisation by denoising, fixed-point or steepest descent |
//! | [`PlugAndPlay`] | a denoiser as the prox of [`fista`] or [`admm`] |
//!
//! Every solver is its step (an [`Iteration`]) run by one driver, [`run`], which owns the loop,
//! the [`Monitor`] (objective, residuals, time, error against a reference; an observer that can
//! stop the run), the stopping rules and the divergence guard: a solver never returns a NaN
//! image, non-finite iterates are [`SolverError::Diverged`] and `x` keeps the last finite
//! iterate. Every solver takes `x` as its warm start (PDHG and ADMM their duals too); terms
//! `g_i(K_i x)` reach PDHG and ADMM the same way, as [`SplitTerms`]. Work buffers are sized once
//! per solve, and [`cg_in`] runs in a caller's [`CgWorkspace`], so ADMM's and RED's inner CG
//! allocate nothing per outer iteration. The data terms (`LeastSquares`, `L2Data`, `L1Data`) are
//! in [`priors`](clip_priors).
//!
//! ```
//! use clip_operators::algebra::Diagonal;
//! use clip_priors::{L1Norm, LeastSquares};
//! use clip_solvers::{fista, FistaParams, Monitor};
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
mod driver;
mod error;
mod fista;
mod monitor;
mod normal_system;
mod pdhg;
mod plug_and_play;
mod red;
mod split_terms;
mod vector;
mod x_update;

pub use admm::{admm, AdmmInfo, AdmmParams};
pub use cg::{cg, cg_in, CgInfo, CgParams, CgWorkspace};
pub use cgls::{cgls, CglsInfo, CglsParams};
pub use clip_operators;
pub use clip_priors;
pub use driver::{run, Iteration, Progress};
pub use error::SolverError;
pub use fista::{fista, FistaInfo, FistaParams, Restart};
pub use monitor::{IterationRecord, Monitor, Observer, SolveSummary, StopReason};
pub use normal_system::NormalSystem;
pub use pdhg::{pdhg, PdhgInfo, PdhgParams, PDHG_STEP_SAFETY};
pub use plug_and_play::PlugAndPlay;
pub use red::{red, RedInfo, RedParams, RedVariant};
pub use split_terms::SplitTerms;
pub use x_update::{CgXUpdate, DenseXUpdate, FftXUpdate, XUpdate};
