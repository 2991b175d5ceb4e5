//! PLY through `ply-rs-bw`: ASCII, binary little and big endian. Vertices `x y z` (any scalar
//! type), optional `nx ny nz` and `u v` / `s t` / `texture_u texture_v`; faces
//! `vertex_indices` or `vertex_index`, a list of integers of any width, triangulated as fans.
//!
//! The header is checked by hand first (ASCII text, no duplicate names, the properties this
//! loader needs, counts within limits and within what the body can hold), so that a wrong
//! count or a truncated body is reported before anything is allocated. Elements are then read
//! one at a time, so each error names its element (`vertex 7`, `face 12`).

use std::io::{BufRead, Cursor};
use std::path::Path;

use ply_rs_bw::parser::{ParseError, Parser, Reader};
use ply_rs_bw::ply::{ElementDef, Encoding, Header, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType};

use super::{check_sizes, read_file, MeshCheck, MeshError, TriangleMesh};

const U_NAMES: [&str; 4] = ["u", "s", "texture_u", "texture_s"];
const V_NAMES: [&str; 4] = ["v", "t", "texture_v", "texture_t"];
const FACE_LISTS: [&str; 2] = ["vertex_indices", "vertex_index"];

/// Loads a PLY file.
pub(super) fn load(path: &Path, file: &str, check: MeshCheck) -> Result<TriangleMesh, MeshError> {
    let bytes = read_file(path, file)?;
    let (header_len, element_lines, property_lines) = scan_header(&bytes, file)?;
    let mut reader = Reader::new(Cursor::new(&bytes[..header_len]));
    let header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| crate_error(file, None, &e))?;
    let properties: usize = header.elements.values().map(|e| e.properties.len()).sum();
    if header.elements.len() != element_lines || properties != property_lines {
        return Err(MeshError::whole(file, "the header repeats an element or property name"));
    }
    let body = &bytes[header_len..];
    let layout = Layout::new(&header, file, check)?;
    check_body_size(&header, body, file)?;
    read_body(&header, &layout, body, file)
}

/// What the header says about the vertex and face elements.
struct Layout {
    vertices: usize,
    normals: bool,
    uvs: bool,
}

impl Layout {
    fn new(header: &Header, file: &str, check: MeshCheck) -> Result<Self, MeshError> {
        let Some(vertex) = header.elements.get("vertex") else {
            return Err(MeshError::whole(file, "the header has no `element vertex`"));
        };
        let scalar = |name: &str| matches!(vertex.properties.get(name), Some(p) if matches!(p.data_type, PropertyType::Scalar(_)));
        if let Some(missing) = ["x", "y", "z"].into_iter().find(|n| !scalar(n)) {
            let msg = format!("the vertex element has no scalar property `{missing}` (expected x, y, z)");
            return Err(MeshError::whole(file, msg));
        }
        if let Some(face) = header.elements.get("face") {
            let list = FACE_LISTS.iter().find_map(|n| face.properties.get(*n));
            let ok = list.is_some_and(|p| matches!(&p.data_type, PropertyType::List(_, t) if !is_float(t)));
            if !ok {
                let msg = "the face element has no `vertex_indices` (or `vertex_index`) list of integers";
                return Err(MeshError::whole(file, msg));
            }
            check_sizes(file, face.count as u64, vertex.count as u64, check)?;
        } else {
            check_sizes(file, 0, vertex.count as u64, check)?;
        }
        Ok(Layout {
            vertices: vertex.count,
            normals: ["nx", "ny", "nz"].into_iter().all(scalar),
            uvs: U_NAMES.into_iter().any(scalar) && V_NAMES.into_iter().any(scalar),
        })
    }
}

fn is_float(t: &ScalarType) -> bool {
    matches!(t, ScalarType::Float | ScalarType::Double)
}

fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Checks that the header is ASCII text starting with `ply` and ending with `end_header`;
/// returns its length in bytes and how many `element` and `property` lines it has.
fn scan_header(bytes: &[u8], file: &str) -> Result<(usize, usize, usize), MeshError> {
    let (mut offset, mut elements, mut properties) = (0, 0, 0);
    for (i, raw) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        offset += raw.len();
        let Ok(line) = std::str::from_utf8(raw) else {
            return Err(MeshError::at(
                file,
                format!("line {}", i + 1),
                "the header is not ASCII text",
            ));
        };
        let line = line.trim_end();
        if i == 0 && line != "ply" {
            return Err(MeshError::at(file, "line 1", "not a PLY file (expected `ply`)"));
        }
        match line.split_whitespace().next() {
            Some("element") => elements += 1,
            Some("property") => properties += 1,
            _ if line == "end_header" => return Ok((offset, elements, properties)),
            _ => {}
        }
    }
    Err(MeshError::whole(
        file,
        "the header has no `end_header` line (truncated file?)",
    ))
}

