//! proptest strategies: random shapes, random basic operators and random composition trees.
//!
//! A tree is generated as a [`TreeSpec`] (printable, shrinkable) and built on a given domain with
//! [`build_tree`]. Shapes are bridged where the algebra needs it (reshapes, small dense maps), so any
//! spec builds into a valid operator. The property every built-in operator and composite must satisfy:
//!
//! ```
//! use clip_operators::testing::{dot_test, seeded_rng, strategies::{build_tree, tree_spec, shape_strategy}};
//! use proptest::prelude::*;
//! proptest!(ProptestConfig::with_cases(8), |(shape in shape_strategy(2, 6), spec in tree_spec(3))| {
//!     let op = build_tree::<f64>(&spec, &shape);
//!     prop_assert!(dot_test(&*op, &mut seeded_rng(1)) < 1e-12);
//! });
//! ```

use std::sync::Arc;

use proptest::prelude::*;

use crate::algebra::{
    Adjoint, Compose, Diagonal, Identity, Kronecker, Mask, Reshape, Restriction, Scaled, Stack,
    Zero,
};
use crate::testing::{random_scalar, random_vector, seeded_rng};
use crate::transforms::{
    Boundary, ConvMode, Convolution, FiniteDifference, Gradient, Wavelet, WaveletTransform,
};
use crate::{LinearOperator, RealScalar, Scalar, Shape, SharedOperator};

/// Shapes with 1 to `max_ndim` axes of 1 to `max_dim` elements each.
pub fn shape_strategy(max_ndim: usize, max_dim: usize) -> impl Strategy<Value = Shape> {
    prop::collection::vec(1..=max_dim.max(1), 1..=max_ndim.max(1)).prop_map(Shape::new)
}

/// A basic (leaf) operator, to be built on whatever domain it is given.
#[derive(Debug, Clone, PartialEq)]
pub enum LeafSpec {
    /// [`Identity`].
    Identity,
    /// [`Zero`] onto `[range_len]`.
    Zero {
        /// Length of the range.
        range_len: usize,
    },
    /// [`Diagonal`] with random entries.
    Diagonal {
        /// Seed of the entries.
        seed: u64,
    },
    /// A random dense map onto `[range_len]` ([`Dense`](crate::algebra::Dense)-like, built as an
    /// explicit matrix operator that needs no faer bound).
    Dense {
        /// Length of the range.
        range_len: usize,
        /// Seed of the entries.
        seed: u64,
    },
    /// [`Mask`] keeping a random subset.
    Mask {
        /// Seed of the mask.
        seed: u64,
    },
    /// [`Restriction`] to `count` random indices (repeats allowed).
    Restriction {
        /// Number of samples.
        count: usize,
        /// Seed of the indices.
        seed: u64,
    },
    /// [`FiniteDifference`] along `axis % ndim`.
    Difference {
        /// Axis (taken modulo the rank).
        axis: usize,
        /// Boundary rule.
        boundary: Boundary,
    },
    /// [`Gradient`] over all axes.
    Gradient {
        /// Boundary rule (Valid is replaced by Neumann).
        boundary: Boundary,
    },
    /// [`Convolution`] with a random kernel of side `1..=4` per axis.
    Convolution {
        /// Kernel side per axis (clipped to the rank).
        side: usize,
        /// Zero-padded or circular.
        circular: bool,
        /// Seed of the kernel.
        seed: u64,
    },
    /// [`WaveletTransform`] (one level of Haar or db2 where every axis is even, otherwise identity).
    Wavelet {
        /// Use db2 rather than Haar.
        db2: bool,
    },
}

/// A random composition tree over the basic operators.
#[derive(Debug, Clone, PartialEq)]
pub enum TreeSpec {
    /// A basic operator.
    Leaf(LeafSpec),
    /// `outer ∘ inner`.
    Compose(Box<TreeSpec>, Box<TreeSpec>),
    /// `a + b` (b bridged onto a's range).
    Sum(Box<TreeSpec>, Box<TreeSpec>),
    /// `alpha * a` with `alpha` drawn from the seed.
    Scaled(u64, Box<TreeSpec>),
    /// `a^H` (a built from the domain onto itself).
    Adjoint(Box<TreeSpec>),
    /// `blockdiag(a, b)` over the two halves of the domain.
    BlockDiag(Box<TreeSpec>, Box<TreeSpec>),
    /// `[a; b]`.
    VStack(Box<TreeSpec>, Box<TreeSpec>),
    /// `[a, b]` over the two halves of the domain (b bridged onto a's range).
    HStack(Box<TreeSpec>, Box<TreeSpec>),
    /// `a ⊗ b` over a factorisation of the domain length.
    Kronecker(Box<TreeSpec>, Box<TreeSpec>),
}

