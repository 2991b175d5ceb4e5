//! Mesh loading: the small meshes in `tests/data/meshes/` load with the right counts, bounds,
//! normals and materials; every file in `tests/data/meshes/broken/` gives an error naming the
//! file and the element; and corrupted copies of the good files never panic.

use std::path::{Path, PathBuf};

use lancer::mesh::{load_mesh, MeshError, TriangleMesh};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/meshes")
        .join(name)
}

fn load(name: &str) -> TriangleMesh {
    load_mesh(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn geometric_normal(m: &TriangleMesh, t: [u32; 3]) -> [f32; 3] {
    let [a, b, c] = t.map(|i| m.positions[i as usize]);
    cross(sub(b, a), sub(c, a))
}

fn assert_unit(normals: &[[f32; 3]]) {
    for n in normals {
        assert!((dot(*n, *n) - 1.0).abs() < 1e-5, "normal {n:?} is not unit length");
    }
}

/// The cube [-1,1]³ from any format: counts, bounds, outward winding and smooth normals.
fn check_cube(name: &str, mut m: TriangleMesh) {
    assert_eq!((m.positions.len(), m.indices.len()), (8, 12), "{name}");
    assert_eq!(m.bounds(), ([-1.0; 3], [1.0; 3]), "{name}");
    assert_eq!(m.degenerate_dropped, 0, "{name}");
    for &t in &m.indices {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        let centroid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
        assert!(
            dot(geometric_normal(&m, t), centroid) > 0.0,
            "{name}: triangle {t:?} faces inwards"
        );
    }
    m.compute_smooth_normals();
    assert_unit(&m.normals);
    for (p, n) in m.positions.iter().zip(&m.normals) {
        // At a corner the normal points outwards, near the diagonal (not on it: the quads'
        // diagonals put two triangles of some faces at a corner and one of others).
        let diagonal = p.map(|c| c / 3f32.sqrt());
        assert!(dot(*n, diagonal) > 0.9, "{name}: normal {n:?} at {p:?}");
    }
}

#[test]
fn obj_cube_with_two_materials() {
    let m = load("cube.obj");
    assert_eq!(m.materials.len(), 2);
    assert_eq!(
        (m.materials[0].name.as_str(), m.materials[0].diffuse),
        ("red", Some([0.8, 0.1, 0.1]))
    );
    assert_eq!(
        (m.materials[1].name.as_str(), m.materials[1].diffuse),
        ("blue", Some([0.1, 0.2, 0.9]))
    );
    assert_eq!(m.face_materials, [[0; 6], [1; 6]].concat());
    assert!(m.normals.is_empty() && m.uvs.is_empty());
    check_cube("cube.obj", m);
}

#[test]
fn obj_polygons_are_triangulated_and_groups_merged() {
    let m = load("quads.obj");
    // 4 + 2 new vertices for the quads (two shared), 5 for the pentagon; 2 + 2 + 3 triangles.
    assert_eq!((m.positions.len(), m.indices.len()), (11, 7));
    assert_eq!(m.bounds(), ([0.0; 3], [4.5, 1.0, 0.0]));
    assert_eq!(m.normals, vec![[0.0, 0.0, 1.0]; 11]);
    for (p, uv) in m.positions.iter().zip(&m.uvs) {
        assert_eq!(*uv, [p[0], p[1]]);
    }
    for &t in &m.indices {
        assert!(geometric_normal(&m, t)[2] > 0.0, "triangle {t:?} faces -z");
    }
    assert!(m.materials.is_empty() && m.face_materials.is_empty());
}

#[test]
fn ply_cube_is_the_same_in_all_three_encodings() {
    let ascii = load("cube_ascii.ply");
    for name in ["cube_le.ply", "cube_be.ply"] {
        let m = load(name);
        assert_eq!(m, ascii, "{name} differs from cube_ascii.ply");
    }
    assert!(ascii.normals.is_empty() && ascii.materials.is_empty());
    check_cube("cube_ascii.ply", ascii);
}

#[test]
fn ply_with_normals_uvs_and_extra_elements() {
    let m = load("quad_normals.ply");
    assert_eq!((m.positions.len(), m.indices.len()), (5, 3));
    assert_eq!(m.normals, vec![[0.0, 0.0, 1.0]; 5], "normals are renormalised");
    for (p, uv) in m.positions.iter().zip(&m.uvs) {
        assert_eq!(*uv, [p[0], p[1]]);
    }
    assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3], [3, 2, 4]]);
    assert_eq!(m.bounds(), ([0.0; 3], [1.0, 2.0, 0.0]));
}

