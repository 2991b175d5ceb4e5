//! Wavefront OBJ (+ MTL) through `tobj`: faces triangulated as fans, one index per vertex
//! (`single_index`), every object and group merged into one mesh, `Kd` as the diffuse colour.
//!
//! Before `tobj` sees the text, a scan checks that it is UTF-8, counts the triangles (so the
//! limit is checked before allocating) and checks every face index, so that those errors name
//! the line. Other `tobj` errors are located afterwards by re-parsing the suspect lines alone.

use std::cell::RefCell;
use std::collections::HashMap;
use std::io::Cursor;
use std::path::Path;

use super::{check_sizes, read_file, MeshCheck, MeshError, MeshMaterial, TriangleMesh};

/// Loads an OBJ file and the MTL libraries it names (a missing library means no materials).
pub(super) fn load(path: &Path, file: &str, check: MeshCheck) -> Result<TriangleMesh, MeshError> {
    let bytes = read_file(path, file)?;
    let text = utf8(&bytes, file)?;
    precheck(text, file, check)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mtl_error = RefCell::new(None);
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let loaded = tobj::load_obj_buf(&mut Cursor::new(text), &options, |p| load_mtl(dir, p, file, &mtl_error));
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let (models, materials) = loaded.map_err(|e| locate_error(text, file, e))?;
    let materials: Vec<MeshMaterial> = materials
        .unwrap_or_default()
        .into_iter()
        .map(|m| MeshMaterial {
            name: m.name,
            diffuse: m.diffuse,
        })
        .collect();
    Ok(merge(models, materials))
}

/// Merges tobj's models (one per object, group or material change) into one mesh. tobj gives
/// each model its own copy of the vertices it uses, so vertices are merged again across models
/// by value (position, normal, uv), so that each is stored once.
fn merge(models: Vec<tobj::Model>, mut materials: Vec<MeshMaterial>) -> TriangleMesh {
    let mut mesh = TriangleMesh::default();
    let all_normals = models.iter().all(|m| m.mesh.normals.len() == m.mesh.positions.len());
    let all_uvs = models
        .iter()
        .all(|m| m.mesh.texcoords.len() / 2 == m.mesh.positions.len() / 3);
    let any_material = models
        .iter()
        .any(|m| m.mesh.material_id.is_some_and(|i| i < materials.len()));
    let mut default_material = None;
    let mut seen: HashMap<[u32; 8], u32> = HashMap::new();
    let dedupe = models.len() > 1;
    for model in models {
        let m = model.mesh;
        let mut remap = Vec::with_capacity(m.positions.len() / 3);
        for (v, p) in m.positions.chunks_exact(3).enumerate() {
            let n = if all_normals {
                [m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]]
            } else {
                [0.0; 3]
            };
            let uv = if all_uvs {
                [m.texcoords[2 * v], m.texcoords[2 * v + 1]]
            } else {
                [0.0; 2]
            };
            let key = [p[0], p[1], p[2], n[0], n[1], n[2], uv[0], uv[1]].map(f32::to_bits);
            let next = mesh.positions.len() as u32;
            let index = if dedupe { *seen.entry(key).or_insert(next) } else { next };
            if index == next {
                mesh.positions.push([p[0], p[1], p[2]]);
                if all_normals {
                    mesh.normals.push(n);
                }
                if all_uvs {
                    mesh.uvs.push(uv);
                }
            }
            remap.push(index);
        }
        let before = mesh.indices.len();
        let corner = |i: u32| remap.get(i as usize).copied().unwrap_or(u32::MAX);
        mesh.indices.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [corner(t[0]), corner(t[1]), corner(t[2])]),
        );
        if any_material {
            let id = match m.material_id.filter(|&i| i < materials.len()) {
                Some(i) => i as u32,
                None => *default_material.get_or_insert_with(|| {
                    materials.push(MeshMaterial {
                        name: "default".into(),
                        diffuse: None,
                    });
                    materials.len() as u32 - 1
                }),
            };
            mesh.face_materials
                .resize(mesh.face_materials.len() + mesh.indices.len() - before, id);
        }
    }
    mesh.materials = materials;
    mesh
}

