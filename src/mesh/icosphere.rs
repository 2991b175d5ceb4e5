//! A generated test mesh: the icosphere (a subdivided icosahedron projected to the sphere),
//! radially displaced so that the BVH sees an uneven, closed surface.

use super::TriangleMesh;
use std::collections::HashMap;

/// The icosphere of subdivision level `level` (20·4^level triangles, 1,310,720 at level 8),
/// radius 1 displaced radially by up to ±`displacement` with a smooth deterministic pattern.
/// It is closed and consistently wound (counter-clockwise seen from outside).
pub fn icosphere(level: u32, displacement: f32) -> TriangleMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut pos: Vec<[f64; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| normalize(*p))
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(faces.len() * 3 / 2);
        let mut next = Vec::with_capacity(faces.len() * 4);
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<[f64; 3]>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (p, q) = (pos[a as usize], pos[b as usize]);
                pos.push(normalize([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                pos.len() as u32 - 1
            })
        };
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let positions = pos
        .iter()
        .map(|p| {
            let r = 1.0 + displacement as f64 * ((7.0 * p[0]).sin() * (5.0 * p[1]).sin() * (6.0 * p[2]).cos());
            [(p[0] * r) as f32, (p[1] * r) as f32, (p[2] * r) as f32]
        })
        .collect();
    TriangleMesh {
        positions,
        normals: Vec::new(),
        uvs: Vec::new(),
        indices: faces,
        face_materials: Vec::new(),
        materials: Vec::new(),
        degenerate_dropped: 0,
    }
}

fn normalize(p: [f64; 3]) -> [f64; 3] {
    let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / l, p[1] / l, p[2] / l]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_closedness() {
        let m = icosphere(3, 0.1);
        assert_eq!(m.indices.len(), 20 * 64);
        // Euler: V − E + F = 2 for a closed genus-0 surface, with E = 3F/2.
        let (v, f) = (m.positions.len() as i64, m.indices.len() as i64);
        assert_eq!(v - 3 * f / 2 + f, 2);
        // Every edge is shared by exactly two triangles, in opposite directions.
        let mut edges = std::collections::HashMap::new();
        for t in &m.indices {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        assert!(edges
            .iter()
            .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)));
    }
}