/// A random basic operator.
pub fn leaf_spec() -> impl Strategy<Value = LeafSpec> {
    let boundary = prop_oneof![
        Just(Boundary::Valid),
        Just(Boundary::Neumann),
        Just(Boundary::Periodic),
        Just(Boundary::Dirichlet)
    ];
    prop_oneof![
        Just(LeafSpec::Identity),
        (1usize..6).prop_map(|range_len| LeafSpec::Zero { range_len }),
        any::<u64>().prop_map(|seed| LeafSpec::Diagonal { seed }),
        (1usize..12, any::<u64>())
            .prop_map(|(range_len, seed)| LeafSpec::Dense { range_len, seed }),
        any::<u64>().prop_map(|seed| LeafSpec::Mask { seed }),
        (1usize..12, any::<u64>()).prop_map(|(count, seed)| LeafSpec::Restriction { count, seed }),
        (0usize..3, boundary.clone())
            .prop_map(|(axis, boundary)| LeafSpec::Difference { axis, boundary }),
        boundary.prop_map(|boundary| LeafSpec::Gradient { boundary }),
        (1usize..=4, any::<bool>(), any::<u64>()).prop_map(|(side, circular, seed)| {
            LeafSpec::Convolution {
                side,
                circular,
                seed,
            }
        }),
        any::<bool>().prop_map(|db2| LeafSpec::Wavelet { db2 }),
    ]
}

/// Random composition trees of depth up to `depth` over [`leaf_spec`].
pub fn tree_spec(depth: u32) -> impl Strategy<Value = TreeSpec> {
    leaf_spec()
        .prop_map(TreeSpec::Leaf)
        .prop_recursive(depth, 24, 2, |inner| {
            let b = |t: TreeSpec| Box::new(t);
            prop_oneof![
                (inner.clone(), inner.clone())
                    .prop_map(move |(x, y)| TreeSpec::Compose(b(x), b(y))),
                (inner.clone(), inner.clone()).prop_map(move |(x, y)| TreeSpec::Sum(b(x), b(y))),
                (any::<u64>(), inner.clone()).prop_map(move |(s, x)| TreeSpec::Scaled(s, b(x))),
                inner.clone().prop_map(move |x| TreeSpec::Adjoint(b(x))),
                (inner.clone(), inner.clone())
                    .prop_map(move |(x, y)| TreeSpec::BlockDiag(b(x), b(y))),
                (inner.clone(), inner.clone()).prop_map(move |(x, y)| TreeSpec::VStack(b(x), b(y))),
                (inner.clone(), inner.clone()).prop_map(move |(x, y)| TreeSpec::HStack(b(x), b(y))),
                (inner.clone(), inner).prop_map(move |(x, y)| TreeSpec::Kronecker(b(x), b(y))),
            ]
        })
}

/// A row-major explicit matrix, generic over every [`Scalar`] (the proptest stand-in for `Dense`).
#[derive(Debug, Clone)]
struct Matrix<T: Scalar> {
    entries: Vec<T>,
    domain: Shape,
    range: Shape,
}

impl<T: Scalar> LinearOperator<T> for Matrix<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], _scratch: &mut [T]) {
        let n = x.len();
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.entries[i * n..(i + 1) * n]
                .iter()
                .zip(x)
                .map(|(&a, &b)| a * b)
                .sum();
        }
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], _scratch: &mut [T]) {
        let n = out.len();
        out.iter_mut().for_each(|o| *o = T::zero());
        for (i, &yi) in y.iter().enumerate() {
            for (o, &a) in out.iter_mut().zip(&self.entries[i * n..(i + 1) * n]) {
                *o += a.conj() * yi;
            }
        }
    }
}

fn arc<T: Scalar, L: LinearOperator<T> + 'static>(l: L) -> SharedOperator<T> {
    Arc::new(l)
}

/// A random map from `from` onto the shape `to` (a reshape when the lengths agree).
fn bridge<T: Scalar>(from: &Shape, to: &Shape, seed: u64) -> SharedOperator<T> {
    if from == to {
        return arc(Identity::new(from.clone()));
    }
    if from.len() == to.len() {
        return arc(Reshape::new(from.clone(), to.clone()).expect("equal lengths"));
    }
    let mut rng = seeded_rng(seed);
    arc(Matrix {
        entries: random_vector(from.len() * to.len(), &mut rng),
        domain: from.clone(),
        range: to.clone(),
    })
}

/// `op` followed by a bridge onto `to`.
fn onto<T: Scalar>(op: SharedOperator<T>, to: &Shape, seed: u64) -> SharedOperator<T> {
    if op.range() == to {
        return op;
    }
    let b = bridge(op.range(), to, seed);
    arc(Compose::new(b, op).expect("bridge matches"))
}

