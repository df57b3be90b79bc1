//! PLY point clouds (Turk's Polygon File Format), written and read for [`PointCloud`]s.
//!
//! The writer emits one `vertex` element with the properties
//!
//! ```text
//! double x, y, z            always (metres)
//! float  nx, ny, nz         when the cloud has normals
//! float  reflectance        when the cloud has reflectance
//! ```
//!
//! in ASCII (`format ascii 1.0`, coordinates printed with the shortest decimal that reads back to
//! the same `f64`) or binary (`format binary_little_endian 1.0`). MeshLab, CloudCompare and Open3D
//! read both; CloudCompare shows `reflectance` as a scalar field.
//!
//! The reader takes what the writer writes and the common variants: any scalar property type
//! (`char` ... `double`, or `int8` ... `float64`), properties in any order, `intensity` for
//! `reflectance`, comments and `obj_info` lines, and other elements before or after `vertex` as
//! long as those before it have no list properties in a binary file (their size is then fixed).
//! Big-endian files are refused as unsupported.

use std::io::Write;
use std::path::Path;

use super::{write_atomically, IoError};
use crate::point_cloud::PointCloud;

/// The encoding of a PLY file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyFormat {
    /// Text, one point per line: readable, about 2-3x larger.
    Ascii,
    /// Little-endian binary: 24 bytes a point for the coordinates (+ 12 for normals, + 4 for
    /// reflectance).
    #[default]
    BinaryLittleEndian,
}

/// Writes `cloud` to `path` as PLY, atomically (nothing is left at `path` on an error).
///
/// # Errors
/// [`IoError::Os`] when the file cannot be written.
pub fn write_ply(path: &Path, cloud: &PointCloud, format: PlyFormat) -> Result<(), IoError> {
    write_atomically(path, |w| write_ply_to(w, cloud, format))
}

/// Writes `cloud` as PLY into `w` (see [`write_ply`]).
///
/// # Errors
/// The writer's.
pub fn write_ply_to(
    w: &mut dyn Write,
    cloud: &PointCloud,
    format: PlyFormat,
) -> std::io::Result<()> {
    let normals = cloud.normals();
    let reflectance = cloud.reflectance();
    let name = match format {
        PlyFormat::Ascii => "ascii",
        PlyFormat::BinaryLittleEndian => "binary_little_endian",
    };
    writeln!(w, "ply\nformat {name} 1.0\ncomment written by clip")?;
    writeln!(w, "element vertex {}", cloud.len())?;
    writeln!(w, "property double x\nproperty double y\nproperty double z")?;
    if normals.is_some() {
        writeln!(w, "property float nx\nproperty float ny\nproperty float nz")?;
    }
    if reflectance.is_some() {
        writeln!(w, "property float reflectance")?;
    }
    writeln!(w, "end_header")?;
    for (i, p) in cloud.points().iter().enumerate() {
        let n = normals.map(|n| n[i].map(|c| c as f32));
        let r = reflectance.map(|r| r[i] as f32);
        match format {
            PlyFormat::Ascii => {
                write!(w, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
                if let Some(n) = n {
                    write!(w, " {:?} {:?} {:?}", n[0], n[1], n[2])?;
                }
                if let Some(r) = r {
                    write!(w, " {r:?}")?;
                }
                writeln!(w)?;
            }
            PlyFormat::BinaryLittleEndian => {
                for c in p {
                    w.write_all(&c.to_le_bytes())?;
                }
                for c in n.iter().flatten() {
                    w.write_all(&c.to_le_bytes())?;
                }
                if let Some(r) = r {
                    w.write_all(&r.to_le_bytes())?;
                }
            }
        }
    }
    Ok(())
}

/// Reads a PLY point cloud from `path` (see the module documentation for what is accepted).
///
/// # Errors
/// [`IoError::Os`] when the file cannot be read, [`IoError::Corrupt`] for a malformed header or
/// body (truncated data, a count that does not match, a non-finite coordinate, no `x`, `y`, `z`),
/// [`IoError::Unsupported`] for big-endian files and list properties where their size is needed.
pub fn read_ply(path: &Path) -> Result<PointCloud, IoError> {
    let bytes = std::fs::read(path).map_err(|cause| IoError::Os {
        path: path.to_path_buf(),
        cause,
    })?;
    read_ply_bytes(&bytes, path)
}

/// [`read_ply`] on the bytes of a file (`path` names it in errors).
///
/// # Errors
/// As [`read_ply`].
pub fn read_ply_bytes(bytes: &[u8], path: &Path) -> Result<PointCloud, IoError> {
    let corrupt = |reason: String| HeaderError::Corrupt(reason).into_io(path);
    let header = parse_header(bytes).map_err(|e| e.into_io(path))?;
    let vertex = header
        .elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(|| corrupt("no vertex element".into()))?;
    let columns = VertexColumns::find(&header.elements[vertex]).map_err(corrupt)?;
    let body = &bytes[header.body_start..];
    let rows = match header.format {
        PlyFormat::Ascii => read_ascii_rows(body, &header.elements, vertex).map_err(corrupt)?,
        PlyFormat::BinaryLittleEndian => {
            read_binary_rows(body, &header.elements, vertex).map_err(|e| e.into_io(path))?
        }
    };
    columns
        .cloud(&rows, header.elements[vertex].properties.len())
        .map_err(corrupt)
}

/// The scalar types of PLY properties.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PlyType {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl PlyType {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => PlyType::I8,
            "uchar" | "uint8" => PlyType::U8,
            "short" | "int16" => PlyType::I16,
            "ushort" | "uint16" => PlyType::U16,
            "int" | "int32" => PlyType::I32,
            "uint" | "uint32" => PlyType::U32,
            "float" | "float32" => PlyType::F32,
            "double" | "float64" => PlyType::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            PlyType::I8 | PlyType::U8 => 1,
            PlyType::I16 | PlyType::U16 => 2,
            PlyType::I32 | PlyType::U32 | PlyType::F32 => 4,
            PlyType::F64 => 8,
        }
    }

    /// The little-endian value at the start of `b` (`b.len() >= self.size()`).
    fn read_le(self, b: &[u8]) -> f64 {
        match self {
            PlyType::I8 => f64::from(b[0] as i8),
            PlyType::U8 => f64::from(b[0]),
            PlyType::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
            PlyType::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
            PlyType::I32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            PlyType::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            PlyType::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            PlyType::F64 => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        }
    }
}

