//! Analysis of operators, for users and solvers alike: the operator norm by power iteration
//! (step sizes: [`step_norm`], a bound when the operator knows one), the dense matrix of a small operator, and its condition number (ODL's
//! `oputils`, PyLops' `eigs`). The verification kit (dot tests, full checks, random vectors,
//! proptest strategies) is `clip_operators::testing`, behind the `testing` feature.

mod condition;
mod dense;
mod opnorm;
mod step_norm;

pub use condition::{condition_number, singular_values};
pub use dense::{to_dense, to_dense_row_major};
pub use opnorm::{opnorm, OpNorm, OpNormParams, NORM_ESTIMATE_INFLATION};
pub use step_norm::step_norm;
