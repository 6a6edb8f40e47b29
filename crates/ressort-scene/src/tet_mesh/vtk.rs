//! VTK unstructured grids ("The VTK User's Guide", file formats): the legacy `.vtk` format (ASCII; the 4.2
//! `CELLS m size` layout and the 5.1 `OFFSETS` / `CONNECTIVITY` one) and the XML `.vtu` format (`DataArray`
//! with `format="ascii"`, or `"binary"`: base64 with a UInt32 or UInt64 size header, raw or compressed by
//! `vtkZLibDataCompressor`). Cell type 10 is the tet; other cells are skipped.

use std::io::Read;

use super::tokens::Tokens;
use super::{ParseError, TetFile};

const VTK_TETRA: i64 = 10;
const VTK_QUADRATIC_TETRA: i64 = 24;

/// Tets of cells given by their types and vertex lists; `line` for the errors.
fn tets_of(
    types: &[i64],
    cells: &[Vec<i64>],
    vertices: usize,
    line: Option<usize>,
) -> Result<Vec<[usize; 4]>, ParseError> {
    if types.len() != cells.len() {
        return Err((line, format!("{} cell types for {} cells", types.len(), cells.len())));
    }
    let mut tets = Vec::new();
    for (&kind, cell) in types.iter().zip(cells) {
        if kind == VTK_QUADRATIC_TETRA {
            return Err((line, "quadratic (10-node) tets are not read: export linear tets".into()));
        }
        if kind != VTK_TETRA {
            continue;
        }
        let element = tets.len();
        if cell.len() != 4 {
            return Err((line, format!("tet {element} has {} vertices (a tet has 4)", cell.len())));
        }
        let mut tet = [0; 4];
        for (slot, &v) in tet.iter_mut().zip(cell) {
            if !(0..vertices as i64).contains(&v) {
                return Err((
                    line,
                    format!("tet {element} refers to point {v}; valid: 0 to {}", vertices.saturating_sub(1)),
                ));
            }
            *slot = v as usize;
        }
        tets.push(tet);
    }
    Ok(tets)
}

/// Cells from offsets `o₀ = 0, o₁, …, o_m` into the connectivity (cell k is `o_k .. o_k+1`).
fn split_offsets(offsets: &[i64], connectivity: &[i64], line: Option<usize>) -> Result<Vec<Vec<i64>>, ParseError> {
    offsets
        .windows(2)
        .map(|w| match (usize::try_from(w[0]), usize::try_from(w[1])) {
            (Ok(a), Ok(b)) if a <= b && b <= connectivity.len() => Ok(connectivity[a..b].to_vec()),
            _ => Err((line, "the cell offsets are not increasing within the connectivity".into())),
        })
        .collect()
}

/// A legacy `.vtk` file.
pub(crate) fn parse_legacy(text: &str) -> Result<TetFile, ParseError> {
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    if !header.starts_with("# vtk DataFile") {
        return Err((Some(1), "not a VTK legacy file: the first line must be \"# vtk DataFile Version …\"".into()));
    }
    let version_5 = header.split_whitespace().last().is_some_and(|v| v.starts_with('5'));
    let rest: String = text.lines().skip(2).map(|l| format!("{l}\n")).collect();
    let mut t = Tokens::new(&rest, false);
    let line = |t: &Tokens| t.line().map(|l| l + 2);
    let encoding = t.word("ASCII or BINARY")?;
    if encoding != "ASCII" {
        return Err((Some(3), format!("{encoding} .vtk files are not read: save it as ASCII")));
    }
    t.expect("DATASET").map_err(|(l, m)| (l.map(|l| l + 2), m))?;
    let kind = t.word("the dataset type")?;
    if kind != "UNSTRUCTURED_GRID" {
        return Err((line(&t), format!("DATASET {kind}: only UNSTRUCTURED_GRID holds tets")));
    }
    let (mut vertices, mut cells, mut types) = (Vec::new(), Vec::new(), Vec::new());
    let fix = |(l, m): ParseError| (l.map(|l| l + 2), m);
    while !t.at_end() {
        let at = line(&t);
        match t.word("a section").map_err(fix)? {
            "POINTS" => {
                let n = t.count("the number of points").map_err(fix)?;
                t.word("the point type").map_err(fix)?;
                for _ in 0..n {
                    vertices.push(t.point("a point coordinate").map_err(fix)?);
                }
            }
            "CELLS" if version_5 => {
                let offsets = t.count("the number of offsets").map_err(fix)?;
                let connectivity = t.count("the connectivity size").map_err(fix)?;
                t.expect("OFFSETS").map_err(fix)?;
                t.word("the offset type").map_err(fix)?;
                let o: Vec<i64> =
                    (0..offsets).map(|_| t.integer("an offset")).collect::<Result<_, _>>().map_err(fix)?;
                t.expect("CONNECTIVITY").map_err(fix)?;
                t.word("the connectivity type").map_err(fix)?;
                let c: Vec<i64> =
                    (0..connectivity).map(|_| t.integer("a cell's point")).collect::<Result<_, _>>().map_err(fix)?;
                cells = split_offsets(&o, &c, at)?;
            }
            "CELLS" => {
                let n = t.count("the number of cells").map_err(fix)?;
                t.count("the cell list size").map_err(fix)?;
                for _ in 0..n {
                    let k = t.count("a cell's size").map_err(fix)?;
                    cells.push((0..k).map(|_| t.integer("a cell's point")).collect::<Result<_, _>>().map_err(fix)?);
                }
            }
            "CELL_TYPES" => {
                let n = t.count("the number of cell types").map_err(fix)?;
                types = (0..n).map(|_| t.integer("a cell type")).collect::<Result<_, _>>().map_err(fix)?;
            }
            // Point and cell data follow the geometry: nothing more to read.
            "POINT_DATA" | "CELL_DATA" | "FIELD" => break,
            other => return Err((at, format!("unexpected {other:?} in an unstructured grid"))),
        }
    }
    let tets = tets_of(&types, &cells, vertices.len(), None)?;
    Ok(TetFile { vertices, tets })
}