/// One property of an element: a scalar, or a list (count type, item type).
#[derive(Debug, Clone, PartialEq)]
enum Property {
    Scalar { name: String, ty: PlyType },
    List { count: PlyType, item: PlyType },
}

#[derive(Debug, Clone, PartialEq)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

#[derive(Debug)]
struct Header {
    format: PlyFormat,
    elements: Vec<Element>,
    body_start: usize,
}

enum HeaderError {
    Corrupt(String),
    Unsupported(String),
}

impl HeaderError {
    /// The I/O error naming `path`.
    fn into_io(self, path: &Path) -> IoError {
        let path = path.to_path_buf();
        match self {
            HeaderError::Corrupt(reason) => IoError::Corrupt {
                path,
                format: "PLY",
                reason,
            },
            HeaderError::Unsupported(what) => IoError::Unsupported { path, what },
        }
    }
}

/// Header lines above this are refused (a binary file without `end_header`).
const MAX_HEADER_BYTES: usize = 1 << 16;

fn parse_header(bytes: &[u8]) -> Result<Header, HeaderError> {
    let corrupt = |r: &str| HeaderError::Corrupt(r.to_string());
    let mut at = 0;
    let mut next_line = || -> Result<&str, HeaderError> {
        let rest = &bytes[at.min(bytes.len())..];
        let end = rest
            .iter()
            .take(MAX_HEADER_BYTES)
            .position(|&c| c == b'\n')
            .ok_or_else(|| corrupt("the header does not end (no end_header line)"))?;
        at += end + 1;
        std::str::from_utf8(&rest[..end])
            .map(|s| s.trim_end_matches('\r'))
            .map_err(|_| corrupt("the header is not text"))
    };
    if next_line()?.trim() != "ply" {
        return Err(corrupt("the first line is not 'ply'"));
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let line = next_line()?;
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["end_header"] => break,
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, version] => {
                if *version != "1.0" {
                    return Err(HeaderError::Unsupported(format!("PLY version {version}")));
                }
                format = Some(match *f {
                    "ascii" => PlyFormat::Ascii,
                    "binary_little_endian" => PlyFormat::BinaryLittleEndian,
                    "binary_big_endian" => {
                        return Err(HeaderError::Unsupported("big-endian PLY".into()))
                    }
                    other => return Err(HeaderError::Corrupt(format!("format '{other}'"))),
                });
            }
            ["element", name, count] => elements.push(Element {
                name: name.to_string(),
                count: count
                    .parse()
                    .map_err(|_| HeaderError::Corrupt(format!("element count '{count}'")))?,
                properties: Vec::new(),
            }),
            ["property", "list", count, item, _name] => {
                let (Some(count), Some(item)) = (PlyType::parse(count), PlyType::parse(item))
                else {
                    return Err(HeaderError::Corrupt(format!("property '{line}'")));
                };
                elements
                    .last_mut()
                    .ok_or_else(|| corrupt("a property before any element"))?
                    .properties
                    .push(Property::List { count, item });
            }
            ["property", ty, name] => {
                let ty = PlyType::parse(ty)
                    .ok_or_else(|| HeaderError::Corrupt(format!("property type '{ty}'")))?;
                elements
                    .last_mut()
                    .ok_or_else(|| corrupt("a property before any element"))?
                    .properties
                    .push(Property::Scalar {
                        name: name.to_string(),
                        ty,
                    });
            }
            _ => return Err(HeaderError::Corrupt(format!("header line '{line}'"))),
        }
    }
    Ok(Header {
        format: format.ok_or_else(|| corrupt("no format line"))?,
        elements,
        body_start: at,
    })
}

