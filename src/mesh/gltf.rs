//! glTF 2.0 through the `gltf` crate, without its `import` feature (which pulls in `image`):
//! the GLB container is split here, buffers are resolved here (GLB blob, files relative to
//! the glTF file, base64 `data:` URIs), and every accessor is checked against its buffer before
//! `gltf::mesh::Reader` reads it, since the reader trusts offsets, strides and types.
//!
//! Every triangle primitive (triangles, strips, fans; points and lines are skipped) of every
//! node of the default scene (else scene 0, else every root node) is loaded with its node's
//! world transform: positions by the matrix, normals by its inverse transpose, and the winding
//! flipped under a mirroring transform so that counter-clockwise stays the front.

use std::path::Path;

use base64::Engine as _;
use glam::{Mat3, Mat4, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::buffer::Source;
use gltf::mesh::{Mode, Semantic};
use gltf::{json, Accessor, Document, Node, Primitive};

use super::{check_sizes, read_file, MeshCheck, MeshError, MeshMaterial, TriangleMesh};

/// Loads a `.gltf` (JSON) or `.glb` (binary) file.
pub(super) fn load(path: &Path, file: &str, check: MeshCheck) -> Result<TriangleMesh, MeshError> {
    let bytes = read_file(path, file)?;
    let glb = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb")) || bytes.starts_with(b"glTF");
    let (json_bytes, blob) = if glb {
        split_glb(&bytes, file)?
    } else {
        (&bytes[..], None)
    };
    let root: json::Root = json::deserialize::from_slice(json_bytes)
        .map_err(|e| MeshError::whole(file, format!("invalid glTF JSON: {e}")))?;
    precheck(&root, file)?;
    let doc = validate(root, file)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let buffers = load_buffers(&doc, dir, blob, file)?;
    for view in doc.views() {
        let end = view.offset().checked_add(view.length());
        let len = buffers[view.buffer().index()].len();
        if end.is_none_or(|end| end > len) {
            let msg = format!(
                "bytes {}..+{} are outside buffer {} ({len} bytes)",
                view.offset(),
                view.length(),
                view.buffer().index()
            );
            return Err(MeshError::at(file, format!("buffer view {}", view.index()), msg));
        }
    }
    let mut loader = Loader {
        file,
        check,
        buffers: &buffers,
        mesh: TriangleMesh::default(),
        normals: true,
        uvs: true,
        default_material: None,
    };
    loader.mesh.materials = doc
        .materials()
        .map(|m| MeshMaterial {
            name: m
                .name()
                .map_or_else(|| format!("material {}", m.index().unwrap_or(0)), str::to_string),
            diffuse: Some(rgb(m.pbr_metallic_roughness().base_color_factor())),
        })
        .collect();
    for (node, world) in scene_nodes(&doc, file)? {
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                loader.add_primitive(&prim, mesh.index(), world)?;
            }
        }
    }
    Ok(loader.mesh)
}

fn rgb(c: [f32; 4]) -> [f32; 3] {
    [c[0], c[1], c[2]]
}

/// Splits a GLB file into its JSON chunk and its optional BIN chunk.
fn split_glb<'a>(bytes: &'a [u8], file: &str) -> Result<(&'a [u8], Option<&'a [u8]>), MeshError> {
    let u32_at = |at: usize| u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]) as usize;
    if !bytes.starts_with(b"glTF") {
        let start = String::from_utf8_lossy(&bytes[..bytes.len().min(4)]).into_owned();
        let msg = format!("not a binary glTF file (it starts with {start:?}, expected \"glTF\")");
        return Err(MeshError::whole(file, msg));
    }
    if bytes.len() < 12 {
        let msg = format!(
            "the file ends inside the GLB header ({} bytes, expected 12)",
            bytes.len()
        );
        return Err(MeshError::whole(file, msg));
    }
    if u32_at(4) != 2 {
        return Err(MeshError::whole(
            file,
            format!("GLB version {} is not supported (expected 2)", u32_at(4)),
        ));
    }
    let length = u32_at(8);
    if length > bytes.len() || length < 12 {
        let msg = format!(
            "the GLB header declares {length} bytes, but the file has {} (truncated file?)",
            bytes.len()
        );
        return Err(MeshError::whole(file, msg));
    }
    let (mut at, mut json, mut bin) = (12, None, None);
    for index in 0.. {
        if at >= length {
            break;
        }
        let chunk = format!("chunk {index}");
        if at + 8 > length {
            return Err(MeshError::at(file, chunk, "the chunk header is truncated"));
        }
        let (size, kind) = (u32_at(at), &bytes[at + 4..at + 8]);
        let data = bytes.get(at + 8..at + 8 + size).filter(|_| at + 8 + size <= length);
        let Some(data) = data else {
            let msg = format!(
                "declares {size} bytes, but only {} are left (truncated file?)",
                length - at - 8
            );
            return Err(MeshError::at(file, chunk, msg));
        };
        match kind {
            b"JSON" if index == 0 => json = Some(data),
            b"BIN\0" if index == 1 => bin = Some(data),
            _ if index == 0 => return Err(MeshError::at(file, chunk, "the first chunk must be JSON")),
            _ => {} // other chunk types are to be ignored
        }
        at += 8 + size;
    }
    let json = json.ok_or_else(|| MeshError::whole(file, "the GLB has no JSON chunk"))?;
    Ok((json, bin))
}

