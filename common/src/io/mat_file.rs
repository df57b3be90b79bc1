//! MATLAB MAT-files (v5/v7: zlib-compressed elements, structs, cells) read through the `matrw`
//! crate into a typed, owned tree: [`MatFile`] of named [`MatValue`]s.
//!
//! MATLAB stores arrays **column-major** (the first index fastest) with 1-based indices. A
//! [`MatArray`] keeps that layout and says so in its accessors: [`MatArray::column_major`] is the
//! file's order, [`MatArray::to_row_major`] copies into C order with the same dimensions (so
//! `a(i, j, k)` in MATLAB is `row_major[[i-1, j-1, k-1]]`), and
//! [`MatArray::as_reversed_row_major`] reads the column-major data, without a copy, as a row-major
//! array of the reversed dimensions (`a(i, j, k)` is `[k-1, j-1, i-1]`).
//!
//! Numeric values are held as `f64` in the variable's MATLAB class: MATLAB (and `matrw`) converts
//! the compact on-disk element types that class-double data are often stored as (uint8, uint16,
//! int16) back to double, exactly, because every such integer is representable.

use std::path::{Path, PathBuf};

use super::IoError;

/// Largest MAT-file read into memory (1 GiB): a guard against a wrong path.
const MAX_MAT_FILE_BYTES: u64 = 1 << 30;

/// The MATLAB class of a numeric or logical array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatClass {
    /// `double`.
    Double,
    /// `single`.
    Single,
    /// `int8` ... `uint64`: an integer class (its values are exact in `f64` up to 2^53).
    Integer,
    /// `logical`.
    Logical,
}

/// A numeric or logical MATLAB array, column-major.
#[derive(Debug, Clone, PartialEq)]
pub struct MatArray {
    class: MatClass,
    dims: Vec<usize>,
    column_major: Vec<f64>,
    complex: bool,
}

impl MatArray {
    /// An array of `class` with MATLAB dimensions `dims` from column-major `values`.
    ///
    /// # Errors
    /// `values.len()` differs from the product of `dims`.
    pub fn new(class: MatClass, dims: Vec<usize>, values: Vec<f64>) -> Result<Self, String> {
        let n: usize = dims.iter().product();
        if n != values.len() {
            return Err(format!(
                "dimensions {dims:?} hold {n} values, {} given",
                values.len()
            ));
        }
        Ok(MatArray {
            class,
            dims,
            column_major: values,
            complex: false,
        })
    }

    /// The MATLAB class.
    pub fn class(&self) -> MatClass {
        self.class
    }

    /// MATLAB's `size`: at least two dimensions, first index fastest in memory.
    pub fn dims(&self) -> &[usize] {
        &self.dims
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.column_major.len()
    }

    /// Whether the array has no elements.
    pub fn is_empty(&self) -> bool {
        self.column_major.is_empty()
    }

    /// Whether the file stored an imaginary part (only the real part is kept).
    pub fn is_complex(&self) -> bool {
        self.complex
    }

    /// The values in the file's column-major order.
    pub fn column_major(&self) -> &[f64] {
        &self.column_major
    }

    /// The values as a row-major array of the **reversed** dimensions, without a copy: MATLAB's
    /// `a(i1, ..., in)` is element `[in-1, ..., i1-1]` of the returned `(shape, values)`.
    pub fn as_reversed_row_major(&self) -> (Vec<usize>, &[f64]) {
        (
            self.dims.iter().rev().copied().collect(),
            &self.column_major,
        )
    }

    /// A row-major (C order) copy with MATLAB's dimensions: `a(i1, ..., in)` is element
    /// `[i1-1, ..., in-1]`.
    pub fn to_row_major(&self) -> Vec<f64> {
        let dims = &self.dims;
        let n = self.column_major.len();
        let mut out = vec![0.0; n];
        // Row-major strides of `dims`.
        let mut rm_stride = vec![1usize; dims.len()];
        for a in (0..dims.len().saturating_sub(1)).rev() {
            rm_stride[a] = rm_stride[a + 1] * dims[a + 1];
        }
        let mut index = vec![0usize; dims.len()];
        for &v in &self.column_major {
            let target: usize = index.iter().zip(&rm_stride).map(|(i, s)| i * s).sum();
            out[target] = v;
            // Advance the column-major multi-index (first axis fastest).
            for (a, i) in index.iter_mut().enumerate() {
                *i += 1;
                if *i < dims[a] {
                    break;
                }
                *i = 0;
            }
        }
        out
    }