/// The vertex element's rows, `properties` values each (list properties are refused there).
fn read_ascii_rows(body: &[u8], elements: &[Element], vertex: usize) -> Result<Vec<f64>, String> {
    let text = std::str::from_utf8(body).map_err(|_| "the body is not text".to_string())?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    // Elements before the vertex: one line per item, whatever it holds.
    for e in &elements[..vertex] {
        for _ in 0..e.count {
            lines
                .next()
                .ok_or_else(|| format!("the file ends inside element '{}'", e.name))?;
        }
    }
    let e = &elements[vertex];
    let width = scalar_width(e)?;
    let mut rows = Vec::with_capacity(e.count.min(1 << 24) * width);
    for i in 0..e.count {
        let line = lines
            .next()
            .ok_or_else(|| format!("the file ends at vertex {i} of {}", e.count))?;
        let before = rows.len();
        for word in line.split_whitespace() {
            rows.push(
                word.parse::<f64>()
                    .map_err(|_| format!("vertex {i}: '{word}' is not a number"))?,
            );
        }
        if rows.len() - before != width {
            return Err(format!(
                "vertex {i} has {} values, the header declares {width}",
                rows.len() - before
            ));
        }
    }
    Ok(rows)
}

fn read_binary_rows(
    body: &[u8],
    elements: &[Element],
    vertex: usize,
) -> Result<Vec<f64>, HeaderError> {
    let mut at = 0usize;
    for e in &elements[..vertex] {
        let mut size = 0usize;
        for p in &e.properties {
            match p {
                Property::Scalar { ty, .. } => size += ty.size(),
                Property::List { .. } => {
                    return Err(HeaderError::Unsupported(format!(
                        "list properties in element '{}' before the vertices of a binary file",
                        e.name
                    )))
                }
            }
        }
        at = size
            .checked_mul(e.count)
            .and_then(|s| s.checked_add(at))
            .ok_or_else(|| HeaderError::Corrupt(format!("element '{}' is too large", e.name)))?;
    }
    let e = &elements[vertex];
    let width = scalar_width(e).map_err(HeaderError::Corrupt)?;
    let types: Vec<PlyType> = e
        .properties
        .iter()
        .filter_map(|p| match p {
            Property::Scalar { ty, .. } => Some(*ty),
            Property::List { .. } => None,
        })
        .collect();
    let row_size: usize = types.iter().map(|t| t.size()).sum();
    let need = row_size
        .checked_mul(e.count)
        .and_then(|s| s.checked_add(at))
        .ok_or_else(|| HeaderError::Corrupt("the vertex element is too large".into()))?;
    if body.len() < need {
        return Err(HeaderError::Corrupt(format!(
            "truncated: {} bytes of vertex data, {} needed for {} vertices",
            body.len().saturating_sub(at),
            need - at,
            e.count
        )));
    }
    let mut rows = Vec::with_capacity(e.count * width);
    for row in body[at..need].chunks_exact(row_size.max(1)).take(e.count) {
        let mut off = 0;
        for t in &types {
            rows.push(t.read_le(&row[off..]));
            off += t.size();
        }
    }
    Ok(rows)
}

