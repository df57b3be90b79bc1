use crate::{LinearOperator, Scalar, Shape, SharedOperator};

/// Kronecker product `A ⊗ B`, applied without forming it.
///
/// With the model viewed as a row-major matrix `X` of `|dom A| x |dom B|` entries,
/// `(A ⊗ B) vec(X) = vec(A X B^T)` and `(A ⊗ B)^H vec(Y) = vec(A^H Y conj(B))`. `B` acts on each row,
/// then `A` on each column (through a transpose held in scratch). Domain `dom A ++ dom B`, range
/// `ran A ++ ran B` (shapes concatenated), e.g. separable 2-D blurs from two 1-D ones.
#[derive(Debug, Clone)]
pub struct Kronecker<T: Scalar> {
    a: SharedOperator<T>,
    b: SharedOperator<T>,
    domain: Shape,
    range: Shape,
}

impl<T: Scalar> Kronecker<T> {
    /// `a ⊗ b`.
    pub fn new(a: SharedOperator<T>, b: SharedOperator<T>) -> Self {
        let domain = a.domain().concat(b.domain());
        let range = a.range().concat(b.range());
        Kronecker {
            a,
            b,
            domain,
            range,
        }
    }

    /// `out (ra x rb) = A X B^T` for `x (da x db)`, or the adjoint with the roles of the shapes swapped.
    fn run(&self, out: &mut [T], x: &[T], scratch: &mut [T], adjoint: bool) {
        let (da, db, ra, rb) = if adjoint {
            (
                self.a.range().len(),
                self.b.range().len(),
                self.a.domain().len(),
                self.b.domain().len(),
            )
        } else {
            (
                self.a.domain().len(),
                self.b.domain().len(),
                self.a.range().len(),
                self.b.range().len(),
            )
        };
        let (z, rest) = scratch.split_at_mut(da * rb);
        let (zt, rest) = rest.split_at_mut(da * rb);
        let (w, rest) = rest.split_at_mut(ra * rb);
        // Z[i, :] = B X[i, :]
        for i in 0..da {
            let (zi, xi) = (&mut z[i * rb..(i + 1) * rb], &x[i * db..(i + 1) * db]);
            if adjoint {
                self.b.apply_adjoint(zi, xi, rest)
            } else {
                self.b.apply(zi, xi, rest)
            }
        }
        transpose(zt, z, da, rb);
        // W[q, :] = A Z[:, q]
        for q in 0..rb {
            let (wq, zq) = (&mut w[q * ra..(q + 1) * ra], &zt[q * da..(q + 1) * da]);
            if adjoint {
                self.a.apply_adjoint(wq, zq, rest)
            } else {
                self.a.apply(wq, zq, rest)
            }
        }
        transpose(out, w, rb, ra);
    }
}

/// `dst (cols x rows) = src (rows x cols)^T`, both row-major.
fn transpose<T: Scalar>(dst: &mut [T], src: &[T], rows: usize, cols: usize) {
    for r in 0..rows {
        for c in 0..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}

impl<T: Scalar> LinearOperator<T> for Kronecker<T> {
    fn domain(&self) -> &Shape {
        &self.domain
    }
    fn range(&self) -> &Shape {
        &self.range
    }
    /// `B_a B_b` (`||A (x) B|| = ||A|| ||B||`).
    fn norm_bound(&self) -> Option<f64> {
        Some(self.a.norm_bound()? * self.b.norm_bound()?)
    }
    fn scratch_len(&self) -> usize {
        let (da, db) = (self.a.domain().len(), self.b.domain().len());
        let (ra, rb) = (self.a.range().len(), self.b.range().len());
        let fwd = 2 * da * rb + ra * rb;
        let adj = 2 * ra * db + da * db;
        fwd.max(adj) + self.a.scratch_len().max(self.b.scratch_len())
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.run(out, x, scratch, false);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.run(out, y, scratch, true);
    }
    fn name(&self) -> String {
        format!("Kronecker({}, {})", self.a.name(), self.b.name())
    }
}