    /// MATLAB's `a(i1, ..., in)` with 1-based indices, if inside the array.
    pub fn get(&self, index: &[usize]) -> Option<f64> {
        if index.len() != self.dims.len() {
            return None;
        }
        let mut linear = 0;
        let mut stride = 1;
        for (&i, &d) in index.iter().zip(&self.dims) {
            if i == 0 || i > d {
                return None;
            }
            linear += (i - 1) * stride;
            stride *= d;
        }
        self.column_major.get(linear).copied()
    }
}

/// A value in a MAT-file.
#[derive(Debug, Clone, PartialEq)]
pub enum MatValue {
    /// A numeric or logical array.
    Array(MatArray),
    /// A character array, as text.
    Text(String),
    /// A scalar struct (`1 x 1`): its fields in file order.
    Struct(Vec<(String, MatValue)>),
    /// A struct array or cell array, with its dimensions and column-major elements.
    Collection {
        /// `"struct array"` or `"cell array"`.
        kind: &'static str,
        /// MATLAB dimensions.
        dims: Vec<usize>,
        /// The elements, column-major.
        elements: Vec<MatValue>,
    },
    /// Something `matrw` does not decode (MCOS objects such as `streak_tform`, sparse arrays,
    /// function handles).
    Unsupported,
}

impl MatValue {
    /// What kind of value this is, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            MatValue::Array(a) => match a.class {
                MatClass::Logical => "logical array",
                _ => "numeric array",
            },
            MatValue::Text(_) => "char array",
            MatValue::Struct(_) => "struct",
            MatValue::Collection { kind, .. } => kind,
            MatValue::Unsupported => "object or sparse array (not decoded)",
        }
    }

    /// The field `name` of a scalar struct.
    pub fn field(&self, name: &str) -> Option<&MatValue> {
        match self {
            MatValue::Struct(fields) => fields.iter().find(|(n, _)| n == name).map(|(_, v)| v),
            _ => None,
        }
    }
}

/// The variables of a MAT-file, in file order.
#[derive(Debug, Clone)]
pub struct MatFile {
    path: PathBuf,
    variables: Vec<(String, MatValue)>,
}

impl MatFile {
    /// Reads the MAT-file at `path` (v5/v7; v7.3 HDF5 files are refused).
    ///
    /// # Errors
    /// [`IoError::Os`] when the file cannot be read, [`IoError::Corrupt`] when it is not a valid
    /// MAT-file (including anything that makes the parser fail), [`IoError::Unsupported`] for v7.3.
    pub fn read(path: &Path) -> Result<Self, IoError> {
        let os = |cause| IoError::Os {
            path: path.to_path_buf(),
            cause,
        };
        let len = std::fs::metadata(path).map_err(os)?.len();
        if len > MAX_MAT_FILE_BYTES {
            return Err(IoError::Unsupported {
                path: path.to_path_buf(),
                what: format!("MAT-file size {len} bytes (at most {MAX_MAT_FILE_BYTES})"),
            });
        }
        let bytes = std::fs::read(path).map_err(os)?;
        Self::from_bytes(path, &bytes)
    }

