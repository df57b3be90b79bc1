//! [`Stack`]: the one composite of several operators laid out vertically, horizontally, block
//! diagonally or summed.
//!
//! Each layout says, for the composite's domain and for its range, whether the parts share it or
//! split it (each part owning a consecutive slice):
//!
//! | layout | domain | range | forward | adjoint |
//! |---|---|---|---|---|
//! | [`Vertical`](StackLayout::Vertical) `[A_1; ..; A_k]` | shared | split | `[A_1 x; ..; A_k x]` | `sum_i A_i^H y_i` |
//! | [`Horizontal`](StackLayout::Horizontal) `[A_1, .., A_k]` | split | shared | `sum_i A_i x_i` | `[A_1^H y; ..; A_k^H y]` |
//! | [`BlockDiagonal`](StackLayout::BlockDiagonal) | split | split | `[A_1 x_1; ..; A_k x_k]` | `[A_1^H y_1; ..; A_k^H y_k]` |
//! | [`Sum`](StackLayout::Sum) `A_1 + .. + A_k` | shared | shared | `sum_i A_i x` | `sum_i A_i^H y` |
//!
//! So two kernels do all the work, chosen by the side a direction writes: a split output runs
//! the parts in parallel, each into its own slice; a shared output sums the parts' results. The
//! side a direction reads says whether each part gets its own slice of the input. A horizontal
//! stack is thereby the adjoint of the vertical stack of its parts' adjoints (its forward runs
//! the vertical stack's adjoint kernel), as the distributed stacks are.

use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// How the parts of a [`Stack`] are laid out: which of its sides (domain, range) the parts share
/// and which they split into consecutive slices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StackLayout {
    /// `[A_1; ..; A_k]`: one domain, the ranges stacked.
    Vertical,
    /// `[A_1, .., A_k]`: the domains stacked, one range.
    Horizontal,
    /// `blockdiag(A_1, .., A_k)`: domains and ranges stacked, each block on its own slice.
    BlockDiagonal,
    /// `A_1 + .. + A_k`: one domain and one range.
    Sum,
}

/// Whether the parts of a stack share one side (domain or range) or split it into slices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    /// Every part sees the whole vector.
    Shared,
    /// Part `i` owns the `i`-th consecutive slice.
    Split,
}

impl StackLayout {
    /// Every layout, in the order of the module's table.
    pub const ALL: [StackLayout; 4] = [
        StackLayout::Vertical,
        StackLayout::Horizontal,
        StackLayout::BlockDiagonal,
        StackLayout::Sum,
    ];

    /// The composite's short name, as in its [`LinearOperator::name`] (`"VStack"`, `"HStack"`,
    /// `"BlockDiag"`, `"Sum"`).
    pub fn name(self) -> &'static str {
        match self {
            StackLayout::Vertical => "VStack",
            StackLayout::Horizontal => "HStack",
            StackLayout::BlockDiagonal => "BlockDiag",
            StackLayout::Sum => "Sum",
        }
    }

    fn domain_side(self) -> Side {
        match self {
            StackLayout::Horizontal | StackLayout::BlockDiagonal => Side::Split,
            StackLayout::Vertical | StackLayout::Sum => Side::Shared,
        }
    }

    fn range_side(self) -> Side {
        match self {
            StackLayout::Vertical | StackLayout::BlockDiagonal => Side::Split,
            StackLayout::Horizontal | StackLayout::Sum => Side::Shared,
        }
    }
}

/// The direction a part runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Direction {
    Forward,
    Adjoint,
}

/// The named arguments of the two kernels: which way the parts run, whether each reads its own
/// slice of the input, and how many interleaved vectors one call carries.
#[derive(Debug, Clone, Copy)]
struct PartsRun {
    direction: Direction,
    input: Side,
    batch: usize,
}

impl PartsRun {
    fn in_len<T: Scalar>(&self, op: &SharedOperator<T>) -> usize {
        match self.direction {
            Direction::Forward => op.domain().len(),
            Direction::Adjoint => op.range().len(),
        }
    }

    fn out_len<T: Scalar>(&self, op: &SharedOperator<T>) -> usize {
        match self.direction {
            Direction::Forward => op.range().len(),
            Direction::Adjoint => op.domain().len(),
        }
    }

    /// Scratch of one part for this batch (plain `scratch_len` for one vector).
    fn scratch_of<T: Scalar>(&self, op: &SharedOperator<T>) -> usize {
        if self.batch == 1 {
            op.scratch_len()
        } else {
            op.batch_scratch_len(self.batch)
        }
    }

