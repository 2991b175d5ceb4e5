//! Meshes in scenes: instancing, equivalence with analytic shapes, watertightness of a closed
//! mesh, per-face materials, emissive meshes, and `bench-trace`.

mod common;
use common::*;
use lancer::math::{Ray, Vec3A};
use lancer::shape::MeshData;

fn data_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes")
}

/// Writes an ASCII PLY of `mesh` to `path`.
fn write_ply(mesh: &lancer::mesh::TriangleMesh, path: &std::path::Path) {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.indices.len()
    );
    for p in &mesh.positions {
        s += &format!("{} {} {}\n", p[0], p[1], p[2]);
    }
    for t in &mesh.indices {
        s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn closed_icosphere_is_watertight_at_vertices_and_edges() {
    let mesh = lancer::mesh::icosphere(3, 0.0);
    let data = MeshData::new(mesh.clone());
    // Rays from outside aimed exactly at every vertex and every edge midpoint must hit.
    let mut targets: Vec<Vec3A> = mesh.positions.iter().map(|p| Vec3A::from_array(*p)).collect();
    for t in &mesh.indices {
        for k in 0..3 {
            let (a, b) = (
                Vec3A::from_array(mesh.positions[t[k] as usize]),
                Vec3A::from_array(mesh.positions[t[(k + 1) % 3] as usize]),
            );
            targets.push(0.5 * (a + b));
        }
    }
    let origins = [
        Vec3A::new(3.0, 0.5, 0.25),
        Vec3A::new(-0.3, 4.0, 1.0),
        Vec3A::new(0.1, -0.2, -5.0),
    ];
    let mut misses = 0;
    for o in origins {
        for &p in &targets {
            // Only rays that truly enter the solid at the target (not ones that graze the
            // silhouette, which may touch the polyhedron at a single point or not at all).
            if (p - o).normalize().dot(p.normalize()) > -0.2 {
                continue;
            }
            let ray = Ray::new(o, (p - o).normalize());
            if data.intersect(&ray, f32::INFINITY).is_none() {
                misses += 1;
            }
        }
    }
    assert_eq!(misses, 0, "rays through vertices or edges slipped through");
    // And from inside, every direction hits.
    for &p in &targets {
        let ray = Ray::new(Vec3A::ZERO, p.normalize());
        assert!(data.intersect(&ray, f32::INFINITY).is_some());
    }
}

#[test]
fn a_mesh_used_twice_is_loaded_once_and_renders_like_analytic_shapes() {
    let dir = std::env::temp_dir().join(format!("lancer-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A 12-triangle cube [-1,1]³ as PLY, wound outwards.
    let cube = lancer::mesh::TriangleMesh {
        positions: (0..8)
            .map(|i| {
                [
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                ]
            })
            .collect(),
        normals: vec![],
        uvs: vec![],
        indices: vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ],
        face_materials: vec![],
        materials: vec![],
        degenerate_dropped: 0,
    };
    write_ply(&cube, &dir.join("cube.ply"));
    let scene_with = |shape: &str| {
        format!(
            r#"
[camera]
type = "perspective"
origin = [2.5, 2.0, 4.0]
target = [0.0, 0.0, 0.0]
fov = 45
[film]
width = 40
height = 30
[materials.white]
type = "diffuse"
reflectance = 0.7
{shape}
[[lights]]
type = "point"
position = [3.0, 4.0, 2.0]
intensity = 60.0
"#
        )
    };
    let meshes = "[[shapes]]\ntype = \"mesh\"\nfile = \"cube.ply\"\nmaterial = \"white\"\nto_world = { scale = 0.5 }\n\n[[shapes]]\ntype = \"mesh\"\nfile = \"cube.ply\"\nmaterial = \"white\"\nto_world = [{ scale = 0.5 }, { translate = [0.0, 0.0, -1.5] }]\n";
    let cubes = "[[shapes]]\ntype = \"cube\"\nmaterial = \"white\"\nto_world = { scale = 0.5 }\n\n[[shapes]]\ntype = \"cube\"\nmaterial = \"white\"\nto_world = [{ scale = 0.5 }, { translate = [0.0, 0.0, -1.5] }]\n";
    let path = dir.join("meshes.toml");
    std::fs::write(&path, scene_with(meshes)).unwrap();
    let mesh_scene = lancer::scene::load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mesh_scene.meshes.len(), 1, "the file is read once");
    assert_eq!(mesh_scene.meshes[0].instances, 2);
    assert_eq!(mesh_scene.meshes[0].triangles, 12);
    let analytic = scene(&scene_with(cubes));
    let a = render_scene(&mesh_scene, 16, 0, 5);
    let b = render_scene(&analytic, 16, 0, 5);
    // Same camera samples, same geometry: pixels agree except where rounding differs at edges.
    let mut differing = 0;
    for y in 0..30 {
        for x in 0..40 {
            if (a.pixel(x, y).0 - b.pixel(x, y).0).abs().max_element() > 1e-3 {
                differing += 1;
            }
        }
    }
    assert!(differing <= 12, "{differing} of 1200 pixels differ");
    assert!(a.mean().max_component() > 0.01, "{:?}", a.mean());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn missing_and_broken_mesh_files_are_scene_errors() {
    let dir = std::env::temp_dir().join(format!("lancer-mesh-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("broken.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n",
    )
    .unwrap();
    for (file, line) in [("missing.obj", 8), ("broken.ply", 8)] {
        let src = format!("[camera]\ntype = \"perspective\"\norigin = [0, 0, 5]\ntarget = [0, 0, 0]\n\n[[shapes]]\ntype = \"mesh\"\nfile = \"{file}\"\n");
        let path = dir.join("s.toml");
        std::fs::write(&path, src).unwrap();
        let err = lancer::scene::load_file(&path).map(|_| ()).expect_err("must fail");
        assert_eq!(err.line(), Some(line), "{err}");
        assert!(err.to_string().contains(file), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn obj_materials_become_diffuse_reflectances() {
    let dir = data_dir();
    let objs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    // Find an OBJ with materials among the test data and use it with use_mtl.
    let with_mtl = objs.iter().find(|p| {
        lancer::mesh::load_mesh(p)
            .map(|m| m.materials.iter().any(|m| m.diffuse.is_some()))
            .unwrap_or(false)
    });
    let Some(obj) = with_mtl else {
        panic!("no OBJ with an MTL in tests/data/meshes")
    };
    let src = format!(
        "[camera]\ntype = \"perspective\"\norigin = [0, 0, 5]\ntarget = [0, 0, 0]\n\n[materials.grey]\ntype = \"diffuse\"\n\n[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nuse_mtl = true\nmaterial = \"grey\"\n",
        obj.display()
    );
    let s = lancer::scene::load_str(&src, std::path::Path::new("/s.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        s.material_names.iter().any(|n| n.contains(':')),
        "{:?}",
        s.material_names
    );
    assert!(s.prims[0].face_materials.is_some());
}

#[test]
fn bench_trace_prints_one_json_line() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["bench-trace", "--generate-sphere", "2", "--repeats", "1"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 1);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["triangles"], 320);
    for key in [
        "build_seconds",
        "bvh_bytes",
        "coherent_mrays_per_s",
        "incoherent_mrays_per_s",
        "threads",
        "hits_coherent",
        "hits_incoherent",
    ] {
        assert!(v.get(key).is_some(), "{key} missing in {text}");
    }
    // Every incoherent ray starts inside the sphere's box: most are inside the closed sphere and
    // must hit; coherent rays from z = 3 with a 20° half-angle see the unit sphere in the middle.
    assert!(v["hits_incoherent"].as_u64().unwrap() > 500_000);
    assert!(v["hits_coherent"].as_u64().unwrap() > 100_000);
}

#[test]
fn bench_trace_embree_backend() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args([
            "bench-trace",
            "--generate-sphere",
            "2",
            "--repeats",
            "1",
            "--backend",
            "embree",
        ])
        .output()
        .unwrap();
    if !cfg!(feature = "embree") {
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("--features embree") && err.contains("libembree-dev"),
            "{err}"
        );
        return;
    }
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert_eq!(lines[0]["backend"], "lancer");
    assert_eq!(lines[1]["backend"], "embree");
    assert!(lines[0].get("mismatches_coherent").is_none());
    for v in &lines {
        assert_eq!(v["triangles"], 320);
        assert!(v["coherent_mrays_per_s"].as_f64().unwrap() > 0.0);
    }
    assert!(lines[1]["mismatches_coherent"].as_u64().unwrap() < 100, "{text}");
    assert!(lines[1]["mismatches_incoherent"].as_u64().unwrap() < 100, "{text}");
}