/// Checks what `gltf`'s own validation would index without checking (POSITION accessors).
fn precheck(root: &json::Root, file: &str) -> Result<(), MeshError> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let used = prim.attributes.values().chain(prim.indices.as_ref());
            if let Some(bad) = used.map(|i| i.value()).find(|&i| i >= root.accessors.len()) {
                let msg = format!("accessor {bad} does not exist (there are {})", root.accessors.len());
                return Err(MeshError::at(file, format!("mesh {m} primitive {p}"), msg));
            }
        }
    }
    Ok(())
}

/// Runs `gltf`'s validation, which every later step relies on, reporting the first problem
/// with its JSON path. Missing POSITION `min`/`max` are forgiven: the spec requires them, many
/// exporters omit them, and this loader does not use them.
fn validate(root: json::Root, file: &str) -> Result<Document, MeshError> {
    use gltf::json::validation::{Error, Validate};
    let mut errors = Vec::new();
    root.validate(&root, json::Path::new, &mut |path, error| errors.push((path(), error)));
    errors.retain(|(path, error)| {
        let bound = path.0.ends_with("[\"POSITION\"].min") || path.0.ends_with("[\"POSITION\"].max");
        !(bound && matches!(error, Error::Missing))
    });
    let Some((path, error)) = errors.first() else {
        return Ok(Document::from_json_without_validation(root));
    };
    let more = match errors.len() {
        1 => String::new(),
        n => format!(" (and {} more problems)", n - 1),
    };
    Err(MeshError::at(file, path.to_string(), format!("{error}{more}")))
}

/// Every buffer's bytes: the GLB blob, a `data:` URI or a file relative to `dir`.
fn load_buffers(doc: &Document, dir: &Path, blob: Option<&[u8]>, file: &str) -> Result<Vec<Vec<u8>>, MeshError> {
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let element = format!("buffer {}", buffer.index());
        let data = match buffer.source() {
            Source::Bin => match blob {
                Some(b) if buffer.index() == 0 => b.to_vec(),
                _ => {
                    return Err(MeshError::at(
                        file,
                        element,
                        "has no uri and is not the GLB's BIN chunk",
                    ))
                }
            },
            Source::Uri(uri) => match uri.strip_prefix("data:") {
                Some(data) => decode_data_uri(data).map_err(|msg| MeshError::at(file, &element, msg))?,
                None if has_scheme(uri) => {
                    let msg = format!("uri {uri:?}: only relative file paths and data: URIs are supported");
                    return Err(MeshError::at(file, element, msg));
                }
                None => {
                    let p = dir.join(percent_decode(uri));
                    let bytes = crate::files::read_regular(&p);
                    bytes.map_err(|e| MeshError::at(file, &element, format!("cannot read {}: {e}", p.display())))?
                }
            },
        };
        if data.len() < buffer.length() {
            let msg = format!("has {} bytes, but its byteLength is {}", data.len(), buffer.length());
            return Err(MeshError::at(file, element, msg));
        }
        out.push(data);
    }
    Ok(out)
}

fn has_scheme(uri: &str) -> bool {
    let scheme = uri.split(':').next().unwrap_or("");
    uri.contains(':') && scheme.len() > 1 && scheme.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
}

/// `mediatype;base64,DATA` → bytes.
fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let Some((kind, payload)) = rest.split_once(',') else {
        return Err("malformed data: URI (no comma)".into());
    };
    if !kind.ends_with(";base64") {
        return Err("only base64 data: URIs are supported".into());
    }
    let config = base64::engine::GeneralPurposeConfig::new()
        .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent);
    let engine = base64::engine::GeneralPurpose::new(&base64::alphabet::STANDARD, config);
    engine
        .decode(payload.trim())
        .map_err(|e| format!("invalid base64 in the data: URI: {e}"))
}

