//! The stacked composites (BlockDiag, VStack, HStack, Sum) report their first part's spaces, so
//! they refuse parts spread over processes differently from it (a test-only operator, outside the
//! crate's sources, so that the catalogue's source scan does not count it).

use std::sync::Arc;

use clip_operators::algebra::{BlockDiag, HStack, Identity, Sum, VStack};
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
    assert!(VStack::new(mixed()).is_err());
    assert!(HStack::new(mixed()).is_err());
    assert!(BlockDiag::new(mixed()).is_err());
    assert!(Sum::new(mixed()).is_err());
    let v = VStack::new(alike()).unwrap();
    let h = HStack::new(alike()).unwrap();
    let b = BlockDiag::new(alike()).unwrap();
    let s = Sum::new(alike()).unwrap();
    for op in [&v as &dyn LinearOperator<f64>, &h, &b, &s] {
        assert!(op.domain_space().is_distributed() && op.range_space().is_distributed());
    }
    // Local parts stack as before, with local spaces.
    let l = VStack::new(vec![local.clone(), local]).unwrap();
    assert!(!l.range_space().is_distributed());
}