/// One `<DataArray …>…</DataArray>` of a `.vtu` file: its attributes, its text and the line it starts on.
struct DataArray<'a> {
    attributes: Vec<(&'a str, &'a str)>,
    content: &'a str,
    start: usize,
    line: usize,
}

impl DataArray<'_> {
    fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes.iter().find(|(k, _)| *k == name).map(|(_, v)| *v)
    }
}

/// The attributes `key="value"` of a tag's text.
fn attributes(tag: &str) -> Vec<(&str, &str)> {
    let mut out = Vec::new();
    let mut rest = tag;
    while let Some(eq) = rest.find('=') {
        let key = rest[..eq].split_whitespace().last().unwrap_or("");
        let after = rest[eq + 1..].trim_start();
        let Some(quote) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else { break };
        let Some(end) = after[1..].find(quote) else { break };
        out.push((key, &after[1..1 + end]));
        rest = &after[end + 2..];
    }
    out
}

fn data_arrays(text: &str) -> Vec<DataArray<'_>> {
    let mut arrays = Vec::new();
    let mut from = 0;
    while let Some(open) = text[from..].find("<DataArray").map(|k| k + from) {
        let Some(close) = text[open..].find('>').map(|k| k + open) else { break };
        let tag = &text[open + "<DataArray".len()..close];
        let (content, next) = if tag.ends_with('/') {
            ("", close + 1)
        } else {
            let end = text[close..].find("</DataArray>").map(|k| k + close).unwrap_or(text.len());
            (&text[close + 1..end], end)
        };
        let line = text[..open].matches('\n').count() + 1;
        arrays.push(DataArray { attributes: attributes(tag.trim_end_matches('/')), content, start: open, line });
        from = next;
    }
    arrays
}

/// The first `<name …>` … `</name>` byte range of `text`.
fn section(text: &str, name: &str) -> Option<(usize, usize)> {
    let open = text.find(&format!("<{name}"))?;
    let close = text[open..].find(&format!("</{name}>"))? + open;
    Some((open, close))
}

/// A data array's values as numbers (ASCII, or decoded from binary by its `type`).
fn values(array: &DataArray, compressed: bool, header_u64: bool) -> Result<Vec<f64>, ParseError> {
    let line = Some(array.line);
    match array.attribute("format").unwrap_or("ascii") {
        "ascii" => array
            .content
            .split_whitespace()
            .map(|t| t.parse::<f64>().map_err(|_| (line, format!("{t:?} is not a number"))))
            .collect(),
        "binary" => {
            let bytes = decode_binary(array.content.trim(), compressed, header_u64).map_err(|m| (line, m))?;
            let kind = array.attribute("type").unwrap_or("");
            numbers_of(&bytes, kind).ok_or_else(|| (line, format!("a binary DataArray of type {kind:?} is not read")))
        }
        "appended" => Err((
            line,
            "appended data is not read: write the arrays inline (meshio: binary=False, or VTK's ascii or binary \
             format)"
                .into(),
        )),
        other => Err((line, format!("DataArray format {other:?} is not known; valid: ascii, binary"))),
    }
}

fn numbers_of(bytes: &[u8], kind: &str) -> Option<Vec<f64>> {
    macro_rules! read {
        ($t:ty) => {
            bytes
                .chunks_exact(std::mem::size_of::<$t>())
                .map(|c| <$t>::from_le_bytes(c.try_into().unwrap()) as f64)
                .collect()
        };
    }
    Some(match kind {
        "Float64" => read!(f64),
        "Float32" => read!(f32),
        "Int64" => read!(i64),
        "Int32" => read!(i32),
        "UInt64" => read!(u64),
        "UInt32" => read!(u32),
        "Int8" => read!(i8),
        "UInt8" => read!(u8),
        "Int16" => read!(i16),
        "UInt16" => read!(u16),
        _ => return None,
    })
}

