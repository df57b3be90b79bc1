//! Lazy operator algebra: composites that hold their parts and apply them on demand.
//!
//! Every constructor checks shapes and returns [`OperatorError::ShapeMismatch`](crate::OperatorError)
//! naming both shapes; every composite sizes its scratch once, so `apply` never allocates.
//! Parts are held as [`SharedOperator`](crate::SharedOperator)s (`Arc<dyn LinearOperator<T>>`),
//! so trees of any depth can be built at run time.

mod adjoint;
mod compose;
mod crop;
mod dense;
mod diagonal;
mod identity;
mod kronecker;
mod mask;
mod reshape;
mod restriction;
mod scaled;
mod stack;
mod zero;

pub use adjoint::Adjoint;
pub use compose::Compose;
pub use crop::Crop;
pub use dense::Dense;
pub use diagonal::Diagonal;
pub use identity::Identity;
pub use kronecker::Kronecker;
pub use mask::Mask;
pub use reshape::Reshape;
pub use restriction::Restriction;
pub use scaled::Scaled;
pub use stack::{stacked_shape, Stack, StackLayout};
pub use zero::Zero;