    /// Part `op`'s input: its own slice `input[offset..]` when the input is split, else all.
    fn input_of<'x, T: Scalar>(
        &self,
        op: &SharedOperator<T>,
        input: &'x [T],
        offset: usize,
    ) -> &'x [T] {
        match self.input {
            Side::Split => &input[offset..offset + self.in_len(op) * self.batch],
            Side::Shared => input,
        }
    }

    /// Runs one part on `x` (a plain call for one vector, a batched one otherwise).
    fn run<T: Scalar>(&self, op: &SharedOperator<T>, out: &mut [T], x: &[T], scratch: &mut [T]) {
        match (self.batch == 1, self.direction) {
            (true, Direction::Forward) => op.apply(out, x, scratch),
            (true, Direction::Adjoint) => op.apply_adjoint(out, x, scratch),
            (false, Direction::Forward) => op.apply_batch(out, x, self.batch, scratch),
            (false, Direction::Adjoint) => op.apply_adjoint_batch(out, x, self.batch, scratch),
        }
    }

    /// A stack of one part: the part on its input, no partial sums.
    fn run_single<T: Scalar>(
        &self,
        op: &SharedOperator<T>,
        out: &mut [T],
        input: &[T],
        scratch: &mut [T],
    ) {
        let x = self.input_of(op, input, 0);
        self.run(op, out, x, &mut scratch[..self.scratch_of(op)]);
    }

    /// The split-output kernel: each part into its own consecutive slice of `out`, with its own
    /// slice of `scratch`, in parallel (recursion by halves through `rayon::join`, no allocation).
    fn each_into_its_slice<T: Scalar>(
        &self,
        ops: &[SharedOperator<T>],
        out: &mut [T],
        input: &[T],
        scratch: &mut [T],
    ) {
        if let [op] = ops {
            return self.run_single(op, out, input, scratch);
        }
        if ops.is_empty() {
            return;
        }
        let (left, right) = ops.split_at(ops.len() / 2);
        let o = left.iter().map(|op| self.out_len(op) * self.batch).sum();
        let s = left.iter().map(|op| self.scratch_of(op)).sum();
        let (o1, o2) = out.split_at_mut(o);
        let (s1, s2) = scratch.split_at_mut(s);
        let (x1, x2) = match self.input {
            Side::Split => input.split_at(left.iter().map(|op| self.in_len(op) * self.batch).sum()),
            Side::Shared => (input, input),
        };
        rayon::join(
            || self.each_into_its_slice(left, o1, x1, s1),
            || self.each_into_its_slice(right, o2, x2, s2),
        );
    }

    /// The shared-output kernel: `out = sum_k P_k(x_k)`, part 0 written into `out` and every
    /// other part into `scratch[..out.len()]` and added; the rest of `scratch` is the parts' own.
    fn summed<T: Scalar>(
        &self,
        ops: &[SharedOperator<T>],
        out: &mut [T],
        input: &[T],
        scratch: &mut [T],
    ) {
        if let [op] = ops {
            return self.run_single(op, out, input, scratch);
        }
        let (partial, rest) = scratch.split_at_mut(out.len());
        let mut offset = 0;
        for (k, op) in ops.iter().enumerate() {
            let x = self.input_of(op, input, offset);
            offset += self.in_len(op) * self.batch;
            let target: &mut [T] = if k == 0 { out } else { partial };
            self.run(op, target, x, &mut rest[..self.scratch_of(op)]);
            if k > 0 {
                for (o, &p) in out.iter_mut().zip(partial.iter()) {
                    *o += p;
                }
            }
        }
    }
}

/// The shape of several shapes stacked along a new leading axis: `[k, ..s]` when all `k` shapes equal
/// `s`, otherwise the flat `[sum of lengths]`.
pub fn stacked_shape<'a>(shapes: impl IntoIterator<Item = &'a Shape>) -> Shape {
    let shapes: Vec<&Shape> = shapes.into_iter().collect();
    match shapes.first() {
        Some(first) if shapes.iter().all(|s| s == first) => first.stacked(shapes.len()),
        _ => Shape::vector(shapes.iter().map(|s| s.len()).sum()),
    }
}