/// `%20` → space, and so on; malformed escapes are kept as they are.
fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = b
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .map(|h| u8::from_str_radix(h, 16));
        match (b[i], hex) {
            (b'%', Some(Ok(v))) => {
                out.push(v);
                i += 3;
            }
            (c, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The nodes to draw with their world matrices, parents before children, in file order.
fn scene_nodes<'a>(doc: &'a Document, file: &str) -> Result<Vec<(Node<'a>, Mat4)>, MeshError> {
    let roots: Vec<Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut child = vec![false; doc.nodes().count()];
            doc.nodes()
                .flat_map(|n| n.children())
                .for_each(|c| child[c.index()] = true);
            doc.nodes().filter(|n| !child[n.index()]).collect()
        }
    };
    let mut visited = vec![false; doc.nodes().count()];
    let mut stack: Vec<(Node, Mat4)> = roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY)).collect();
    let mut out = Vec::new();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            let msg = "appears twice in the scene (a cycle, or a node with two parents)";
            return Err(MeshError::at(file, format!("node {}", node.index()), msg));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        let children: Vec<Node> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
        out.push((node, world));
    }
    Ok(out)
}

/// Accumulates primitives into one mesh.
struct Loader<'b> {
    file: &'b str,
    /// The caller's size check.
    check: MeshCheck<'b>,
    buffers: &'b [Vec<u8>],
    mesh: TriangleMesh,
    /// Whether every primitive so far had normals (else they are all dropped), likewise uvs.
    normals: bool,
    uvs: bool,
    /// Where glTF's default material went in `mesh.materials`, once a primitive used it.
    default_material: Option<u32>,
}

impl Loader<'_> {
    fn add_primitive(&mut self, prim: &Primitive, mesh_index: usize, world: Mat4) -> Result<(), MeshError> {
        let file = self.file;
        let label = format!("mesh {mesh_index} primitive {}", prim.index());
        if !matches!(prim.mode(), Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            return Ok(());
        }
        let Some(pos) = prim.get(&Semantic::Positions) else {
            return Err(MeshError::at(file, label, "has no POSITION attribute"));
        };
        self.check(&pos, "POSITION", &[(DataType::F32, Dimensions::Vec3)])?;
        let n = pos.count();
        let normals = prim.get(&Semantic::Normals);
        let uvs = prim.get(&Semantic::TexCoords(0));
        let uv_types = [
            (DataType::F32, Dimensions::Vec2),
            (DataType::U8, Dimensions::Vec2),
            (DataType::U16, Dimensions::Vec2),
        ];
        for (acc, what, types) in [
            (&normals, "NORMAL", &[(DataType::F32, Dimensions::Vec3)][..]),
            (&uvs, "TEXCOORD_0", &uv_types),
        ] {
            if let Some(acc) = acc {
                self.check(acc, what, types)?;
                if acc.count() != n {
                    let msg = format!("{what} has {} elements, but POSITION has {n}", acc.count());
                    return Err(MeshError::at(file, format!("accessor {}", acc.index()), msg));
                }
            }
        }
        let index_types = [DataType::U8, DataType::U16, DataType::U32].map(|t| (t, Dimensions::Scalar));
        if let Some(acc) = prim.indices() {
            self.check(&acc, "indices", &index_types)?;
        }
        let corners = prim.indices().map_or(n, |a| a.count()) as u64;
        let triangles = self.mesh.indices.len() as u64 + corners;
        check_sizes(file, triangles, (self.mesh.positions.len() + n) as u64, self.check)?;

        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let unreadable = || MeshError::at(file, &label, "an accessor cannot be read");
        let base = self.mesh.positions.len() as u32;
        let p = reader.read_positions().ok_or_else(unreadable)?;
        self.mesh
            .positions
            .extend(p.map(|p| world.transform_point3(Vec3::from(p)).to_array()));
        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        match reader.read_normals() {
            Some(it) if self.normals => self.mesh.normals.extend(it.map(|v| {
                let v = (normal_matrix * Vec3::from(v)).normalize_or_zero();
                v.to_array()
            })),
            _ => (self.normals, self.mesh.normals) = (false, Vec::new()),
        }
        match reader.read_tex_coords(0) {
            Some(it) if self.uvs => self.mesh.uvs.extend(it.into_f32()),
            _ => (self.uvs, self.mesh.uvs) = (false, Vec::new()),
        }
        let corners: Vec<u32> = match reader.read_indices() {
            Some(it) => it.into_u32().collect(),
            None if prim.indices().is_some() => return Err(unreadable()),
            None => (0..n as u32).collect(),
        };
        if let Some(i) = corners.iter().position(|&c| c as usize >= n) {
            let acc = prim.indices().map_or(0, |a| a.index());
            return Err(MeshError::IndexOutOfRange {
                file: file.into(),
                element: format!("{label} (accessor {acc}) index {i}"),
                index: corners[i] as i64,
                vertex_count: n,
                scope: "the primitive",
            });
        }
        let mirrored = world.determinant() < 0.0;
        let before = self.mesh.indices.len();
        for mut t in triangles_of(prim.mode(), &corners) {
            if mirrored {
                t.swap(1, 2);
            }
            self.mesh.indices.push(t.map(|c| c + base));
        }
        let material = match prim.material().index() {
            Some(i) => i as u32,
            None => self.default_material(),
        };
        let count = self.mesh.indices.len() - before;
        self.mesh.face_materials.extend(std::iter::repeat_n(material, count));
        Ok(())
    }

    /// The index of glTF's default material (white), added on first use.
    fn default_material(&mut self) -> u32 {
        let materials = &mut self.mesh.materials;
        *self.default_material.get_or_insert_with(|| {
            let diffuse = Some([1.0; 3]);
            materials.push(MeshMaterial {
                name: "glTF default material".into(),
                diffuse,
            });
            materials.len() as u32 - 1
        })
    }

    /// Checks an accessor's type and that all its bytes lie inside its buffer view(s).
    fn check(&self, acc: &Accessor, what: &str, types: &[(DataType, Dimensions)]) -> Result<(), MeshError> {
        let element = format!("accessor {}", acc.index());
        let fail = |msg: String| Err(MeshError::at(self.file, &element, msg));
        if !types.contains(&(acc.data_type(), acc.dimensions())) {
            let found = format!("{:?} {:?}", acc.data_type(), acc.dimensions());
            return fail(format!(
                "{what} must be one of {types:?}, found {found} (quantized meshes are not supported)"
            ));
        }
        if acc.count() == 0 {
            return fail("count is 0".into());
        }
        let size = acc.size();
        match (acc.view(), acc.sparse()) {
            (Some(view), _) => check_range(&view, acc.offset(), acc.count(), size).or_else(fail)?,
            (None, None) => return fail("has no bufferView (zero-filled accessors are not supported)".into()),
            (None, Some(_)) => {}
        }
        if let Some(sparse) = acc.sparse() {
            let count = sparse.count();
            if count == 0 || count > acc.count() {
                return fail(format!("sparse count {count} is not in 1..={}", acc.count()));
            }
            let (indices, values) = (sparse.indices(), sparse.values());
            check_range(&indices.view(), indices.offset(), count, indices.index_type().size()).or_else(fail)?;
            check_range(&values.view(), values.offset(), count, size).or_else(fail)?;
        }
        Ok(())
    }
}