/// The number of scalar properties of the vertex element (a list property there is refused).
fn scalar_width(e: &Element) -> Result<usize, String> {
    if e.properties
        .iter()
        .any(|p| matches!(p, Property::List { .. }))
    {
        return Err("a list property in the vertex element".into());
    }
    Ok(e.properties.len())
}

/// Where the attributes of a [`PointCloud`] sit in a vertex row.
struct VertexColumns {
    xyz: [usize; 3],
    normals: Option<[usize; 3]>,
    reflectance: Option<usize>,
}

impl VertexColumns {
    fn find(e: &Element) -> Result<Self, String> {
        let col = |names: &[&str]| {
            e.properties.iter().position(
                |p| matches!(p, Property::Scalar { name, .. } if names.contains(&name.as_str())),
            )
        };
        let (Some(x), Some(y), Some(z)) = (col(&["x"]), col(&["y"]), col(&["z"])) else {
            return Err("the vertices have no x, y and z".into());
        };
        let normals = match (col(&["nx"]), col(&["ny"]), col(&["nz"])) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            _ => None,
        };
        Ok(VertexColumns {
            xyz: [x, y, z],
            normals,
            reflectance: col(&["reflectance", "intensity"]),
        })
    }

    fn cloud(&self, rows: &[f64], width: usize) -> Result<PointCloud, String> {
        let pick = |cols: [usize; 3]| -> Vec<[f64; 3]> {
            rows.chunks_exact(width.max(1))
                .map(|r| cols.map(|c| r[c]))
                .collect()
        };
        let points = pick(self.xyz);
        let mut cloud = PointCloud::new(points).map_err(|e| e.to_string())?;
        if let Some(cols) = self.normals {
            // A zero normal (some tools write 0 0 0 for "none") drops the normals.
            let normals = pick(cols);
            if normals.iter().all(|n| n.iter().any(|&c| c != 0.0)) {
                cloud = cloud.with_normals(normals).map_err(|e| e.to_string())?;
            }
        }
        if let Some(c) = self.reflectance {
            let r = rows.chunks_exact(width.max(1)).map(|r| r[c]).collect();
            cloud = cloud.with_reflectance(r).map_err(|e| e.to_string())?;
        }
        Ok(cloud)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> PointCloud {
        let points: Vec<[f64; 3]> = (0..50)
            .map(|i| {
                let t = i as f64 * 0.37;
                [
                    t.cos() * 1.5,
                    t.sin() * 0.1 - 3.0,
                    0.5 + 1e-7 * i as f64 + t,
                ]
            })
            .collect();
        let normals = points.iter().map(|p| [p[0], 1.0, -p[2]]).collect();
        let reflectance = (0..50).map(|i| 0.25 * i as f64).collect();
        PointCloud::new(points)
            .unwrap()
            .with_normals(normals)
            .unwrap()
            .with_reflectance(reflectance)
            .unwrap()
    }

    fn bytes(cloud: &PointCloud, f: PlyFormat) -> Vec<u8> {
        let mut out = Vec::new();
        write_ply_to(&mut out, cloud, f).unwrap();
        out
    }

    #[test]
    fn both_formats_round_trip_coordinates_exactly_and_attributes_to_f32() {
        let c = sample();
        for f in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian] {
            let back = read_ply_bytes(&bytes(&c, f), Path::new("t.ply")).unwrap();
            assert_eq!(back.points(), c.points(), "{f:?}");
            for (a, b) in back.normals().unwrap().iter().zip(c.normals().unwrap()) {
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() <= 2e-7, "{f:?} {a:?} {b:?}");
                }
            }
            for (a, b) in back
                .reflectance()
                .unwrap()
                .iter()
                .zip(c.reflectance().unwrap())
            {
                assert!((a - b).abs() <= 1e-7 * b.abs(), "{f:?}");
            }
        }
        // Binary size: the header plus 24 + 12 + 4 bytes a point.
        let b = bytes(&c, PlyFormat::BinaryLittleEndian);
        let header = b.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        assert_eq!(b.len() - header, 50 * 40);
        // Coordinates only.
        let plain = PointCloud::new(c.points().to_vec()).unwrap();
        let back = read_ply_bytes(&bytes(&plain, PlyFormat::Ascii), Path::new("p")).unwrap();
        assert_eq!(back, plain);
    }

    #[test]
    fn a_hand_written_file_of_another_tool_is_read() {
        // Float coordinates after a colour, an intensity, a face element after the vertices.
        let text = "ply\r\nformat ascii 1.0\r\ncomment other tool\r\nelement vertex 2\r\n\
                    property uchar red\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n\
                    property float intensity\r\nelement face 1\r\nproperty list uchar int vertex_indices\r\n\
                    end_header\r\n255 1 2 3 0.5\r\n0 -1 -2 -3.5 2\r\n3 0 1 1\r\n";
        let c = read_ply_bytes(text.as_bytes(), Path::new("o.ply")).unwrap();
        assert_eq!(c.points(), &[[1.0, 2.0, 3.0], [-1.0, -2.0, -3.5]]);
        assert_eq!(c.reflectance().unwrap(), &[0.5, 2.0]);
        assert!(c.normals().is_none());
        // Binary with an element of fixed size before the vertices, int16 coordinates.
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement camera 1\nproperty float f\n\
                      element vertex 2\nproperty short x\nproperty short y\nproperty short z\nend_header\n"
            .to_vec();
        b.extend_from_slice(&1.5f32.to_le_bytes());
        for v in [1i16, -2, 3, 400, 5, -6] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        let c = read_ply_bytes(&b, Path::new("b.ply")).unwrap();
        assert_eq!(c.points(), &[[1.0, -2.0, 3.0], [400.0, 5.0, -6.0]]);
    }

    #[test]
    fn malformed_files_are_typed_errors() {
        let good = bytes(&sample(), PlyFormat::BinaryLittleEndian);
        let p = Path::new("bad.ply");
        let corrupt = |b: &[u8], needle: &str| match read_ply_bytes(b, p) {
            Err(IoError::Corrupt { reason, .. }) => {
                assert!(reason.contains(needle), "{reason} lacks {needle}")
            }
            other => panic!("expected Corrupt({needle}), got {other:?}"),
        };
        corrupt(&good[..good.len() - 3], "truncated");
        corrupt(b"plx\n", "first line");
        corrupt(b"ply\nformat ascii 1.0\nelement vertex 1\n", "does not end");
        corrupt(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
            "no x, y and z",
        );
        corrupt(
            b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n",
            "ends at vertex 1",
        );
        corrupt(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 nan 3\n",
            "finite",
        );
        corrupt(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2\n",
            "2 values",
        );
        corrupt(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
            "property type",
        );
        assert!(matches!(
            read_ply_bytes(b"ply\nformat binary_big_endian 1.0\nend_header\n", p),
            Err(IoError::Unsupported { .. })
        ));
        assert!(matches!(
            read_ply_bytes(
                b"ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uchar int v\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
                p
            ),
            Err(IoError::Unsupported { .. })
        ));
    }

    #[test]
    fn a_failed_write_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("clip-ply-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("cloud.ply");
        write_ply(&path, &sample(), PlyFormat::Ascii).unwrap();
        assert_eq!(read_ply(&path).unwrap().len(), 50);
        let missing = dir.join("no/such/folder/cloud.ply");
        assert!(matches!(
            write_ply(&missing, &sample(), PlyFormat::Ascii),
            Err(IoError::Os { .. })
        ));
        assert!(!missing.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