fn build_leaf<T: Scalar>(leaf: &LeafSpec, domain: &Shape) -> SharedOperator<T> {
    let n = domain.len();
    let even = domain.dims().iter().all(|&d| d % 2 == 0);
    match *leaf {
        LeafSpec::Identity => arc(Identity::new(domain.clone())),
        LeafSpec::Zero { range_len } => arc(Zero::new(domain.clone(), [range_len])),
        LeafSpec::Diagonal { seed } => arc(Diagonal::new(
            random_vector(n, &mut seeded_rng(seed)),
            domain.clone(),
        )
        .expect("lengths")),
        LeafSpec::Dense { range_len, seed } => bridge(domain, &Shape::vector(range_len), seed ^ 1),
        LeafSpec::Mask { seed } => {
            let mut rng = seeded_rng(seed);
            arc(
                Mask::new((0..n).map(|_| rng.bernoulli(0.6)).collect(), domain.clone())
                    .expect("lengths"),
            )
        }
        LeafSpec::Restriction { count, seed } => {
            let mut rng = seeded_rng(seed);
            let idx = (0..count).map(|_| rng.below(n)).collect();
            arc(Restriction::new(domain.clone(), idx).expect("indices in range"))
        }
        LeafSpec::Difference { axis, boundary } => {
            let axis = axis % domain.ndim();
            let b = if boundary == Boundary::Valid && domain.dims()[axis] < 2 {
                Boundary::Neumann
            } else {
                boundary
            };
            arc(FiniteDifference::new(domain.clone(), axis, b).expect("valid axis"))
        }
        LeafSpec::Gradient { boundary } => {
            let b = if boundary == Boundary::Valid {
                Boundary::Neumann
            } else {
                boundary
            };
            arc(Gradient::new(domain.clone(), b).expect("valid"))
        }
        LeafSpec::Convolution {
            side,
            circular,
            seed,
        } => {
            let ks: Vec<usize> = vec![side; domain.ndim()];
            let kshape = Shape::new(ks);
            let kernel: Vec<T> = random_vector(kshape.len(), &mut seeded_rng(seed));
            let mode = if circular {
                ConvMode::Circular
            } else {
                ConvMode::Same
            };
            arc(Convolution::new(domain.clone(), &kernel, kshape, mode).expect("valid kernel"))
        }
        LeafSpec::Wavelet { db2 } if even => {
            let w = if db2 { Wavelet::Db2 } else { Wavelet::Haar };
            arc(WaveletTransform::<T>::new(domain.clone(), w, 1).expect("even axes"))
        }
        LeafSpec::Wavelet { .. } => arc(Identity::new(domain.clone())),
    }
}

fn halves(domain: &Shape) -> Option<(Shape, Shape)> {
    let n = domain.len();
    (n >= 2).then(|| (Shape::vector(n / 2), Shape::vector(n - n / 2)))
}

/// Builds `spec` into an operator whose domain is `domain`.
pub fn build_tree<T: Scalar>(spec: &TreeSpec, domain: &Shape) -> SharedOperator<T> {
    match spec {
        TreeSpec::Leaf(l) => build_leaf(l, domain),
        TreeSpec::Compose(outer, inner) => {
            let i = build_tree(inner, domain);
            let o = build_tree(outer, i.range());
            arc(Compose::new(o, i).expect("built on the inner range"))
        }
        TreeSpec::Sum(a, b) => {
            let a = build_tree(a, domain);
            let b = onto(build_tree(b, domain), a.range(), 11);
            arc(Stack::sum(vec![a, b]).expect("same shapes"))
        }
        TreeSpec::Scaled(seed, a) => {
            let alpha: T = random_scalar(&mut seeded_rng(*seed));
            arc(Scaled::new(
                alpha + T::from_real(T::Real::from_f64_lossy(0.5)),
                build_tree(a, domain),
            ))
        }
        TreeSpec::Adjoint(a) => {
            let inner = onto(build_tree(a, domain), domain, 13);
            arc(Adjoint::new(inner))
        }
        TreeSpec::BlockDiag(a, b) => match halves(domain) {
            Some((s1, s2)) => {
                let bd = Stack::block_diagonal(vec![build_tree(a, &s1), build_tree(b, &s2)])
                    .expect("non-empty");
                let pre = bridge(domain, bd.domain(), 0);
                arc(Compose::new(arc(bd), pre).expect("reshape to the block domain"))
            }
            None => build_tree(a, domain),
        },
        TreeSpec::VStack(a, b) => {
            arc(
                Stack::vertical(vec![build_tree(a, domain), build_tree(b, domain)])
                    .expect("same domain"),
            )
        }
        TreeSpec::HStack(a, b) => match halves(domain) {
            Some((s1, s2)) => {
                let a = build_tree(a, &s1);
                let b = onto(build_tree(b, &s2), a.range(), 17);
                let hs = Stack::horizontal(vec![a, b]).expect("same range");
                let pre = bridge(domain, hs.domain(), 0);
                arc(Compose::new(arc(hs), pre).expect("reshape to the stacked domain"))
            }
            None => build_tree(a, domain),
        },
        TreeSpec::Kronecker(a, b) => {
            let n = domain.len();
            let p = (2..=n).find(|p| n.is_multiple_of(*p)).unwrap_or(1);
            let k = Kronecker::new(
                build_tree(a, &Shape::vector(p)),
                build_tree(b, &Shape::vector(n / p)),
            );
            let pre = bridge(domain, k.domain(), 0);
            arc(Compose::new(arc(k), pre).expect("reshape to the factored domain"))
        }
    }
}
