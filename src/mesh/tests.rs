//! Unit tests of validation, smooth normals and bounds on meshes built in memory.

use super::*;

/// A unit square in z = 0 facing +z, as two triangles.
fn square() -> TriangleMesh {
    TriangleMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        ..Default::default()
    }
}

#[test]
fn degenerate_triangles_are_dropped_and_counted() {
    let mut m = square();
    m.positions.push([2.0, 0.0, 0.0]);
    m.indices.extend([[0, 0, 1], [0, 1, 4], [1, 2, 2]]); // repeated index, collinear, repeated
    m.materials = vec![MeshMaterial {
        name: "a".into(),
        diffuse: None,
    }];
    m.face_materials = vec![0; 5];
    m.validate().unwrap();
    assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.face_materials.len(), 2);
    assert_eq!(m.degenerate_dropped, 3);
}

#[test]
fn tiny_triangles_are_not_degenerate() {
    let mut m = square();
    for p in &mut m.positions {
        *p = p.map(|c| c * 1e-20);
    }
    m.validate().unwrap();
    assert_eq!((m.indices.len(), m.degenerate_dropped), (2, 0));
}

#[test]
fn errors_name_the_vertex_or_triangle() {
    let mut m = square();
    m.positions[2][1] = f32::NAN;
    let e = m.validate().unwrap_err().to_string();
    assert!(e.starts_with("<in-memory mesh>: vertex 2: position"), "{e}");

    let mut m = square();
    m.indices[1][2] = 7;
    let e = m.validate().unwrap_err().to_string();
    assert_eq!(
        e,
        "<in-memory mesh>: triangle 1: vertex index 7 out of range (the mesh has 4 vertices)"
    );

    let mut m = square();
    m.normals = vec![[0.0, 0.0, 1.0]; 3];
    let e = m.validate().unwrap_err().to_string();
    assert!(e.contains("3 normals for 4 vertices"), "{e}");

    let mut m = square();
    m.face_materials = vec![0, 1];
    let e = m.validate().unwrap_err().to_string();
    assert!(e.contains("triangle 0: material index 0 out of range"), "{e}");
}

#[test]
fn smooth_normals_are_area_weighted_and_unit() {
    // Two faces sharing vertex 0: a large one facing +z and a small one facing +x.
    let mut m = TriangleMesh {
        positions: vec![
            [0.0; 3],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        indices: vec![[0, 1, 2], [0, 3, 4]],
        ..Default::default()
    };
    m.compute_smooth_normals();
    let n0 = m.normals[0];
    // Sum of cross products: (0,0,4) + (1,0,0) → normalised.
    let len = 17f32.sqrt();
    assert!(
        (n0[0] - 1.0 / len).abs() < 1e-6 && (n0[2] - 4.0 / len).abs() < 1e-6,
        "{n0:?}"
    );
    for n in &m.normals {
        assert!((n.iter().map(|c| c * c).sum::<f32>() - 1.0).abs() < 1e-6);
    }
}

#[test]
fn validate_renormalises_and_repairs_normals() {
    let mut m = square();
    m.normals = vec![[0.0, 0.0, 2.0], [0.0; 3], [f32::NAN, 0.0, 0.0], [0.0, 3.0, 4.0]];
    m.validate().unwrap();
    assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
    assert_eq!(m.normals[1], [0.0, 0.0, 1.0]); // repaired from the faces
    assert_eq!(m.normals[2], [0.0, 0.0, 1.0]);
    assert_eq!(m.normals[3], [0.0, 0.6, 0.8]);
}

#[test]
fn bounds_cover_the_used_vertices() {
    let mut m = square();
    m.positions.push([100.0, 100.0, 100.0]); // unused
    assert_eq!(m.bounds(), ([0.0; 3], [1.0, 1.0, 0.0]));
    assert_eq!(
        TriangleMesh::default().bounds(),
        ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3])
    );
}

#[test]
fn limits_are_checked() {
    let e = check_limits("big.ply", MAX_TRIANGLES + 1, 3).unwrap_err().to_string();
    assert_eq!(
        e,
        "big.ply: triangles (2147483649) exceeds the format limit of 2147483648 (indices are 32-bit; no option raises it)"
    );
    assert!(check_limits("big.ply", MAX_TRIANGLES, MAX_VERTICES).is_ok());
}

#[test]
fn unknown_extension_is_an_error() {
    let e = load_mesh(Path::new("model.stl")).unwrap_err().to_string();
    assert!(e.starts_with("model.stl: unknown mesh format"), "{e}");
    let e = load_mesh(Path::new("no_such_file.OBJ")).unwrap_err().to_string();
    assert!(e.starts_with("no_such_file.OBJ: cannot read the file"), "{e}");
}
