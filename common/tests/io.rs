//! `.npy` and PNG readers and writers: round trips, Fortran order and byte order against
//! hand-built files, and typed errors (no panic, no output) for bad files.

use std::path::{Path, PathBuf};

use clip_common::io::{
    read_array, read_npy, read_npy_bytes, read_png, read_png_bytes, write_array, write_npy,
    write_png, ArrayData, ElementType, IoError,
};

/// A `.npy` version 1.0 file with header dict `descr`, order and shape, then `payload`.
fn npy_bytes(descr: &str, fortran: bool, shape: &[usize], payload: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_text = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut dict = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape_text}, }}",
        if fortran { "True" } else { "False" }
    );
    // Magic (6) + version (2) + header length (2) + dict + newline, padded to 64 bytes.
    while (10 + dict.len() + 1) % 64 != 0 {
        dict.push(' ');
    }
    dict.push('\n');
    let mut v = b"\x93NUMPY\x01\x00".to_vec();
    v.extend((dict.len() as u16).to_le_bytes());
    v.extend(dict.as_bytes());
    v.extend(payload);
    v
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-io-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn fortran_order_and_big_endian_files_read_in_c_order() {
    // A 2 x 3 array [[0, 1, 2], [3, 4, 5]] stored column-major: 0 3 1 4 2 5.
    let fortran: Vec<u8> = [0.0f64, 3.0, 1.0, 4.0, 2.0, 5.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let a = read_npy_bytes(
        &npy_bytes("<f8", true, &[2, 3], &fortran),
        Path::new("f.npy"),
    )
    .unwrap();
    assert_eq!(a.shape.dims(), &[2, 3]);
    assert_eq!(a.data, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_eq!(a.element, ElementType::F64);
    // 3-D Fortran: element (i, j, k) of a 2 x 3 x 2 array stored at i + 2 j + 6 k.
    let dims = [2usize, 3, 2];
    let value = |i: usize, j: usize, k: usize| (100 * i + 10 * j + k) as f32;
    let mut stored = [0.0f32; 12];
    for i in 0..2 {
        for j in 0..3 {
            for k in 0..2 {
                stored[i + 2 * j + 6 * k] = value(i, j, k);
            }
        }
    }
    let payload: Vec<u8> = stored.iter().flat_map(|v| v.to_be_bytes()).collect();
    let b = read_npy_bytes(&npy_bytes(">f4", true, &dims, &payload), Path::new("b.npy")).unwrap();
    assert_eq!(b.element, ElementType::F32);
    let mut expect = Vec::new();
    for i in 0..2 {
        for j in 0..3 {
            for k in 0..2 {
                expect.push(value(i, j, k) as f64);
            }
        }
    }
    assert_eq!(b.data, expect);
    // Integers are read unscaled.
    let u16s: Vec<u8> = [1u16, 65535].iter().flat_map(|v| v.to_le_bytes()).collect();
    let c = read_npy_bytes(&npy_bytes("<u2", false, &[2], &u16s), Path::new("u.npy")).unwrap();
    assert_eq!((c.data, c.element), (vec![1.0, 65535.0], ElementType::U16));
}

#[test]
fn npy_round_trips_in_f32_and_f64() {
    let dir = tmp_dir("npy");
    for element in [ElementType::F32, ElementType::F64] {
        let data: Vec<f64> = (0..24).map(|k| (k as f64 * 0.37).sin()).collect();
        let data = if element == ElementType::F32 {
            data.iter().map(|&v| v as f32 as f64).collect()
        } else {
            data
        };
        let a = ArrayData::new([2, 3, 4], data, element).unwrap();
        let path = dir.join(format!("{element:?}.npy"));
        write_npy(&path, &a).unwrap();
        assert_eq!(read_npy(&path).unwrap(), a);
        assert_eq!(read_array(&path).unwrap(), a);
    }
}

#[test]
fn bad_npy_files_are_typed_errors() {
    let p = Path::new("bad.npy");
    let good: Vec<u8> = [1.0f64, 2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
    let file = npy_bytes("<f8", false, &[2], &good);
    // Truncated anywhere: in the magic, the header or the data.
    for cut in [0, 3, 9, 40, file.len() - 1] {
        let e = read_npy_bytes(&file[..cut], p).unwrap_err();
        assert!(matches!(e, IoError::Corrupt { .. }), "cut {cut}: {e}");
    }
    let e = read_npy_bytes(&file[..file.len() - 1], p).unwrap_err();
    assert!(e.to_string().contains("truncated"), "{e}");
    // A shape whose size overflows, and one far larger than the data.
    for shape in [vec![usize::MAX, 4], vec![1 << 40]] {
        let e = read_npy_bytes(&npy_bytes("<f8", false, &shape, &good), p).unwrap_err();
        assert!(matches!(e, IoError::Corrupt { .. }), "{shape:?}: {e}");
    }
    // Unsupported dtypes.
    for descr in ["<c16", "|b1", "<U3"] {
        let e = read_npy_bytes(&npy_bytes(descr, false, &[1], &[0; 16]), p).unwrap_err();
        assert!(matches!(e, IoError::Unsupported { .. }), "{descr}: {e}");
    }
    // Garbage.
    assert!(read_npy_bytes(b"not an npy file at all", p).is_err());
    assert!(matches!(
        read_npy(Path::new("/nonexistent/clip/x.npy")),
        Err(IoError::Os { .. })
    ));
}

#[test]
fn png_round_trips_at_8_and_16_bits() {
    let dir = tmp_dir("png");
    let (rows, cols) = (5, 7);
    for (element, levels) in [(ElementType::U8, 255.0), (ElementType::U16, 65535.0)] {
        let data: Vec<f64> = (0..rows * cols)
            .map(|k| ((k * 37) % 101) as f64 / 100.0)
            .map(|v: f64| (v * levels).round() / levels)
            .collect();
        let a = ArrayData::new([rows, cols], data, element).unwrap();
        let path = dir.join(format!("{element:?}.png"));
        write_png(&path, &a).unwrap();
        let b = read_png(&path).unwrap();
        assert_eq!(b.shape.dims(), &[rows, cols]);
        assert_eq!(b.element, element);
        for (x, y) in a.data.iter().zip(&b.data) {
            assert!((x - y).abs() < 1e-12, "{element:?}");
        }
        write_array(&path, &a).unwrap();
        assert_eq!(read_array(&path).unwrap(), b);
    }
    // Out-of-range values are clipped, non-finite ones refused (and nothing written).
    let clipped = ArrayData::new([1, 2], vec![-0.5, 1.5], ElementType::U8).unwrap();
    let path = dir.join("clipped.png");
    write_png(&path, &clipped).unwrap();
    assert_eq!(read_png(&path).unwrap().data, vec![0.0, 1.0]);
    let nan = ArrayData::new([1, 2], vec![0.5, f64::NAN], ElementType::U8).unwrap();
    let path = dir.join("nan.png");
    assert!(matches!(
        write_png(&path, &nan),
        Err(IoError::InvalidData { .. })
    ));
    assert!(!path.exists());
    let cube = ArrayData::new([1, 2, 2], vec![0.0; 4], ElementType::U8).unwrap();
    assert!(write_png(&dir.join("cube.png"), &cube).is_err());
}

#[test]
fn bad_png_files_are_typed_errors() {
    let dir = tmp_dir("badpng");
    let path = dir.join("ok.png");
    write_png(
        &path,
        &ArrayData::new([4, 4], vec![0.5; 16], ElementType::U8).unwrap(),
    )
    .unwrap();
    let bytes = std::fs::read(&path).unwrap();
    // (Cutting only the IEND trailer leaves complete pixel data, which is accepted.)
    for cut in [0, 8, 20, bytes.len() / 2] {
        assert!(
            read_png_bytes(&bytes[..cut], Path::new("cut.png")).is_err(),
            "cut {cut}"
        );
    }
    // An RGB image is refused, not silently mixed.
    let rgb_path = dir.join("rgb.png");
    {
        let file = std::fs::File::create(&rgb_path).unwrap();
        let mut enc = png::Encoder::new(file, 2, 1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        w.write_image_data(&[1, 2, 3, 4, 5, 6]).unwrap();
    }
    assert!(matches!(
        read_png(&rgb_path),
        Err(IoError::Unsupported { .. })
    ));
}

#[test]
fn unknown_extensions_are_refused() {
    let a = ArrayData::new([1], vec![0.0], ElementType::F64).unwrap();
    assert!(matches!(
        write_array(Path::new("/tmp/x.jpg"), &a),
        Err(IoError::Unsupported { .. })
    ));
    assert!(read_array(Path::new("/tmp/x")).is_err());
}

/// Every input `cargo fuzz` found crashing or exhausting memory, kept under
/// `tests/data/fuzz_regressions/` with what its error must say (each file is listed here, and
/// every file there must be listed).
#[test]
fn fuzz_regressions_are_typed_errors() {
    // (file, reader, expected words of the error)
    let cases = [
        (
            "npy-v2-huge-header-length.npy",
            "npy",
            // A format-2 preamble declaring a 1.38 GB header: npyz allocated it before reading.
            "header length 1383792758 exceeds",
        ),
        (
            "npy-nested-brackets-parser-hang.npy",
            "npy",
            // Hundreds of nested '(' and '{': the header parser backtracked for minutes.
            "nests brackets deeper than 8",
        ),
        (
            "png-huge-declared-size.png",
            "png",
            // 85 bytes declaring 65286 x 32771 pixels: the reader allocated 4.3 GB for the frame (CRCs
            // recomputed: fuzz builds of the png crate skip the CRC check).
            "65286 x 32771 needs",
        ),
    ];
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz_regressions");
    let on_disk = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(on_disk, cases.len(), "every regression file has a case");
    for (name, reader, words) in cases {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).unwrap();
        let result = match reader {
            "npy" => clip_common::io::read_npy_bytes(&bytes, &path),
            _ => clip_common::io::read_png_bytes(&bytes, &path),
        };
        let err = result.expect_err(name).to_string();
        assert!(err.contains(words) && err.contains(name), "{name}: {err}");
    }
}