/// The two quads under a translate + scale node, from .gltf + .bin, .glb and a data: URI.
#[test]
fn gltf_two_primitives_with_node_transforms() {
    let reference = load("two_quads.gltf");
    for name in ["two_quads.gltf", "two_quads.glb", "two_quads_data_uri.gltf"] {
        let m = load(name);
        assert_eq!((m.positions.len(), m.indices.len()), (10, 4), "{name}");
        assert_eq!(m.bounds(), ([10.0, 2.0, 0.0], [12.0, 4.0, 2.0]), "{name}");
        assert_eq!(m.normals, vec![[0.0, 0.0, 1.0]; 10], "{name}");
        assert_eq!(m.uvs.len(), 10, "{name}");
        assert_eq!(m.uvs[2], [1.0, 1.0], "{name}");
        let names: Vec<_> = m.materials.iter().map(|x| (x.name.as_str(), x.diffuse)).collect();
        assert_eq!(
            names,
            [("red", Some([0.8, 0.1, 0.1])), ("green", Some([0.1, 0.7, 0.2]))],
            "{name}"
        );
        assert_eq!(m.face_materials, [0, 0, 1, 1], "{name}");
        for &t in &m.indices {
            assert!(geometric_normal(&m, t)[2] > 0.0, "{name}: triangle {t:?} faces -z");
        }
        assert_eq!(m, reference, "{name}");
    }
}

