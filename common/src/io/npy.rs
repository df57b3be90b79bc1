//! NumPy `.npy` files (format versions 1-3, through the `npyz` crate): float32/float64 and
//! integer arrays, little or big endian, C or Fortran order, read into C-order [`ArrayData`].

use std::io::Cursor;
use std::path::Path;

use npyz::{Order, TypeChar, WriterBuilder};

use super::{write_atomically, ArrayData, ElementType, IoError};

/// Reads a `.npy` file.
pub fn read_npy(path: &Path) -> Result<ArrayData, IoError> {
    let bytes = std::fs::read(path).map_err(|cause| IoError::Os {
        path: path.to_path_buf(),
        cause,
    })?;
    read_npy_bytes(&bytes, path)
}

/// Checks the preamble (magic, version, header length) before the header is parsed: npyz
/// allocates the header buffer from the declared length, so a corrupt 4-byte length (format 2 and
/// 3) would otherwise ask for gigabytes (found by `cargo fuzz`, kept as a regression test).
fn check_header_length(bytes: &[u8]) -> Result<(), String> {
    const MAGIC: &[u8] = b"\x93NUMPY";
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err(format!(
            "not an .npy file (no \\x93NUMPY magic in the first {} bytes)",
            bytes.len().min(6)
        ));
    }
    let (declared, prefix) = match bytes[6] {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 if bytes.len() >= 12 => {
            let len = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (usize::try_from(len).unwrap_or(usize::MAX), 12)
        }
        2 | 3 => return Err("truncated preamble".into()),
        v => return Err(format!("unsupported format version {v}")),
    };
    let available = bytes.len() - prefix;
    if declared > available {
        return Err(format!(
            "header length {declared} exceeds the {available} bytes after the preamble"
        ));
    }
    if declared > MAX_HEADER {
        return Err(format!(
            "header of {declared} bytes is larger than any plain-dtype header (limit {MAX_HEADER})"
        ));
    }
    // The header parser backtracks exponentially on deeply nested brackets (found by
    // `cargo fuzz`: a few hundred '(' and '{' took minutes). A plain-dtype header nests at most
    // three deep: the dict, the shape tuple, and a quoted string.
    let mut depth = 0usize;
    let mut quote: Option<u8> = None;
    for &c in &bytes[prefix..prefix + declared] {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, b'\'' | b'"') => quote = Some(c),
            (None, b'(' | b'[' | b'{') => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(format!(
                        "header nests brackets deeper than {MAX_NESTING} (not a plain-dtype header)"
                    ));
                }
            }
            (None, b')' | b']' | b'}') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
}

/// Longest header accepted: plain-dtype headers are under 200 bytes; structured dtypes (refused
/// anyway) can be longer.
const MAX_HEADER: usize = 1 << 16;

/// Deepest bracket nesting accepted in a header (plain dtypes need 2).
const MAX_NESTING: usize = 8;

