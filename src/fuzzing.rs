//! Entry points of the fuzz targets (`fuzz/`, cargo-fuzz) and of their replay on stable
//! (`tests/fuzz_replay.rs`): each takes arbitrary bytes, feeds them to one reader the way a
//! user's file would reach it, and returns whether it was accepted. The property under test
//! is that none of them panics, hangs or exhausts memory, whatever the bytes: bad input gives
//! an error.
//!
//! Readers that take a path get the bytes through a temporary file of this process and
//! thread (under the system's temporary folder), named with the extension that selects the
//! format.

use std::path::PathBuf;

/// A temporary folder of this process and thread, created on first use.
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "lancer-fuzz-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::create_dir_all(&dir);
    dir
}

/// Writes `bytes` to `name` in the scratch folder and returns its path.
fn file(name: &str, bytes: &[u8]) -> Option<PathBuf> {
    let p = scratch().join(name);
    std::fs::write(&p, bytes).ok()?;
    Some(p)
}

/// A scene file (TOML) loaded into a render-ready scene, limits included. Files it names
/// resolve in the scratch folder (which holds only the other targets' inputs).
pub fn scene(bytes: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return false;
    };
    crate::scene::load_str(text, &scratch().join("fuzz.toml")).is_ok()
}

/// The part of an OBJ input after this line is written as `m.mtl` beside it (seeds say
/// `mtllib m.mtl`), so that the material reader is fuzzed too.
pub const MTL_SEPARATOR: &[u8] = b"\n#--- m.mtl ---\n";

/// An OBJ mesh (and its `m.mtl`, after [`MTL_SEPARATOR`]).
pub fn mesh_obj(bytes: &[u8]) -> bool {
    let (obj, mtl) = match bytes.windows(MTL_SEPARATOR.len()).position(|w| w == MTL_SEPARATOR) {
        Some(i) => (&bytes[..i], &bytes[i + MTL_SEPARATOR.len()..]),
        None => (bytes, &[][..]),
    };
    let (Some(p), Some(_)) = (file("fuzz.obj", obj), file("m.mtl", mtl)) else {
        return false;
    };
    crate::mesh::load_mesh(&p).is_ok()
}

/// A PLY mesh (ASCII or binary).
pub fn mesh_ply(bytes: &[u8]) -> bool {
    file("fuzz.ply", bytes).is_some_and(|p| crate::mesh::load_mesh(&p).is_ok())
}

/// A glTF mesh: `.glb` when the bytes start with the binary magic `glTF`, else `.gltf`
/// (JSON; buffers by data URI or by a file name in the scratch folder).
pub fn mesh_gltf(bytes: &[u8]) -> bool {
    let name = if bytes.starts_with(b"glTF") {
        "fuzz.glb"
    } else {
        "fuzz.gltf"
    };
    file(name, bytes).is_some_and(|p| crate::mesh::load_mesh(&p).is_ok())
}

/// A NRRD volume (attached data; a detached `data file` names a file of the scratch folder).
pub fn volume_nrrd(bytes: &[u8]) -> bool {
    file("fuzz.nrrd", bytes).is_some_and(|p| crate::shape::implicit::volume::Volume::read_nrrd(&p, None).is_ok())
}

/// An implicit-surface expression: parsed, compiled, then evaluated at a point and over a
/// box with intervals (value range, gradient bound, curvature range), as the loader and the
/// cell grid do.
pub fn expr(bytes: &[u8]) -> bool {
    use crate::math::{Aabb, Vec3A};
    use crate::shape::implicit::{expr, program::Program};
    let Ok(text) = std::str::from_utf8(bytes) else {
        return false;
    };
    let params = std::collections::HashMap::from([("r".to_string(), 0.5), ("k".to_string(), 2.0)]);
    let Ok(e) = expr::parse(text, &params) else {
        return false;
    };
    let Ok(prog) = Program::compile(&e) else {
        return false;
    };
    let b = Aabb::from_points(Vec3A::splat(-1.0), Vec3A::splat(1.5));
    let _ = prog.value(Vec3A::new(0.3, -0.2, 0.7));
    let _ = prog.value_grad(Vec3A::new(0.3, -0.2, 0.7));
    let _ = prog.range(&b);
    let _ = prog.gradient_bound(&b);
    let _ = prog.curvature(&b);
    true
}

/// A texture or environment image: the first byte picks the format (0: PNG, 1: OpenEXR,
/// else Radiance HDR), the rest is the file.
pub fn image(bytes: &[u8]) -> bool {
    let Some((&kind, rest)) = bytes.split_first() else {
        return false;
    };
    let name = match kind {
        0 => "fuzz.png",
        1 => "fuzz.exr",
        _ => "fuzz.hdr",
    };
    file(name, rest).is_some_and(|p| crate::image::Image::load(&p).is_ok())
}

/// A film state file (checkpoint or `--part` file), as `--resume` and `lancer merge` read it.
pub fn film_state(bytes: &[u8]) -> bool {
    file("fuzz-state.exr", bytes).is_some_and(|p| crate::film::state::read(&p).is_ok())
}

/// A Mitsuba XML scene, imported and loaded (its meshes and includes resolve in the scratch
/// folder).
pub fn scene_mitsuba(bytes: &[u8]) -> bool {
    imported(bytes, "fuzz.xml")
}

/// A pbrt scene, imported and loaded.
pub fn scene_pbrt(bytes: &[u8]) -> bool {
    imported(bytes, "fuzz.pbrt")
}

/// Imported scenes are loaded with at most 2^18 triangles: a few bytes of pbrt can ask for a
/// level-10 Loop subdivision (millions of triangles, seconds of work, legitimately), which
/// would only slow the fuzzer down; the limit's own check is what is exercised.
fn imported(bytes: &[u8], name: &str) -> bool {
    let Some(p) = file(name, bytes) else { return false };
    let mut opts = crate::scene::LoadOptions::default();
    if opts.limits.set(crate::scene::Limit::Triangles, 1 << 18).is_err() {
        return false;
    }
    crate::scene::import::load_any(&p, &opts, &Default::default()).is_ok()
}