#[test]
fn gltf_mirroring_transform_keeps_the_front_face() {
    let m = load("mirrored.gltf");
    assert_eq!(m.bounds(), ([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
    let n = geometric_normal(&m, m.indices[0]);
    assert!(
        dot(n, m.normals[0]) > 0.0,
        "winding {n:?} disagrees with the normal {:?}",
        m.normals[0]
    );
    assert_eq!(
        m.materials[0].diffuse,
        Some([1.0; 3]),
        "glTF's default material is white"
    );
}

#[test]
fn gltf_without_position_bounds_loads() {
    // The spec requires POSITION min/max; many exporters omit them and nothing here uses them.
    assert_eq!(load("no_position_bounds.gltf").indices.len(), 1);
}

#[test]
fn degenerate_triangles_are_dropped_and_counted() {
    let m = load("degenerate.obj");
    assert_eq!((m.indices.len(), m.degenerate_dropped), (2, 2));
}

#[test]
fn extensions_are_case_insensitive() {
    let dir = std::env::temp_dir().join(format!("lancer-mesh-case-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("CUBE.PLY");
    std::fs::copy(data("cube_le.ply"), &path).unwrap();
    let m = load_mesh(&path);
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(m.unwrap().indices.len(), 12);
}

/// Each broken file and what its error must contain besides the file name: the element and
/// what was expected. A new file in the folder without an entry here fails the test.
const BROKEN: &[(&str, &[&str])] = &[
    ("bad_ascii_value.ply", &["vertex 2:"]),
    (
        "binary_nan.ply",
        &["vertex 1: position [NaN, -1.0, -1.0] is not finite"],
    ),
    ("cube.stl", &["unknown mesh format"]),
    ("duplicate_property.ply", &["repeats an element or property name"]),
    ("empty.obj", &["no triangles"]),
    (
        "face_index_out_of_range.ply",
        &["face 3: vertex index 9000 out of range (the file has 8 vertices)"],
    ),
    ("float_face_indices.ply", &["list of integers"]),
    ("glb_bad_magic.glb", &["not a binary glTF file"]),
    ("glb_huge_length.glb", &["declares 4294967280 bytes", "truncated"]),
    ("glb_truncated_chunk.glb", &["chunk 1: declares", "truncated"]),
    ("glb_truncated_header.glb", &["ends inside the GLB header"]),
    ("glb_version_1.glb", &["GLB version 1"]),
    (
        "gltf_accessor_out_of_bounds.gltf",
        &["accessor 1:", "do not fit in buffer view 1"],
    ),
    ("gltf_bad_base64.gltf", &["buffer 0:", "base64"]),
    ("gltf_http_buffer.gltf", &["buffer 0:", "only relative file paths"]),
    (
        "gltf_index_out_of_range.gltf",
        &["index 2: vertex index 9 out of range (the primitive has 3 vertices)"],
    ),
    ("gltf_invalid_json.gltf", &["invalid glTF JSON", "line"]),
    (
        "gltf_invalid_mode.gltf",
        &["meshes[0].primitives[0].mode: Invalid value"],
    ),
    (
        "gltf_view_index_missing.gltf",
        &["accessors[1].bufferView: Index out of bounds"],
    ),
    ("gltf_missing_buffer.gltf", &["buffer 0: cannot read", "missing.bin"]),
    ("gltf_node_cycle.gltf", &["node 0: appears twice"]),
    (
        "gltf_position_accessor_missing.gltf",
        &["mesh 0 primitive 0: accessor 7 does not exist"],
    ),
    ("gltf_position_type.gltf", &["accessor 0: POSITION must be"]),
    ("gltf_stride_too_small.gltf", &["accessor 0:", "byteStride 4"]),
    ("gltf_view_outside_buffer.gltf", &["buffer view 2:", "outside buffer 0"]),
    (
        "huge_face_count.ply",
        &["triangles (3000000000) exceeds the format limit"],
    ),
    ("huge_vertex_count.ply", &["vertex 0: the file ends early"]),
    ("missing_z.ply", &["no scalar property `z`"]),
    ("nan_coordinate.ply", &["vertex 2:"]),
    ("negative_index_binary.ply", &["face 0: vertex index -1 out of range"]),
    ("no_end_header.ply", &["no `end_header`"]),
    ("no_vertex_element.ply", &["no `element vertex`"]),
    ("non_utf8_header.ply", &["line 3: the header is not ASCII text"]),
    ("not_a_ply.ply", &["line 1: not a PLY file"]),
    ("obj_bad_face.obj", &["line 4:", "expected face corners"]),
    (
        "obj_bad_mtl.obj",
        &["mtllib obj_bad_mtl.mtl, line 3: expected `Kd r g b`"],
    ),
    ("obj_bad_mtl_number.obj", &["mtllib obj_bad_mtl_number.mtl, line 3:"]),
    (
        "obj_bad_texcoord_index.obj",
        &["line 5: texture coordinate index 2 out of range"],
    ),
    (
        "obj_index_out_of_range.obj",
        &["line 6: vertex index 9 out of range (the file has 3 vertices)"],
    ),
    ("obj_nan.obj", &["vertex 2: position [0.0, NaN, 0.0] is not finite"]),
    ("obj_non_utf8.obj", &["line 4: the text is not valid UTF-8"]),
    (
        "obj_only_degenerate.obj",
        &["no triangles (2 degenerate triangles were dropped)"],
    ),
    (
        "obj_relative_index_out_of_range.obj",
        &["line 3: vertex index -3 out of range"],
    ),
    ("obj_too_few_coords.obj", &["line 2: v 1 2: expected `v x y z`"]),
    ("obj_zero_w.obj", &["line 2:", "w coordinate is zero"]),
    ("points_only.ply", &["no triangles"]),
    ("truncated_binary.ply", &["vertex 4: the file ends early"]),
    (
        "wrong_vertex_count.ply",
        &["face 5: the file ends early", "wrong count"],
    ),
];

#[test]
fn every_broken_mesh_gives_an_error_naming_the_file_and_element() {
    let dir = data("broken");
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        if name.ends_with(".mtl") || name.ends_with(".bin") {
            continue; // companions of the OBJ and glTF files
        }
        let Some((_, expected)) = BROKEN.iter().find(|(n, _)| *n == name) else {
            panic!("{name}: add it to BROKEN with the text its error must contain");
        };
        let err: MeshError = match load_mesh(&path) {
            Ok(m) => panic!("{name} loaded ({} triangles), but it is broken", m.indices.len()),
            Err(e) => e,
        };
        let text = err.to_string();
        println!("{text}");
        assert!(
            text.starts_with(&path.display().to_string()),
            "{name}: the error does not start with the file:\n{text}"
        );
        for part in *expected {
            assert!(text.contains(part), "{name}: expected {part:?} in\n{text}");
        }
        seen.push(name);
    }
    for (name, _) in BROKEN {
        assert!(
            seen.iter().any(|s| s == name),
            "{name} is listed but missing from {}",
            dir.display()
        );
    }
}

/// A tiny xorshift generator, so the corruptions are the same on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Corrupts `bytes`: truncation, random bytes, digits (to disturb counts and indices), or a
/// copied span.
fn corrupt(bytes: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = bytes.to_vec();
    match rng.below(4) {
        0 => b.truncate(rng.below(b.len())),
        1 => {
            for _ in 0..1 + rng.below(4) {
                let i = rng.below(b.len());
                b[i] = rng.next() as u8;
            }
        }
        2 => {
            for _ in 0..1 + rng.below(3) {
                let i = rng.below(b.len());
                b[i] = b"0123456789-.9e"[rng.below(14)];
            }
        }
        _ => {
            let (from, to, len) = (rng.below(b.len()), rng.below(b.len()), 1 + rng.below(16));
            let span: Vec<u8> = b[from..(from + len).min(b.len())].to_vec();
            let end = (to + span.len()).min(b.len());
            b[to..end].copy_from_slice(&span[..end - to]);
        }
    }
    b
}

/// Every good file, corrupted 300 ways (`LANCER_MESH_FUZZ_ROUNDS` to change) (companion .mtl and .bin files too), loads or fails
/// with an error naming a file, and never panics.
#[test]
fn corrupted_meshes_never_panic() {
    let dir = std::env::temp_dir().join(format!("lancer-mesh-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases: &[(&str, &[&str])] = &[
        ("cube.obj", &["cube.mtl"]),
        ("cube.obj", &[]),
        ("quads.obj", &[]),
        ("cube_ascii.ply", &[]),
        ("cube_le.ply", &[]),
        ("cube_be.ply", &[]),
        ("quad_normals.ply", &[]),
        ("two_quads.gltf", &["two_quads.bin"]),
        ("two_quads.gltf", &[]),
        ("two_quads.glb", &[]),
        ("two_quads_data_uri.gltf", &[]),
    ];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut ok, mut failed) = (0, 0);
    for &(name, corrupted_companions) in cases {
        let original = std::fs::read(data(name)).unwrap();
        for companion in ["cube.mtl", "two_quads.bin"] {
            std::fs::copy(data(companion), dir.join(companion)).unwrap();
        }
        let rounds = std::env::var("LANCER_MESH_FUZZ_ROUNDS")
            .ok()
            .and_then(|r| r.parse().ok())
            .unwrap_or(300);
        for round in 0..rounds {
            let bytes = corrupt(&original, &mut rng);
            std::fs::write(dir.join(name), &bytes).unwrap();
            for companion in corrupted_companions {
                let original = std::fs::read(data(companion)).unwrap();
                std::fs::write(dir.join(companion), corrupt(&original, &mut rng)).unwrap();
            }
            let path = dir.join(name);
            match std::panic::catch_unwind(|| load_mesh(&path)) {
                Ok(Ok(_)) => ok += 1,
                Ok(Err(e)) => {
                    let text = e.to_string();
                    assert!(
                        text.contains(name),
                        "{name} round {round}: the error does not name the file: {text}"
                    );
                    failed += 1;
                }
                Err(_) => {
                    let keep = dir.with_extension(format!("panic-{round}-{name}"));
                    std::fs::write(&keep, &bytes).unwrap();
                    panic!(
                        "{name} round {round}: load_mesh panicked; input kept in {}",
                        keep.display()
                    );
                }
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    println!("{ok} corrupted files loaded, {failed} failed cleanly");
    assert!(failed > 1000, "too few corruptions were detected ({failed})");
}