/// Parses the bytes of a `.npy` file (`path` only names it in errors). Never panics: a bad
/// header, an unsupported dtype, a size overflow or too few data bytes is an [`IoError`].
pub fn read_npy_bytes(bytes: &[u8], path: &Path) -> Result<ArrayData, IoError> {
    let corrupt = |reason: String| IoError::Corrupt {
        path: path.to_path_buf(),
        format: "npy",
        reason,
    };
    check_header_length(bytes).map_err(corrupt)?;
    let mut cursor = Cursor::new(bytes);
    let header =
        npyz::NpyHeader::from_reader(&mut cursor).map_err(|e| corrupt(format!("header: {e}")))?;
    let header_len = cursor.position() as usize;
    let file = npyz::NpyFile::with_header(header.clone(), &bytes[header_len..]);
    let npyz::DType::Plain(ty) = header.dtype() else {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            what: "structured or sub-array dtype (expected a plain numeric dtype)".into(),
        });
    };
    let (char_, size) = (ty.type_char(), ty.size_field());
    let element = match (char_, size) {
        (TypeChar::Float, 4) => ElementType::F32,
        (TypeChar::Float, 8) => ElementType::F64,
        (TypeChar::Uint, 1) => ElementType::U8,
        (TypeChar::Uint, 2) => ElementType::U16,
        (TypeChar::Uint | TypeChar::Int, 1 | 2 | 4 | 8) => ElementType::OtherInteger,
        _ => {
            return Err(IoError::Unsupported {
                path: path.to_path_buf(),
                what: format!("dtype {ty} (expected float32, float64 or an integer type)"),
            })
        }
    };
    let dims: Vec<usize> = header
        .shape()
        .iter()
        .map(|&d| usize::try_from(d))
        .collect::<Result<_, _>>()
        .map_err(|_| corrupt(format!("shape {:?} does not fit in memory", header.shape())))?;
    let count = dims
        .iter()
        .try_fold(1usize, |acc, &d| acc.checked_mul(d))
        .ok_or_else(|| corrupt(format!("shape {dims:?} overflows")))?;
    let needed = count
        .checked_mul(size as usize)
        .ok_or_else(|| corrupt(format!("shape {dims:?} overflows")))?;
    let available = bytes.len() - header_len;
    if available < needed {
        return Err(corrupt(format!(
            "truncated: shape {dims:?} of {ty} needs {needed} data bytes, {available} follow the header"
        )));
    }
    let read_err = |e: std::io::Error| corrupt(format!("data: {e}"));
    let stored: Vec<f64> = match (char_, size) {
        (TypeChar::Float, 4) => file
            .into_vec::<f32>()
            .map_err(read_err)?
            .into_iter()
            .map(f64::from)
            .collect(),
        (TypeChar::Float, _) => file.into_vec::<f64>().map_err(read_err)?,
        (TypeChar::Uint, 1) => to_f64(file.into_vec::<u8>().map_err(read_err)?),
        (TypeChar::Uint, 2) => to_f64(file.into_vec::<u16>().map_err(read_err)?),
        (TypeChar::Uint, 4) => to_f64(file.into_vec::<u32>().map_err(read_err)?),
        (TypeChar::Uint, _) => file
            .into_vec::<u64>()
            .map_err(read_err)?
            .into_iter()
            .map(|v| v as f64)
            .collect(),
        (_, 1) => to_f64(file.into_vec::<i8>().map_err(read_err)?),
        (_, 2) => to_f64(file.into_vec::<i16>().map_err(read_err)?),
        (_, 4) => to_f64(file.into_vec::<i32>().map_err(read_err)?),
        _ => file
            .into_vec::<i64>()
            .map_err(read_err)?
            .into_iter()
            .map(|v| v as f64)
            .collect(),
    };
    let data = match header.order() {
        Order::C => stored,
        Order::Fortran => fortran_to_c(&stored, &dims),
    };
    Ok(ArrayData {
        shape: dims.into(),
        data,
        element,
    })
}

fn to_f64<T: Into<f64>>(v: Vec<T>) -> Vec<f64> {
    v.into_iter().map(Into::into).collect()
}

/// Reorders a Fortran-order (first axis fastest) array into C order (last axis fastest).
fn fortran_to_c(stored: &[f64], dims: &[usize]) -> Vec<f64> {
    // Fortran strides: stride[k] = d_0 d_1 ... d_{k-1}.
    let mut strides = vec![1usize; dims.len()];
    for k in 1..dims.len() {
        strides[k] = strides[k - 1] * dims[k - 1];
    }
    let mut index = vec![0usize; dims.len()];
    let mut out = Vec::with_capacity(stored.len());
    for _ in 0..stored.len() {
        let at: usize = index.iter().zip(&strides).map(|(i, s)| i * s).sum();
        out.push(stored[at]);
        // C-order odometer: the last axis turns fastest.
        for k in (0..dims.len()).rev() {
            index[k] += 1;
            if index[k] < dims[k] {
                break;
            }
            index[k] = 0;
        }
    }
    out
}

/// Writes `array` as a C-order `.npy` file, float32 if its element type is [`ElementType::F32`],
/// float64 otherwise; atomically.
pub fn write_npy(path: &Path, array: &ArrayData) -> Result<(), IoError> {
    if array.shape.len() != array.data.len() {
        return Err(IoError::InvalidData {
            path: path.to_path_buf(),
            reason: format!(
                "shape {} holds {} samples, the data {}",
                array.shape,
                array.shape.len(),
                array.data.len()
            ),
        });
    }
    let shape: Vec<u64> = array.shape.dims().iter().map(|&d| d as u64).collect();
    write_atomically(path, |w| {
        if array.element == ElementType::F32 {
            let mut writer = npyz::WriteOptions::<f32>::new()
                .default_dtype()
                .shape(&shape)
                .writer(w)
                .begin_nd()?;
            writer.extend(array.data.iter().map(|&v| v as f32))?;
            writer.finish()
        } else {
            let mut writer = npyz::WriteOptions::<f64>::new()
                .default_dtype()
                .shape(&shape)
                .writer(w)
                .begin_nd()?;
            writer.extend(array.data.iter().copied())?;
            writer.finish()
        }
    })
}