/// Checks that `count` elements of `size` bytes from `offset`, at the view's stride (tightly
/// packed when it has none), fit in the view, as `gltf`'s accessor iterator will read them.
fn check_range(view: &gltf::buffer::View, offset: usize, count: usize, size: usize) -> Result<(), String> {
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "byteStride {stride} of buffer view {} is smaller than an element ({size} bytes)",
            view.index()
        ));
    }
    let end = stride
        .checked_mul(count - 1)
        .and_then(|s| s.checked_add(size))
        .and_then(|s| s.checked_add(offset));
    match end {
        Some(end) if end <= view.length() => Ok(()),
        _ => Err(format!(
            "{count} elements of {size} bytes (stride {stride}) from byte {offset} do not fit in buffer view {} ({} bytes)",
            view.index(),
            view.length()
        )),
    }
}

/// The triangles of a primitive's corner list (glTF spec §3.7.2.1).
fn triangles_of(mode: Mode, c: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::Triangles => c.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Mode::TriangleStrip => (0..c.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [c[i], c[i + 1], c[i + 2]]
                } else {
                    [c[i + 1], c[i], c[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..c.len().saturating_sub(1)).map(|i| [c[i], c[i + 1], c[0]]).collect(),
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_the_winding() {
        assert_eq!(
            triangles_of(Mode::TriangleStrip, &[0, 1, 2, 3]),
            vec![[0, 1, 2], [2, 1, 3]]
        );
        assert_eq!(
            triangles_of(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![[1, 2, 0], [2, 3, 0]]
        );
        assert!(triangles_of(Mode::TriangleStrip, &[0, 1]).is_empty());
    }

    #[test]
    fn uris() {
        assert_eq!(percent_decode("my%20mesh.bin"), "my mesh.bin");
        assert_eq!(percent_decode("100%.bin%"), "100%.bin%");
        assert!(has_scheme("https://example.com/a.bin"));
        assert!(!has_scheme("a.bin"));
        assert_eq!(
            decode_data_uri("application/octet-stream;base64,AAEC").unwrap(),
            vec![0, 1, 2]
        );
        assert!(decode_data_uri("text/plain,hello").is_err());
    }
}
