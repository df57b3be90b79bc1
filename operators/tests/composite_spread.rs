//! The stacked composites (BlockDiag, VStack, HStack, Sum) report their first part's spaces, so
//! they refuse parts spread over processes differently from it (a test-only operator, outside the
//! crate's sources, so that the catalogue's source scan does not count it).

use std::sync::Arc;

use clip_operators::algebra::{Identity, Stack};
use clip_operators::{LinearOperator, Shape, SharedOperator, VectorSpace};

/// A space that claims to span processes.
#[derive(Debug)]
struct Spread;
impl VectorSpace for Spread {
    fn sum_partials(&self, _partials: &mut [f64]) {}
    fn is_distributed(&self) -> bool {
        true
    }
}

/// The identity on vectors spread over processes.
#[derive(Debug)]
struct SpreadIdentity(Identity);
impl LinearOperator<f64> for SpreadIdentity {
    fn domain(&self) -> &Shape {
        LinearOperator::<f64>::domain(&self.0)
    }
    fn range(&self) -> &Shape {
        LinearOperator::<f64>::range(&self.0)
    }
    fn domain_space(&self) -> &dyn VectorSpace {
        &Spread
    }
    fn range_space(&self) -> &dyn VectorSpace {
        &Spread
    }
    fn apply_unchecked(&self, out: &mut [f64], x: &[f64], _s: &mut [f64]) {
        out.copy_from_slice(x)
    }
    fn apply_adjoint_unchecked(&self, out: &mut [f64], y: &[f64], _s: &mut [f64]) {
        out.copy_from_slice(y)
    }
}

#[test]
fn composites_refuse_parts_spread_differently_and_pass_on_the_spaces() {
    let spread: SharedOperator<f64> = Arc::new(SpreadIdentity(Identity::new([3])));
    let local: SharedOperator<f64> = Arc::new(Identity::new([3]));
    let mixed = || vec![spread.clone(), local.clone()];
    let alike = || vec![spread.clone(), spread.clone()];
    assert!(Stack::vertical(mixed()).is_err());
    assert!(Stack::horizontal(mixed()).is_err());
    assert!(Stack::block_diagonal(mixed()).is_err());
    assert!(Stack::sum(mixed()).is_err());
    let v = Stack::vertical(alike()).unwrap();
    let h = Stack::horizontal(alike()).unwrap();
    let b = Stack::block_diagonal(alike()).unwrap();
    let s = Stack::sum(alike()).unwrap();
    for op in [&v as &dyn LinearOperator<f64>, &h, &b, &s] {
        assert!(op.domain_space().is_distributed() && op.range_space().is_distributed());
    }
    // Local parts stack as before, with local spaces.
    let l = Stack::vertical(vec![local.clone(), local]).unwrap();
    assert!(!l.range_space().is_distributed());
}
