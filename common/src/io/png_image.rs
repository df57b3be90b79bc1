//! Grayscale PNG images (8- or 16-bit, through the `png` crate), as `[rows, cols]` arrays with
//! values in [0, 1].

use std::path::Path;

use super::{write_atomically, ArrayData, ElementType, IoError};

/// Largest image side accepted (guards against headers that claim absurd sizes).
const MAX_SIDE: u32 = 1 << 16;

/// Reads a grayscale PNG (8- or 16-bit; palette and lower bit depths are expanded to 8 bits)
/// into `[rows, cols]` with values `v / 255` or `v / 65535`. Colour images are refused (convert
/// to grayscale first) rather than silently mixed.
pub fn read_png(path: &Path) -> Result<ArrayData, IoError> {
    let bytes = std::fs::read(path).map_err(|cause| IoError::Os {
        path: path.to_path_buf(),
        cause,
    })?;
    read_png_bytes(&bytes, path)
}

/// Parses the bytes of a PNG file (`path` only names it in errors).
pub fn read_png_bytes(bytes: &[u8], path: &Path) -> Result<ArrayData, IoError> {
    let corrupt = |reason: String| IoError::Corrupt {
        path: path.to_path_buf(),
        format: "PNG",
        reason,
    };
    let mut decoder = png::Decoder::new(bytes);
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| corrupt(e.to_string()))?;
    let (width, height) = (reader.info().width, reader.info().height);
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(corrupt(format!("image size {width} x {height}")));
    }
    // Deflate expands at most 1032:1, so a frame larger than that bound cannot be in the file:
    // refuse it before allocating (found by `cargo fuzz`: a 56-byte file declaring a
    // 65286 x 32771 image asked for 4.3 GB).
    let needed = reader.output_buffer_size();
    let bound = bytes.len().saturating_mul(1032).saturating_add(1 << 16);
    if needed > bound {
        return Err(corrupt(format!(
            "declared image of {width} x {height} needs {needed} bytes, more than the {}-byte file can hold",
            bytes.len()
        )));
    }
    let mut buf = vec![0u8; needed];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| corrupt(e.to_string()))?;
    let (color, depth) = (frame.color_type, frame.bit_depth);
    if !matches!(
        color,
        png::ColorType::Grayscale | png::ColorType::GrayscaleAlpha
    ) {
        return Err(IoError::Unsupported {
            path: path.to_path_buf(),
            what: format!("colour type {color:?} (expected grayscale)"),
        });
    }
    let channels = if color == png::ColorType::GrayscaleAlpha {
        2
    } else {
        1
    };
    let (rows, cols) = (height as usize, width as usize);
    let line = frame.line_size;
    let (sample_bytes, full_scale, element) = match depth {
        png::BitDepth::Eight => (1, 255.0, ElementType::U8),
        png::BitDepth::Sixteen => (2, 65535.0, ElementType::U16),
        other => {
            return Err(IoError::Unsupported {
                path: path.to_path_buf(),
                what: format!("bit depth {other:?}"),
            })
        }
    };
    let pixel_bytes = sample_bytes * channels;
    let mut data = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        let row = &buf[r * line..r * line + cols * pixel_bytes];
        // The grey sample is the first of each pixel (alpha, if any, follows); 16-bit is big-endian.
        data.extend(row.chunks_exact(pixel_bytes).map(|px| {
            let v = if sample_bytes == 1 {
                px[0] as f64
            } else {
                u16::from_be_bytes([px[0], px[1]]) as f64
            };
            v / full_scale
        }));
    }
    Ok(ArrayData {
        shape: [rows, cols].into(),
        data,
        element,
    })
}

/// Writes a `[rows, cols]` array as a grayscale PNG, 16-bit if its element type is
/// [`ElementType::U16`], 8-bit otherwise; values are clipped to [0, 1] and rounded. Non-finite
/// samples are an error (never a silently black pixel). Atomic.
pub fn write_png(path: &Path, array: &ArrayData) -> Result<(), IoError> {
    let invalid = |reason: String| IoError::InvalidData {
        path: path.to_path_buf(),
        reason,
    };
    let dims = array.shape.dims();
    if dims.len() != 2 || dims[0] == 0 || dims[1] == 0 {
        return Err(invalid(format!(
            "a PNG is a non-empty 2-D image; the array has shape {}",
            array.shape
        )));
    }
    if array.data.len() != array.shape.len() {
        return Err(invalid("data length does not match the shape".into()));
    }
    if let Some(i) = array.first_non_finite() {
        return Err(invalid(format!("non-finite value at index {i}")));
    }
    let (rows, cols) = (dims[0], dims[1]);
    let (w, h) = (
        u32::try_from(cols).map_err(|_| invalid("too wide".into()))?,
        u32::try_from(rows).map_err(|_| invalid("too tall".into()))?,
    );
    let sixteen = array.element == ElementType::U16;
    let bytes: Vec<u8> = if sixteen {
        array
            .data
            .iter()
            .flat_map(|&v| ((v.clamp(0.0, 1.0) * 65535.0).round() as u16).to_be_bytes())
            .collect()
    } else {
        array
            .data
            .iter()
            .map(|&v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect()
    };
    write_atomically(path, |out| {
        let mut encoder = png::Encoder::new(out, w, h);
        encoder.set_color(png::ColorType::Grayscale);
        encoder.set_depth(if sixteen {
            png::BitDepth::Sixteen
        } else {
            png::BitDepth::Eight
        });
        let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
        writer
            .write_image_data(&bytes)
            .map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    })
}