    /// Parses MAT-file `bytes`; `path` names them in errors.
    ///
    /// # Errors
    /// As [`read`](Self::read).
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self, IoError> {
        let corrupt = |reason: String| IoError::Corrupt {
            path: path.to_path_buf(),
            format: "MAT",
            reason,
        };
        if bytes.len() < 128 {
            return Err(corrupt(format!(
                "{} bytes, shorter than the 128-byte header",
                bytes.len()
            )));
        }
        if bytes.starts_with(b"\x89HDF") || bytes[124..126] == [0x00, 0x02] {
            return Err(IoError::Unsupported {
                path: path.to_path_buf(),
                what: "MAT-file version 7.3 (HDF5); save with -v7".into(),
            });
        }
        if bytes.starts_with(b"\x93NUMPY") {
            return Err(corrupt(
                "this is a NumPy .npy file (it starts with \\x93NUMPY), not a MAT-file".into(),
            ));
        }
        // matrw panics on some malformed inputs; a bad file must be an error, never a crash, and
        // the parser's panic message must not reach the terminal before the error.
        let parsed = catch_quietly(|| matrw::load_matfile_from_u8(bytes));
        let file = match parsed {
            Ok(Ok(file)) => file,
            Ok(Err(e)) => return Err(corrupt(plain_message(&e.to_string()))),
            Err(_) => return Err(corrupt("the MAT parser could not decode the file".into())),
        };
        let variables = catch_quietly(|| {
            file.iter()
                .map(|(name, v)| (name.clone(), convert(v)))
                .collect::<Vec<_>>()
        })
        .map_err(|_| corrupt("a variable could not be decoded".into()))?;
        Ok(MatFile {
            path: path.to_path_buf(),
            variables,
        })
    }

    /// The file this was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The variable names, in file order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.variables.iter().map(|(n, _)| n.as_str())
    }

    /// The variable `name`, if present.
    pub fn get(&self, name: &str) -> Option<&MatValue> {
        self.variables
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
    }
}