/// Rejects counts the body cannot hold: in binary, each element needs at least the sizes of
/// its scalars and list counts; in ASCII, one line.
fn check_body_size(header: &Header, body: &[u8], file: &str) -> Result<(), MeshError> {
    let binary = !matches!(header.encoding, Encoding::Ascii);
    let available = if binary {
        body.len()
    } else {
        body.split(|&b| b == b'\n').count() - usize::from(body.is_empty() || body.ends_with(b"\n"))
    };
    let mut used = 0usize;
    for def in header.elements.values() {
        let (size, fixed) = if binary { min_size(def) } else { (1, true) };
        let need = def.count.saturating_mul(size);
        if used.saturating_add(need) <= available {
            used += need;
            continue;
        }
        let left = available - used;
        let unit = if binary { "bytes" } else { "lines" };
        let (element, each) = if !binary {
            (format!("{} {left}", def.name), "one line".to_string())
        } else if fixed {
            (format!("{} {}", def.name, left / size.max(1)), format!("{size} {unit}"))
        } else {
            (def.name.clone(), format!("at least {size} {unit}"))
        };
        let msg = format!(
            "the file ends early: the header declares {} `{}` elements of {each} each, but only {left} {unit} are left (truncated file or wrong count)",
            def.count, def.name
        );
        return Err(MeshError::at(file, element, msg));
    }
    Ok(())
}

/// The smallest binary size of one element, and whether every element has that size.
fn min_size(def: &ElementDef) -> (usize, bool) {
    let mut size = 0;
    let mut fixed = true;
    for p in def.properties.values() {
        match &p.data_type {
            PropertyType::Scalar(t) => size += scalar_size(t),
            PropertyType::List(count, _) => {
                size += scalar_size(count);
                fixed = false;
            }
        }
    }
    (size, fixed)
}

/// Reads every element in header order, keeping vertices and faces.
fn read_body(header: &Header, layout: &Layout, body: &[u8], file: &str) -> Result<TriangleMesh, MeshError> {
    let mut mesh = TriangleMesh {
        positions: Vec::with_capacity(layout.vertices),
        ..Default::default()
    };
    let mut input = Cursor::new(body);
    let mut line = Vec::new();
    for def in header.elements.values() {
        let is_face = def.name == "face";
        if is_face {
            mesh.indices.reserve(def.count);
        }
        for i in 0..def.count {
            let name = || format!("{} {i}", def.name);
            match def.name.as_str() {
                "vertex" => {
                    let v: Vertex =
                        read_element(header, def, &mut input, &mut line).map_err(|e| e.name(file, name()))?;
                    mesh.positions.push(v.p.map(|c| c as f32));
                    if layout.normals {
                        mesh.normals.push(v.n);
                    }
                    if layout.uvs {
                        mesh.uvs.push(v.uv);
                    }
                }
                "face" => {
                    let f: Face = read_element(header, def, &mut input, &mut line).map_err(|e| e.name(file, name()))?;
                    add_face(&mut mesh, &f.0, layout.vertices, file, i)?;
                }
                _ if min_size(def).0 == 0 && !matches!(header.encoding, Encoding::Ascii) => break,
                _ => {
                    read_element::<Skip>(header, def, &mut input, &mut line).map_err(|e| e.name(file, name()))?;
                }
            }
        }
    }
    Ok(mesh)
}

/// Triangulates one face as a fan, checking its indices.
fn add_face(mesh: &mut TriangleMesh, face: &[i64], vertices: usize, file: &str, i: usize) -> Result<(), MeshError> {
    if let Some(&bad) = face.iter().find(|&&v| v < 0 || v as u64 >= vertices as u64) {
        let element = format!("face {i}");
        return Err(MeshError::IndexOutOfRange {
            file: file.into(),
            element,
            index: bad,
            vertex_count: vertices,
            scope: "the file",
        });
    }
    if face.len() < 3 {
        mesh.degenerate_dropped += 1;
        return Ok(());
    }
    for k in 1..face.len() - 1 {
        mesh.indices.push([face[0] as u32, face[k] as u32, face[k + 1] as u32]);
    }
    Ok(())
}

/// Why one element could not be read.
enum ElementError {
    Text,
    Eof,
    /// An ASCII line that does not match the properties: the line, the property names.
    Ascii(String, String),
    Crate(ParseError),
}

impl ElementError {
    fn name(self, file: &str, element: String) -> MeshError {
        match self {
            ElementError::Text => MeshError::at(file, element, "the line is not ASCII text"),
            ElementError::Eof => MeshError::at(file, element, "the file ends early (truncated file or wrong count)"),
            ElementError::Ascii(line, props) => {
                let line: String = line.chars().take(80).collect();
                let msg = format!("`{line}`: expected {props} as numbers (nan and inf are not accepted)");
                MeshError::at(file, element, msg)
            }
            ElementError::Crate(e) => crate_error(file, Some(element), &e),
        }
    }
}