/// Inline binary data: base64 of a size header and the data (raw), or of a block header and then, encoded
/// apart, the zlib-compressed blocks.
fn decode_binary(text: &str, compressed: bool, header_u64: bool) -> Result<Vec<u8>, String> {
    let size = if header_u64 { 8 } else { 4 };
    let int = |b: &[u8]| -> usize {
        if header_u64 {
            u64::from_le_bytes(b.try_into().unwrap()) as usize
        } else {
            u32::from_le_bytes(b.try_into().unwrap()) as usize
        }
    };
    if !compressed {
        let raw = base64(text)?;
        let n = int(raw.get(..size).ok_or("the binary data is shorter than its header")?);
        return raw.get(size..size + n).map(<[u8]>::to_vec).ok_or_else(|| "the binary data is cut short".into());
    }
    // [blocks, block size, last block size, compressed sizes…]: the first three integers tell its length.
    let first = base64(text.get(..4 * size).ok_or("the compressed header is cut short")?)?;
    let blocks = int(&first[..size]);
    let header_bytes = (3 + blocks) * size;
    let header_chars = header_bytes.div_ceil(3) * 4;
    let header = base64(text.get(..header_chars).ok_or("the compressed header is cut short")?)?;
    let data = base64(&text[header_chars..])?;
    let mut out = Vec::new();
    let mut at = 0;
    for b in 0..blocks {
        let n = int(&header[(3 + b) * size..(4 + b) * size]);
        let block = data.get(at..at + n).ok_or("a compressed block is cut short")?;
        flate2::read::ZlibDecoder::new(block).read_to_end(&mut out).map_err(|e| format!("a zlib block: {e}"))?;
        at += n;
    }
    Ok(out)
}

/// Standard base64 (RFC 4648), padding allowed, whitespace skipped.
fn base64(text: &str) -> Result<Vec<u8>, String> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0);
    for c in text.bytes().filter(|c| !c.is_ascii_whitespace()) {
        if c == b'=' {
            break;
        }
        acc = (acc << 6) | value(c).ok_or_else(|| format!("{:?} is not base64", c as char))?;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

/// A `.vtu` file.
pub(crate) fn parse_xml(text: &str) -> Result<TetFile, ParseError> {
    let Some(root) = text.find("<VTKFile") else {
        return Err((None, "not a VTK XML file: no <VTKFile> element".into()));
    };
    let root_tag = &text[root..text[root..].find('>').map(|k| k + root).unwrap_or(text.len())];
    let root_attributes = attributes(root_tag);
    let get = |k: &str| root_attributes.iter().find(|(a, _)| *a == k).map(|(_, v)| *v);
    if get("type") != Some("UnstructuredGrid") {
        return Err((
            Some(1),
            format!("a VTK XML file of type {:?}: only UnstructuredGrid holds tets", get("type").unwrap_or("")),
        ));
    }
    let compressed = get("compressor").is_some();
    let header_u64 = get("header_type") == Some("UInt64");
    let (points, cells) = match (section(text, "Points"), section(text, "Cells")) {
        (Some(p), Some(c)) => (p, c),
        _ => return Err((None, "the grid needs a <Points> and a <Cells> section".into())),
    };
    let arrays = data_arrays(text);
    let inside = |a: &DataArray, (open, close): (usize, usize)| a.start > open && a.start < close;
    let point_array = arrays.iter().find(|a| inside(a, points)).ok_or((None, "<Points> has no DataArray".into()))?;
    let named = |name: &str| {
        arrays
            .iter()
            .find(|a| inside(a, cells) && a.attribute("Name") == Some(name))
            .ok_or_else(|| (None, format!("<Cells> has no DataArray Name=\"{name}\"")))
    };
    let coordinates = values(point_array, compressed, header_u64)?;
    if coordinates.len() % 3 != 0 {
        return Err((Some(point_array.line), format!("{} point coordinates: not a multiple of 3", coordinates.len())));
    }
    let vertices: Vec<[f64; 3]> = coordinates.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    if let Some(v) = vertices.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        return Err((Some(point_array.line), format!("point {v} has a coordinate that is not finite")));
    }
    let as_ints = |a: &DataArray| -> Result<Vec<i64>, ParseError> {
        Ok(values(a, compressed, header_u64)?.into_iter().map(|v| v as i64).collect())
    };
    let connectivity_array = named("connectivity")?;
    let connectivity = as_ints(connectivity_array)?;
    let mut offsets = vec![0];
    offsets.extend(as_ints(named("offsets")?)?);
    let types = as_ints(named("types")?)?;
    let line = Some(connectivity_array.line);
    let cells = split_offsets(&offsets, &connectivity, line)?;
    let tets = tets_of(&types, &cells, vertices.len(), line)?;
    Ok(TetFile { vertices, tets })
}
