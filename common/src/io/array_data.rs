//! [`ArrayData`]: an n-d array of samples in C (row-major) order, with the element type it was
//! stored in.

use clip_operators::Shape;

/// The element type an array was read from, or should be written as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementType {
    /// 32-bit float.
    F32,
    /// 64-bit float.
    F64,
    /// 8-bit unsigned integer (PNG: values scaled to [0, 1] by 1/255).
    U8,
    /// 16-bit unsigned integer (PNG: values scaled to [0, 1] by 1/65535).
    U16,
    /// Another integer type, read into `f64` unscaled.
    OtherInteger,
}

/// An n-d array, C order (last axis fastest), samples as `f64`, with its stored element type.
#[derive(Debug, Clone, PartialEq)]
pub struct ArrayData {
    /// The shape (`[rows, cols]` for images).
    pub shape: Shape,
    /// The samples, `shape.len()` of them, C order.
    pub data: Vec<f64>,
    /// The element type it was read from (or is to be written as).
    pub element: ElementType,
}

impl ArrayData {
    /// An array; `data.len()` must equal the number of samples of `shape`.
    pub fn new(shape: impl Into<Shape>, data: Vec<f64>, element: ElementType) -> Option<Self> {
        let shape = shape.into();
        (shape.len() == data.len()).then_some(ArrayData {
            shape,
            data,
            element,
        })
    }

    /// The first non-finite sample's index, if any.
    pub fn first_non_finite(&self) -> Option<usize> {
        self.data.iter().position(|v| !v.is_finite())
    }
}
