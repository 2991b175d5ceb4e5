//! Writes a [`TriangleMesh`] as a binary little-endian PLY file: `x y z` (float), `nx ny nz`
//! and `u v` when the mesh has them, and faces as `uchar`-counted `int` index lists; what
//! `lancer convert` writes for meshes that were inline in a Mitsuba or pbrt scene.

use super::TriangleMesh;
use std::io::Write;
use std::path::Path;

/// The bytes of the PLY file for `mesh`.
pub fn ply_bytes(mesh: &TriangleMesh) -> Vec<u8> {
    let normals = mesh.normals.len() == mesh.positions.len() && !mesh.normals.is_empty();
    let uvs = mesh.uvs.len() == mesh.positions.len() && !mesh.uvs.is_empty();
    let mut head = String::from("ply\nformat binary_little_endian 1.0\ncomment written by lancer\n");
    head.push_str(&format!("element vertex {}\n", mesh.positions.len()));
    head.push_str("property float x\nproperty float y\nproperty float z\n");
    if normals {
        head.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    if uvs {
        head.push_str("property float u\nproperty float v\n");
    }
    head.push_str(&format!(
        "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.indices.len()
    ));
    let mut out = head.into_bytes();
    for (i, p) in mesh.positions.iter().enumerate() {
        p.iter().for_each(|c| out.extend_from_slice(&c.to_le_bytes()));
        if normals {
            mesh.normals[i]
                .iter()
                .for_each(|c| out.extend_from_slice(&c.to_le_bytes()));
        }
        if uvs {
            mesh.uvs[i].iter().for_each(|c| out.extend_from_slice(&c.to_le_bytes()));
        }
    }
    for t in &mesh.indices {
        out.push(3);
        t.iter().for_each(|&i| out.extend_from_slice(&(i as i32).to_le_bytes()));
    }
    out
}

/// Writes `mesh` to `path` (see [`ply_bytes`]).
pub fn write_ply(mesh: &TriangleMesh, path: &Path) -> std::io::Result<()> {
    let mut f = std::fs::File::create(path)?;
    f.write_all(&ply_bytes(mesh))?;
    f.sync_all()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_meshes_read_back() {
        let m = TriangleMesh {
            positions: vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.5]],
            normals: vec![[0., 0., 1.]; 4],
            uvs: vec![[0., 0.], [1., 0.], [0., 1.], [1., 1.]],
            indices: vec![[0, 1, 2], [1, 3, 2]],
            ..Default::default()
        };
        let dir = std::env::temp_dir().join(format!("lancer-plyw-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("m.ply");
        write_ply(&m, &p).unwrap();
        let back = crate::mesh::load_mesh(&p).unwrap();
        assert_eq!(back.positions, m.positions);
        assert_eq!(back.indices, m.indices);
        assert_eq!(back.normals, m.normals);
        assert_eq!(back.uvs, m.uvs);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