/// The text of `bytes`, or an error naming the first line that is not UTF-8.
fn utf8<'a>(bytes: &'a [u8], file: &str) -> Result<&'a str, MeshError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        MeshError::at(file, format!("line {line}"), "the text is not valid UTF-8")
    })
}

/// Counts triangles against the limit and checks every face index, naming the line.
fn precheck(text: &str, file: &str, check: MeshCheck) -> Result<(), MeshError> {
    let mut totals = [0usize; 3]; // v, vt, vn
    for line in text.lines() {
        match line.split_whitespace().next() {
            Some("v") => totals[0] += 1,
            Some("vt") => totals[1] += 1,
            Some("vn") => totals[2] += 1,
            _ => {}
        }
    }
    let mut seen = [0usize; 3];
    let mut triangles = 0u64;
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => seen[0] += 1,
            Some("vt") => seen[1] += 1,
            Some("vn") => seen[2] += 1,
            Some("f") => {
                let mut corners = 0u64;
                for word in words {
                    corners += 1;
                    for (k, part) in word.split('/').enumerate().take(3) {
                        check_index(part, k, seen[k], totals[k], file, i + 1)?;
                    }
                }
                triangles += corners.saturating_sub(2);
            }
            _ => {}
        }
    }
    check_sizes(file, triangles, totals[0] as u64, check)
}

/// One face index: 1-based, or negative (relative to the `seen` elements so far).
fn check_index(part: &str, kind: usize, seen: usize, total: usize, file: &str, line: usize) -> Result<(), MeshError> {
    if part.is_empty() && kind == 0 {
        return Err(MeshError::at(
            file,
            format!("line {line}"),
            "a face corner has no vertex index",
        ));
    }
    let Ok(x) = part.parse::<i64>() else {
        return Ok(()); // no vt in `v//vn`, or malformed: tobj reports the latter
    };
    let (ok, count) = match x {
        x if x > 0 => (x as u64 <= total as u64, total),
        x if x < 0 => (x.unsigned_abs() <= seen as u64, seen),
        _ => (kind != 0, total), // tobj reads a 0 texture/normal index as absent
    };
    if ok {
        return Ok(());
    }
    let element = format!("line {line}");
    if kind == 0 {
        let scope = if x < 0 { "the file up to this line" } else { "the file" };
        return Err(MeshError::IndexOutOfRange {
            file: file.into(),
            element,
            index: x,
            vertex_count: count,
            scope,
        });
    }
    let what = if kind == 1 { "texture coordinate" } else { "normal" };
    let msg = format!("{what} index {x} out of range (expected 1..={count} or -{count}..=-1)");
    Err(MeshError::at(file, element, msg))
}

/// Turns a tobj error into one naming the line, found by re-parsing suspect lines alone.
fn locate_error(text: &str, file: &str, e: tobj::LoadError) -> MeshError {
    use tobj::LoadError as E;
    let (keywords, expected): (&[&str], &str) = match e {
        E::PositionParseError => (
            &["v"],
            "expected `v x y z` with three numbers (and an optional w or r g b)",
        ),
        E::ScalingByZeroError => (&["v"], "the w coordinate is zero"),
        E::ColorParseError => (&["v"], "expected `v x y z [w]` or `v x y z r g b`"),
        E::TexcoordParseError => (&["vt"], "expected `vt u v` with two numbers"),
        E::NormalParseError => (&["vn"], "expected `vn x y z` with three numbers"),
        E::FaceParseError => (
            &["f", "l"],
            "expected face corners `v`, `v/vt`, `v//vn` or `v/vt/vn` (integers)",
        ),
        E::MaterialParseError => (&["usemtl"], "expected a material name after usemtl"),
        _ => (&[], ""),
    };
    let options = tobj::LoadOptions {
        single_index: true,
        ..Default::default()
    };
    for (i, line) in text.lines().enumerate() {
        let first = line.split_whitespace().next().unwrap_or("");
        if !keywords.contains(&first) {
            continue;
        }
        // A face alone fails on its indices (no vertices); only a parse failure counts.
        let alone = tobj::load_obj_buf(&mut Cursor::new(line), &options, |_| Err(E::OpenFileFailed));
        if matches!(&alone, Err(err) if *err == e) {
            return MeshError::at(file, format!("line {}", i + 1), format!("{}: {expected}", line.trim()));
        }
    }
    MeshError::whole(file, format!("OBJ error: {e}"))
}