/// Reads one element in the file's encoding.
fn read_element<E: PropertyAccess>(
    header: &Header,
    def: &ElementDef,
    input: &mut Cursor<&[u8]>,
    line: &mut Vec<u8>,
) -> Result<E, ElementError> {
    let parser = Parser::<E>::new();
    let result = match header.encoding {
        Encoding::Ascii => {
            line.clear();
            if input.read_until(b'\n', line).map_err(|_| ElementError::Eof)? == 0 {
                return Err(ElementError::Eof);
            }
            let text = std::str::from_utf8(line).map_err(|_| ElementError::Text)?;
            return parser.read_ascii_element(text, def).map_err(|_| {
                let props = def.properties.values().map(|p| match p.data_type {
                    PropertyType::Scalar(_) => p.name.clone(),
                    PropertyType::List(..) => format!("{} (count, then items)", p.name),
                });
                ElementError::Ascii(text.trim().to_string(), props.collect::<Vec<_>>().join(" "))
            });
        }
        Encoding::BinaryLittleEndian => parser.read_little_endian_element(input, def),
        Encoding::BinaryBigEndian => parser.read_big_endian_element(input, def),
    };
    result.map_err(|e| match e.kind() {
        std::io::ErrorKind::UnexpectedEof => ElementError::Eof,
        _ => ElementError::Crate(e),
    })
}

/// A `ply-rs-bw` error, flattened to one line and without its own line prefix.
fn crate_error(file: &str, element: Option<String>, e: &ParseError) -> MeshError {
    let text = e.to_string();
    let text = match (e.line(), text.split_once(": ")) {
        (Some(_), Some((prefix, rest))) if prefix.starts_with("Line ") => rest.to_string(),
        _ => text,
    };
    let message = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let element = element.or_else(|| e.line().map(|l| format!("line {l}")));
    MeshError::Invalid {
        file: file.into(),
        element,
        message,
    }
}

/// One vertex: position, normal, texture coordinates (absent ones stay zero).
#[derive(Default)]
struct Vertex {
    p: [f64; 3],
    n: [f32; 3],
    uv: [f32; 2],
}

impl Vertex {
    fn set(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        match name {
            "x" => self.p[0] = value,
            "y" => self.p[1] = value,
            "z" => self.p[2] = value,
            "nx" => self.n[0] = value as f32,
            "ny" => self.n[1] = value as f32,
            "nz" => self.n[2] = value as f32,
            _ if U_NAMES.contains(&name) => self.uv[0] = value as f32,
            _ if V_NAMES.contains(&name) => self.uv[1] = value as f32,
            _ => return PropertyAccessResult::Ignored,
        }
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Self::default()
    }
    fn set_char(&mut self, name: &str, v: i8) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_uchar(&mut self, name: &str, v: u8) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_short(&mut self, name: &str, v: i16) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_ushort(&mut self, name: &str, v: u16) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_int(&mut self, name: &str, v: i32) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_uint(&mut self, name: &str, v: u32) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_float(&mut self, name: &str, v: f32) -> PropertyAccessResult {
        self.set(name, v.into())
    }
    fn set_double(&mut self, name: &str, v: f64) -> PropertyAccessResult {
        self.set(name, v)
    }
}

/// One face: its vertex indices, widened to i64.
#[derive(Default)]
struct Face(Vec<i64>);

impl Face {
    fn set<T: Into<i64>>(&mut self, name: &str, list: Vec<T>) -> PropertyAccessResult {
        if !FACE_LISTS.contains(&name) {
            return PropertyAccessResult::Ignored;
        }
        self.0 = list.into_iter().map(Into::into).collect();
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Self::default()
    }
    fn set_list_char(&mut self, name: &str, v: Vec<i8>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_uchar(&mut self, name: &str, v: Vec<u8>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_short(&mut self, name: &str, v: Vec<i16>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_ushort(&mut self, name: &str, v: Vec<u16>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_int(&mut self, name: &str, v: Vec<i32>) -> PropertyAccessResult {
        self.set(name, v)
    }
    fn set_list_uint(&mut self, name: &str, v: Vec<u32>) -> PropertyAccessResult {
        self.set(name, v)
    }
}

/// An element this loader does not use.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(text: &str) -> Header {
        let mut reader = Reader::new(Cursor::new(text.as_bytes()));
        Parser::<Skip>::new().read_header(&mut reader).unwrap()
    }

    #[test]
    fn binary_size_check_names_the_incomplete_vertex() {
        let h = header("ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
        let err = check_body_size(&h, &[0u8; 30], "t.ply").unwrap_err().to_string();
        assert!(err.starts_with("t.ply: vertex 2: the file ends early"), "{err}");
        assert!(check_body_size(&h, &[0u8; 48], "t.ply").is_ok());
    }

    #[test]
    fn ascii_size_check_counts_lines() {
        let h = header("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n");
        assert!(check_body_size(&h, b"0 0 0\n1 1 1\n3 0 1 1\n", "t.ply").is_ok());
        assert!(check_body_size(&h, b"0 0 0\n1 1 1\n3 0 1 1", "t.ply").is_ok());
        let err = check_body_size(&h, b"0 0 0\n3 0 1 1\n", "t.ply")
            .unwrap_err()
            .to_string();
        assert!(err.contains("t.ply: face 0: the file ends early"), "{err}");
    }
}