thread_local! {
    /// Whether a panic on this thread is one [`catch_quietly`] expects and reports itself.
    static PANIC_EXPECTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `catch_unwind(f)` without the panic hook's message for a panic inside `f` on this thread.
///
/// The process's hook is wrapped once: it stays silent while this thread is inside `f`, and
/// calls the previous hook otherwise (every other thread, and this one before and after `f`).
fn catch_quietly<R>(f: impl FnOnce() -> R) -> std::thread::Result<R> {
    static WRAP_HOOK: std::sync::Once = std::sync::Once::new();
    WRAP_HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !PANIC_EXPECTED.with(|e| e.get()) {
                previous(info);
            }
        }));
    });
    PANIC_EXPECTED.with(|e| e.set(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    PANIC_EXPECTED.with(|e| e.set(false));
    result
}

/// A parser's error message as one line of plain text: terminal escape sequences (binrw draws a
/// coloured box) and the box's drawing characters removed, blank lines dropped, lines joined.
fn plain_message(message: &str) -> String {
    let mut text = String::with_capacity(message.len());
    let mut chars = message.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            // CSI sequence: ESC [ parameters... final byte in '@'..='~'.
            if chars.peek() == Some(&'[') {
                chars.next();
                for d in chars.by_ref() {
                    if ('@'..='~').contains(&d) {
                        break;
                    }
                }
            }
            continue;
        }
        let box_drawing = ('\u{2500}'..='\u{257f}').contains(&c);
        text.push(if box_drawing { ' ' } else { c });
    }
    // binrw's box also holds a numbered backtrace with source locations of the parser: keep the
    // messages, drop the frame numbers, the locations and the headings.
    text.lines()
        .map(str::trim)
        .map(|l| match l.split_once(": ") {
            Some((n, rest)) if n.chars().all(|c| c.is_ascii_digit()) => rest,
            _ => l,
        })
        .filter(|l| !l.is_empty() && *l != "Backtrace" && !l.starts_with("at /"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// `matrw`'s value as an owned [`MatValue`].
fn convert(v: &matrw::MatVariable) -> MatValue {
    use matrw::{MatVariable as V, MatlabType as M};
    match v {
        V::NumericArray(a) => {
            let dims = a.dim.clone();
            let (class, values): (MatClass, Vec<f64>) = match &a.value {
                M::F64(x) => (MatClass::Double, x.clone()),
                M::F32(x) => (MatClass::Single, x.iter().map(|&v| v as f64).collect()),
                M::U8(x) => (MatClass::Integer, x.iter().map(|&v| v as f64).collect()),
                M::I8(x) => (MatClass::Integer, x.iter().map(|&v| v as f64).collect()),
                M::U16(x) => (MatClass::Integer, x.iter().map(|&v| v as f64).collect()),
                M::I16(x) => (MatClass::Integer, x.iter().map(|&v| v as f64).collect()),
                M::U32(x) => (MatClass::Integer, x.iter().map(|&v| v as f64).collect()),
                M::I32(x) => (MatClass::Integer, x.iter().map(|&v| v as f64).collect()),
                M::U64(x) => (MatClass::Integer, x.iter().map(|&v| v as f64).collect()),
                M::I64(x) => (MatClass::Integer, x.iter().map(|&v| v as f64).collect()),
                M::BOOL(x) => (
                    MatClass::Logical,
                    x.iter().map(|&v| f64::from(u8::from(v))).collect(),
                ),
                M::UTF8(c) | M::UTF16(c) => return MatValue::Text(c.iter().collect()),
            };
            let n: usize = dims.iter().product();
            if n != values.len() {
                return MatValue::Unsupported;
            }
            MatValue::Array(MatArray {
                class,
                dims,
                column_major: values,
                complex: a.value_cmp.is_some(),
            })
        }
        V::Structure(s) => MatValue::Struct(
            s.fieldnames()
                .into_iter()
                .filter_map(|name| s.get(&name).map(|f| (name.clone(), convert(f))))
                .collect(),
        ),
        V::StructureArray(s) => MatValue::Collection {
            kind: "struct array",
            dims: s.dim.clone(),
            elements: s.value.iter().map(convert).collect(),
        },
        V::CellArray(c) => MatValue::Collection {
            kind: "cell array",
            dims: c.dim.clone(),
            elements: c.value.iter().map(convert).collect(),
        },
        _ => MatValue::Unsupported,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_major_copy_and_reversed_view_index_like_matlab() {
        // MATLAB a = reshape(1:24, [2 3 4]): a(i, j, k) = i + 2 (j-1) + 6 (k-1).
        let a = MatArray::new(
            MatClass::Double,
            vec![2, 3, 4],
            (1..=24).map(f64::from).collect(),
        )
        .unwrap();
        let rm = a.to_row_major();
        let (rev_shape, rev) = a.as_reversed_row_major();
        assert_eq!(rev_shape, vec![4, 3, 2]);
        for i in 1..=2 {
            for j in 1..=3 {
                for k in 1..=4 {
                    let want = (i + 2 * (j - 1) + 6 * (k - 1)) as f64;
                    assert_eq!(a.get(&[i, j, k]), Some(want));
                    assert_eq!(rm[(i - 1) * 12 + (j - 1) * 4 + (k - 1)], want);
                    assert_eq!(rev[(k - 1) * 6 + (j - 1) * 2 + (i - 1)], want);
                }
            }
        }
        assert_eq!(a.get(&[0, 1, 1]), None);
        assert_eq!(a.get(&[3, 1, 1]), None);
    }

    #[test]
    fn garbage_and_truncated_bytes_are_errors_not_panics() {
        let p = Path::new("x.mat");
        assert!(matches!(
            MatFile::from_bytes(p, b"short"),
            Err(IoError::Corrupt { .. })
        ));
        let mut bytes = vec![0u8; 300];
        bytes[..10].copy_from_slice(b"MATLAB 5.0");
        bytes[126] = b'I';
        bytes[127] = b'M';
        bytes[124] = 0;
        bytes[125] = 1;
        for b in bytes.iter_mut().skip(128) {
            *b = 0xAB;
        }
        assert!(MatFile::from_bytes(p, &bytes).is_err());
    }

    #[test]
    fn parser_messages_lose_escapes_and_box_drawing() {
        // The shape of binrw's error for a file that is no MAT-file (matrw 0.1.4).
        let boxed = "binrw error \n \u{2577}\u{2500}\u{2500} Backtrace \u{2500}\u{2500}\u{2578}\n\n 0: \
                     \u{1b}[1m\u{1b}[1mError: no variants matched at 0x0\u{1b}[22m\n           \u{1b}[1mWhile \
                     parsing field 'matfile_ver'\u{1b}[22m\n     at /registry/matrw/src/parser/header.rs:87\n";
        assert_eq!(
            plain_message(boxed),
            "binrw error; Error: no variants matched at 0x0; While parsing field 'matfile_ver'"
        );
        assert_eq!(plain_message("plain"), "plain");
    }

    #[test]
    fn a_caught_panic_is_reported_as_an_error() {
        let r = catch_quietly(|| -> u32 { panic!("inside the parser") });
        assert!(r.is_err());
        assert_eq!(catch_quietly(|| 7).ok(), Some(7));
    }
}