/// Loads one MTL library (`name` as written after `mtllib`, relative to `dir`) for tobj. A
/// missing or unreadable library gives tobj an error, and it then loads no materials; a
/// malformed one is recorded in `error`, naming the OBJ file and the library's line, and fails
/// the whole load.
fn load_mtl(dir: &Path, name: &Path, file: &str, error: &RefCell<Option<MeshError>>) -> tobj::MTLLoadResult {
    let Ok(bytes) = crate::files::read_regular(&dir.join(name)) else {
        return Err(tobj::LoadError::OpenFileFailed);
    };
    let lib = format!("mtllib {}", name.display());
    let parsed = std::str::from_utf8(&bytes)
        .map_err(|e| {
            let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
            MeshError::at(file, format!("{lib}, line {line}"), "the text is not valid UTF-8")
        })
        .and_then(|text| {
            let fixed = fix_mtl(text, file, &lib)?;
            tobj::load_mtl_buf(&mut Cursor::new(&fixed)).map_err(|e| locate_mtl_error(&fixed, file, &lib, e))
        });
    parsed.map_err(|e| {
        error.borrow_mut().get_or_insert(e);
        tobj::LoadError::MaterialParseError
    })
}

/// Expands the one-value colour form (`Kd 0.5` = grey, which tobj would panic on) and
/// rejects colours with no or two values, naming the line.
fn fix_mtl(text: &str, file: &str, lib: &str) -> Result<String, MeshError> {
    let mut out = String::with_capacity(text.len() + 64);
    for (i, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            [k @ ("Ka" | "Kd" | "Ks" | "Ke"), v] => out.push_str(&format!("{k} {v} {v} {v}")),
            [k @ ("Ka" | "Kd" | "Ks" | "Ke")] | [k @ ("Ka" | "Kd" | "Ks" | "Ke"), _, _] => {
                let msg = format!("expected `{k} r g b` (three numbers, or one for grey)");
                return Err(MeshError::at(file, format!("{lib}, line {}", i + 1), msg));
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(out)
}

/// Names the MTL line tobj failed on, by parsing each line alone inside a material.
fn locate_mtl_error(text: &str, file: &str, lib: &str, e: tobj::LoadError) -> MeshError {
    for (i, line) in text.lines().enumerate() {
        let alone = format!("newmtl probe\n{line}\n");
        if tobj::load_mtl_buf(&mut Cursor::new(alone)).is_err() {
            return MeshError::at(file, format!("{lib}, line {}", i + 1), format!("{}: {e}", line.trim()));
        }
    }
    MeshError::at(file, lib, format!("{e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_and_zero_indices() {
        assert!(check_index("-1", 0, 1, 4, "f", 1).is_ok());
        assert!(check_index("-2", 0, 1, 4, "f", 1).is_err());
        assert!(check_index("0", 0, 1, 4, "f", 1).is_err());
        assert!(check_index("0", 1, 1, 4, "f", 1).is_ok());
        assert!(check_index("", 1, 0, 0, "f", 1).is_ok());
        assert!(check_index("", 0, 3, 3, "f", 1).is_err());
        assert!(check_index("-9223372036854775808", 2, 3, 3, "f", 1).is_err());
    }

    #[test]
    fn one_value_colour_is_grey() {
        let fixed = fix_mtl("newmtl a\nKd 0.5\n", "x.obj", "mtllib x.mtl").unwrap();
        let (mats, _) = tobj::load_mtl_buf(&mut Cursor::new(fixed)).unwrap();
        assert_eq!(mats[0].diffuse, Some([0.5; 3]));
        let err = fix_mtl("newmtl a\nKd 0.5 0.2\n", "x.obj", "mtllib x.mtl")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("x.obj: mtllib x.mtl, line 2: expected `Kd r g b`"),
            "{err}"
        );
    }
}