/// Several operators in one [`StackLayout`], applied on demand.
///
/// A shared side is the first part's shape (every part must have it); a split side is the parts'
/// shapes stacked by [`stacked_shape`]: `[k, ..s]` when all equal `s` (the `l` sheared views
/// `[B_1(d); ..; B_l(d)]` of one reference image give `[l, n, n]`), otherwise flat. Parts with a
/// split output run in parallel (rayon), each with its own part of the scratch; the scratch is
/// sized once, so `apply` never allocates.
///
/// ```
/// use std::sync::Arc;
/// use clip_operators::algebra::{Diagonal, Stack, StackLayout};
/// use clip_operators::{LinearOperator, SharedOperator};
/// let a: SharedOperator<f64> = Arc::new(Diagonal::new(vec![1.0, 2.0], [2]).unwrap());
/// let b: SharedOperator<f64> = Arc::new(Diagonal::new(vec![3.0, 4.0], [2]).unwrap());
/// let v = Stack::vertical(vec![a.clone(), b.clone()]).unwrap();
/// assert_eq!(v.range().dims(), &[2, 2]);
/// let mut y = [0.0; 4];
/// v.apply(&mut y, &[1.0, 1.0], &mut vec![0.0; v.scratch_len()]);
/// assert_eq!(y, [1.0, 2.0, 3.0, 4.0]);
/// let s = Stack::new(StackLayout::Sum, vec![a, b]).unwrap();
/// let mut z = [0.0; 2];
/// s.apply(&mut z, &[1.0, 1.0], &mut vec![0.0; s.scratch_len()]);
/// assert_eq!(z, [4.0, 6.0]);
/// ```
#[derive(Debug, Clone)]
pub struct Stack<T: Scalar> {
    layout: StackLayout,
    parts: Vec<SharedOperator<T>>,
    domain: Shape,
    range: Shape,
}

impl<T: Scalar> Stack<T> {
    /// The `layout` of `parts`.
    ///
    /// # Errors
    /// [`OperatorError::Empty`] without parts; [`OperatorError::ShapeMismatch`] when a part's
    /// shape on a shared side differs from the first part's; [`OperatorError::InvalidParameter`] when a
    /// part is spread over processes differently from the first (whose spaces are the stack's).
    pub fn new(layout: StackLayout, parts: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        let name = layout.name();
        let first = parts.first().ok_or(OperatorError::Empty(name))?;
        let side_shape = |side: Side, what: &str, of: fn(&SharedOperator<T>) -> &Shape| match side {
            Side::Split => Ok(stacked_shape(parts.iter().map(of))),
            Side::Shared => match parts.iter().find(|p| of(p) != of(first)) {
                Some(p) => Err(OperatorError::mismatch(
                    format!("{name}: {what}"),
                    of(first),
                    of(p),
                )),
                None => Ok(of(first).clone()),
            },
        };
        let domain = side_shape(layout.domain_side(), "domains", |p| p.domain())?;
        let range = side_shape(layout.range_side(), "ranges", |p| p.range())?;
        check_same_spread(name, &parts)?;
        Ok(Stack {
            layout,
            parts,
            domain,
            range,
        })
    }

    /// `[A_1; ..; A_k]`: parts sharing one domain, their ranges stacked.
    pub fn vertical(parts: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        Self::new(StackLayout::Vertical, parts)
    }

    /// `[A_1, .., A_k]`: parts sharing one range, their domains stacked.
    pub fn horizontal(parts: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        Self::new(StackLayout::Horizontal, parts)
    }

    /// `blockdiag(A_1, .., A_k)`: parts of any shapes, each on its own slice.
    pub fn block_diagonal(parts: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        Self::new(StackLayout::BlockDiagonal, parts)
    }

    /// `A_1 + .. + A_k`: parts sharing one domain and one range.
    pub fn sum(parts: Vec<SharedOperator<T>>) -> Result<Self, OperatorError> {
        Self::new(StackLayout::Sum, parts)
    }

    /// The layout.
    pub fn layout(&self) -> StackLayout {
        self.layout
    }

    /// The parts, in order.
    pub fn parts(&self) -> &[SharedOperator<T>] {
        &self.parts
    }

    /// The kernel arguments of `direction`: the side it reads and the side it writes.
    fn plan(&self, direction: Direction, batch: usize) -> (PartsRun, Side) {
        let (input, output) = match direction {
            Direction::Forward => (self.layout.domain_side(), self.layout.range_side()),
            Direction::Adjoint => (self.layout.range_side(), self.layout.domain_side()),
        };
        let run = PartsRun {
            direction,
            input,
            batch,
        };
        (run, output)
    }

