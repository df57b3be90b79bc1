//! # clip distributed
//!
//! clip's operators and solvers across MPI processes (ranks), on rsmpi over a real MPI library
//! (Open MPI from Debian's `openmpi-bin` and `libopenmpi-dev`). Everything here is behind the
//! cargo feature `mpi`; without it the crate is empty and the rest of the workspace needs no MPI.
//!
//! Each rank holds a part (a shard) of every vector, as a plain slice, and the solvers run on
//! those slices unchanged: every inner product, norm and objective value they take goes through
//! the one seam [`clip_operators::VectorSpace`], which an operator reports for its domain and
//! range. A distributed operator's scattered side reports a [`DistributedSpace`], which completes
//! the partial sums over ranks (an all-gather of the partials, added in rank order, so every rank
//! gets the same bits and takes the same stopping decision); a side held whole by every rank
//! (broadcast) reports [`LocalSpace`](clip_operators::LocalSpace).
//!
//! | operator | domain | range | communication per apply / adjoint |
//! |---|---|---|---|
//! | [`RankBlockDiag`] (`blockdiag(A_0, .., A_{P-1})`, rank `p` holds `A_p`) | scattered | scattered | none / none |
//! | [`distributed_per_time_bin`] (bins split over ranks) | scattered along `t` | scattered along `t` | none / none |
//! | [`DistributedVStack`] (`[A_0; ..; A_{P-1}]`) | broadcast | scattered | none / sum of `|domain|` values |
//! | [`DistributedHStack`] (`[A_0, .., A_{P-1}]`) | scattered | broadcast | sum of `|range|` values / none |
//!
//! [`DistVector`] pairs a shard with its [`Partition`] (pylops-mpi's `SCATTER` / `BROADCAST`)
//! and moves whole vectors between rank 0 and the shards (scatter, broadcast, gather). The
//! verification kit works across ranks as it is (its reductions go through the spaces, and its
//! random vectors are drawn so that every rank stays in step): [`check_distributed`] runs
//! [`try_check_operator`](clip_operators::testing::try_check_operator) on every rank.
//!
//! Priors act on each rank's shard: on a scattered domain the prox must be separable along the
//! partition (element-wise priors, or a TV of each time bin's image when the bins are split),
//! and a prior's value is the sum of the ranks' values.
//!
//! ```no_run
//! # #[cfg(feature = "mpi")] {
//! use clip_distributed::{MpiSession, RankBlockDiag};
//! use clip_operators::algebra::Diagonal;
//! use clip_priors::LeastSquares;
//! use clip_solvers::{cgls, CglsParams, Monitor};
//! use std::sync::Arc;
//! let mpi = MpiSession::init().unwrap();
//! let world = mpi.world();
//! // Rank p holds a diagonal block with entries p + 1.
//! let d = (world.rank() + 1) as f64;
//! let block = Arc::new(Diagonal::new(vec![d; 4], [4]).unwrap());
//! let a = RankBlockDiag::new(block, &world).unwrap();
//! let y = vec![d; 4];
//! let mut x = vec![0.0; 4];
//! cgls(&a, &y, &mut x, &CglsParams::default(), &mut Monitor::new()).unwrap();
//! assert!(x.iter().all(|v| (v - 1.0).abs() < 1e-10));
//! # }
//! ```

#![warn(missing_docs)]
// Without the feature the items the crate docs link to do not exist.
#![cfg_attr(not(feature = "mpi"), allow(rustdoc::broken_intra_doc_links))]

#[cfg(feature = "mpi")]
mod bin_sharing;
#[cfg(feature = "mpi")]
mod check;
#[cfg(feature = "mpi")]
mod communicator;
#[cfg(feature = "mpi")]
mod dist_vector;
#[cfg(feature = "mpi")]
mod error;
#[cfg(feature = "mpi")]
mod hstack;
#[cfg(feature = "mpi")]
mod mpi_scalar;
#[cfg(feature = "mpi")]
mod partition;
#[cfg(feature = "mpi")]
mod per_time_bin;
#[cfg(feature = "mpi")]
mod rank_block_diag;
#[cfg(feature = "mpi")]
mod space;
#[cfg(feature = "mpi")]
mod vstack;

#[cfg(feature = "mpi")]
pub use bin_sharing::MpiBinSharing;
#[cfg(feature = "mpi")]
pub use check::check_distributed;
#[cfg(feature = "mpi")]
pub use communicator::{Communicator, MpiSession};
#[cfg(feature = "mpi")]
pub use dist_vector::DistVector;
#[cfg(feature = "mpi")]
pub use error::DistributedError;
#[cfg(feature = "mpi")]
pub use hstack::DistributedHStack;
#[cfg(feature = "mpi")]
pub use mpi_scalar::MpiScalar;
#[cfg(feature = "mpi")]
pub use partition::{AxisSplit, Partition};
#[cfg(feature = "mpi")]
pub use per_time_bin::distributed_per_time_bin;
#[cfg(feature = "mpi")]
pub use rank_block_diag::RankBlockDiag;
#[cfg(feature = "mpi")]
pub use space::DistributedSpace;
#[cfg(feature = "mpi")]
pub use vstack::DistributedVStack;
