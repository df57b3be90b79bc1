//! Row-major array shapes (the `dims` / `dimsd` of PyLops).

use std::fmt;

/// The dimensions of a row-major (C order) array: the last axis varies fastest.
///
/// A `Shape` names how an operator's flat input or output vector is laid out, so that operators on
/// images (`[ny, nx]`) and cubes (`[nx, ny, nt]`) can be composed and checked for compatibility.
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub struct Shape(Vec<usize>);

impl Shape {
    /// A shape from its dimensions (outermost first).
    pub fn new(dims: impl Into<Vec<usize>>) -> Self {
        Shape(dims.into())
    }
    /// A one-dimensional shape of `n` elements.
    pub fn vector(n: usize) -> Self {
        Shape(vec![n])
    }
    /// The dimensions, outermost first.
    pub fn dims(&self) -> &[usize] {
        &self.0
    }
    /// Number of axes.
    pub fn ndim(&self) -> usize {
        self.0.len()
    }
    /// Number of elements (product of the dimensions; 1 for a zero-dimensional shape).
    pub fn len(&self) -> usize {
        self.0.iter().product()
    }
    /// Whether the shape holds no element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Row-major strides in elements.
    pub fn strides(&self) -> Vec<usize> {
        let mut s = vec![1; self.0.len()];
        for a in (0..self.0.len().saturating_sub(1)).rev() {
            s[a] = s[a + 1] * self.0[a + 1];
        }
        s
    }
    /// Splits the shape around `axis` into `(outer, len, inner)`: the product of the dimensions
    /// before the axis, its length, and the product after it. Element `(o, i, k)` is at
    /// `(o * len + i) * inner + k`.
    ///
    /// # Panics
    /// If `axis >= ndim`.
    pub fn split_at_axis(&self, axis: usize) -> (usize, usize, usize) {
        assert!(
            axis < self.0.len(),
            "axis {axis} out of range for shape {self}"
        );
        let outer = self.0[..axis].iter().product();
        let inner = self.0[axis + 1..].iter().product();
        (outer, self.0[axis], inner)
    }
    /// The shape `[k, ..self]`: `k` copies of this shape stacked along a new leading axis.
    pub fn stacked(&self, k: usize) -> Shape {
        let mut d = Vec::with_capacity(self.0.len() + 1);
        d.push(k);
        d.extend_from_slice(&self.0);
        Shape(d)
    }
    /// The concatenation of two shapes (the shape of a Kronecker product's domain).
    pub fn concat(&self, other: &Shape) -> Shape {
        let mut d = self.0.clone();
        d.extend_from_slice(&other.0);
        Shape(d)
    }
}

impl fmt::Display for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[")?;
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{d}")?;
        }
        write!(f, "]")
    }
}

impl fmt::Debug for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl From<Vec<usize>> for Shape {
    fn from(d: Vec<usize>) -> Self {
        Shape(d)
    }
}

impl From<&[usize]> for Shape {
    fn from(d: &[usize]) -> Self {
        Shape(d.to_vec())
    }
}

impl<const N: usize> From<[usize; N]> for Shape {
    fn from(d: [usize; N]) -> Self {
        Shape(d.to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strides_and_split_are_row_major() {
        let s = Shape::new([2, 3, 4]);
        assert_eq!(s.len(), 24);
        assert_eq!(s.strides(), vec![12, 4, 1]);
        assert_eq!(s.split_at_axis(0), (1, 2, 12));
        assert_eq!(s.split_at_axis(1), (2, 3, 4));
        assert_eq!(s.split_at_axis(2), (6, 4, 1));
        assert_eq!(s.stacked(7).dims(), &[7, 2, 3, 4]);
        assert_eq!(format!("{s}"), "[2, 3, 4]");
    }
}