    fn run(&self, direction: Direction, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        let (run, output) = self.plan(direction, batch);
        match output {
            Side::Split => run.each_into_its_slice(&self.parts, out, x, scratch),
            Side::Shared => run.summed(&self.parts, out, x, scratch),
        }
    }

    /// Scratch of one direction: every part's own (split output), or one output-sized buffer
    /// for the partial sums plus the largest part's (shared output, more than one part).
    fn scratch_of(&self, direction: Direction, batch: usize) -> usize {
        let (run, output) = self.plan(direction, batch);
        let each = self.parts.iter().map(|p| run.scratch_of(p));
        match output {
            Side::Split => each.sum(),
            Side::Shared => {
                let out_len = match direction {
                    Direction::Forward => self.range.len(),
                    Direction::Adjoint => self.domain.len(),
                };
                let partial = if self.parts.len() > 1 {
                    out_len * batch
                } else {
                    0
                };
                partial + each.max().unwrap_or(0)
            }
        }
    }
}

/// `Err` when a part's domain or range is spread over processes differently from the first
/// part's (one distributed, the other held whole): the composite reports the first part's
/// spaces, so its sums would be wrong for the others.
fn check_same_spread<T: Scalar>(
    composite: &'static str,
    parts: &[SharedOperator<T>],
) -> Result<(), OperatorError> {
    let spread = |p: &SharedOperator<T>| {
        (
            p.domain_space().is_distributed(),
            p.range_space().is_distributed(),
        )
    };
    let Some(first) = parts.first().map(spread) else {
        return Ok(());
    };
    match parts.iter().position(|p| spread(p) != first) {
        Some(i) => Err(OperatorError::invalid(
            composite,
            format!("part {i} ({})", parts[i].name()),
            "is spread over processes differently from the first part: stack distributed \
             operators only with operators spread the same way",
        )),
        None => Ok(()),
    }
}

impl<T: Scalar> LinearOperator<T> for Stack<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    /// From the parts' bounds `B_i` (`None` when a part has none): `sum_i B_i` when both sides
    /// are shared (the triangle inequality), `max_i B_i` when both are split (a block diagonal's
    /// norm is its largest block's), `sqrt(sum_i B_i^2)` for the vertical and horizontal stacks
    /// (`||[A_1; ..]||^2 <= sum_i ||A_i||^2`).
    fn norm_bound(&self) -> Option<f64> {
        let mut bounds = self.parts.iter().map(|p| p.norm_bound());
        match (self.layout.domain_side(), self.layout.range_side()) {
            (Side::Shared, Side::Shared) => bounds.sum(),
            (Side::Split, Side::Split) => bounds.try_fold(0.0f64, |m, b| Some(m.max(b?))),
            _ => bounds
                .map(|b| b.map(|b| b * b))
                .sum::<Option<f64>>()
                .map(f64::sqrt),
        }
    }
    /// The first part's: distributed parts stack only with parts spread the same way.
    fn domain_space(&self) -> &dyn crate::VectorSpace {
        self.parts[0].domain_space()
    }
    /// The first part's (see [`domain_space`](Self::domain_space)).
    fn range_space(&self) -> &dyn crate::VectorSpace {
        self.parts[0].range_space()
    }
    fn scratch_len(&self) -> usize {
        self.batch_scratch_len(1)
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.run(Direction::Forward, out, x, 1, scratch);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.run(Direction::Adjoint, out, y, 1, scratch);
    }
    fn batch_scratch_len(&self, batch: usize) -> usize {
        self.scratch_of(Direction::Forward, batch)
            .max(self.scratch_of(Direction::Adjoint, batch))
    }
    fn apply_batch_unchecked(&self, out: &mut [T], x: &[T], batch: usize, scratch: &mut [T]) {
        self.run(Direction::Forward, out, x, batch, scratch);
    }
    fn apply_adjoint_batch_unchecked(
        &self,
        out: &mut [T],
        y: &[T],
        batch: usize,
        scratch: &mut [T],
    ) {
        self.run(Direction::Adjoint, out, y, batch, scratch);
    }
    /// `VStack[k](first part)`, `HStack[k](..)`, `BlockDiag[k](..)`, or `Sum(every part)`.
    fn name(&self) -> String {
        let name = self.layout.name();
        match self.layout {
            StackLayout::Sum => {
                let names: Vec<String> = self.parts.iter().map(|p| p.name()).collect();
                format!("{name}({})", names.join(", "))
            }
            _ => format!("{name}[{}]({})", self.parts.len(), self.parts[0].name()),
        }
    }
}
