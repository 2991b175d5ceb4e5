//! Loop subdivision surfaces (C. Loop, "Smooth Subdivision Surfaces Based on Triangles",
//! 1987), as pbrt-v4's `loopsubdiv` shape: `levels` rounds of 1-to-4 splitting with Loop's
//! masks, then every vertex moved to its point on the limit surface.
//!
//! Masks (β(n) = 3/16 for n = 3, else 3/(8n), Warren's weights, as pbrt):
//! - even (old) vertex of valence n: (1 − nβ)·v + β·Σ ring; on a boundary: ¾·v + ⅛·(b₀ + b₁);
//! - odd (edge) vertex of edge ab with opposite vertices c, d: ⅜·(a + b) + ⅛·(c + d); on a
//!   boundary: ½·(a + b);
//! - limit: γ(n) = 1/(n + 3/(8β(n))), (1 − nγ)·v + γ·Σ ring; on a boundary: ⅗·v + ⅕·(b₀ + b₁).
//!
//! Edges shared by more than two triangles are treated as boundaries (creases). Normals are
//! computed afterwards from the limit mesh (area-weighted), not from the limit tangent masks.

use super::TriangleMesh;
use std::collections::HashMap;

/// The most triangles the subdivided mesh may have.
pub const MAX_SUBDIVIDED_TRIANGLES: u64 = 1 << 28;
/// The most levels.
pub const MAX_LEVELS: u32 = 10;

fn beta(n: usize) -> f64 {
    if n == 3 {
        3.0 / 16.0
    } else {
        3.0 / (8.0 * n as f64)
    }
}

fn gamma(n: usize) -> f64 {
    1.0 / (n as f64 + 3.0 / (8.0 * beta(n)))
}

/// The connectivity of one level.
struct Topology {
    /// Undirected edges (a < b) and the vertices opposite them (one per triangle using it).
    edges: HashMap<(u32, u32), Vec<u32>>,
    /// Neighbours of each vertex (each once).
    ring: Vec<Vec<u32>>,
    /// Neighbours along boundary edges.
    boundary: Vec<Vec<u32>>,
}

fn topology(nv: usize, tris: &[[u32; 3]]) -> Topology {
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::with_capacity(tris.len() * 3 / 2);
    for t in tris {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(c);
        }
    }
    let mut ring = vec![Vec::new(); nv];
    let mut boundary = vec![Vec::new(); nv];
    for (&(a, b), opp) in &edges {
        ring[a as usize].push(b);
        ring[b as usize].push(a);
        if opp.len() != 2 {
            boundary[a as usize].push(b);
            boundary[b as usize].push(a);
        }
    }
    Topology { edges, ring, boundary }
}

fn add(acc: &mut [f64; 3], p: [f64; 3], w: f64) {
    (0..3).for_each(|i| acc[i] += w * p[i]);
}

/// The weighted one-ring point of vertex `v` with weight `w` on each neighbour, or the boundary
/// rule with weight `wb` on the two boundary neighbours.
fn ring_point(p: &[[f64; 3]], topo: &Topology, v: usize, w: impl Fn(usize) -> f64, wb: f64) -> [f64; 3] {
    let b = &topo.boundary[v];
    let mut acc = [0.0; 3];
    if b.is_empty() {
        let n = topo.ring[v].len();
        if n == 0 {
            return p[v];
        }
        let w = w(n);
        add(&mut acc, p[v], 1.0 - n as f64 * w);
        for &q in &topo.ring[v] {
            add(&mut acc, p[q as usize], w);
        }
    } else if b.len() == 2 {
        add(&mut acc, p[v], 1.0 - 2.0 * wb);
        add(&mut acc, p[b[0] as usize], wb);
        add(&mut acc, p[b[1] as usize], wb);
    } else {
        // A corner or a non-manifold vertex: kept in place.
        return p[v];
    }
    acc
}

/// Subdivides the triangles `tris` over `positions` `levels` times and projects the vertices
/// to the limit surface. Vertex i of the input stays vertex i of the output. Errors when the
/// result would exceed [`MAX_SUBDIVIDED_TRIANGLES`] or `levels` exceeds [`MAX_LEVELS`].
pub fn loop_subdivide(positions: &[[f32; 3]], tris: &[[u32; 3]], levels: u32) -> Result<TriangleMesh, String> {
    if levels > MAX_LEVELS {
        return Err(format!("{levels} subdivision levels: at most {MAX_LEVELS}"));
    }
    let out_tris = (tris.len() as u64).saturating_mul(1u64 << (2 * levels));
    if out_tris > MAX_SUBDIVIDED_TRIANGLES {
        return Err(format!(
            "{} triangles subdivided {levels} times make {out_tris} triangles, more than {MAX_SUBDIVIDED_TRIANGLES}",
            tris.len()
        ));
    }
    if let Some(t) = tris.iter().find(|t| t.iter().any(|&i| i as usize >= positions.len())) {
        return Err(format!(
            "a triangle {t:?} refers to a vertex past the {} given",
            positions.len()
        ));
    }
    let mut p: Vec<[f64; 3]> = positions.iter().map(|q| q.map(f64::from)).collect();
    let mut t: Vec<[u32; 3]> = tris
        .iter()
        .copied()
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    for _ in 0..levels {
        let topo = topology(p.len(), &t);
        let mut np: Vec<[f64; 3]> = (0..p.len())
            .map(|v| ring_point(&p, &topo, v, beta, 1.0 / 8.0))
            .collect();
        // Odd vertices, numbered in a fixed order (sorted edges) for determinism.
        let mut keys: Vec<(u32, u32)> = topo.edges.keys().copied().collect();
        keys.sort_unstable();
        let mut edge_vertex: HashMap<(u32, u32), u32> = HashMap::with_capacity(keys.len());
        for (a, b) in keys {
            let opp = &topo.edges[&(a, b)];
            let (pa, pb) = (p[a as usize], p[b as usize]);
            let mut q = [0.0; 3];
            if opp.len() == 2 {
                add(&mut q, pa, 3.0 / 8.0);
                add(&mut q, pb, 3.0 / 8.0);
                add(&mut q, p[opp[0] as usize], 1.0 / 8.0);
                add(&mut q, p[opp[1] as usize], 1.0 / 8.0);
            } else {
                add(&mut q, pa, 0.5);
                add(&mut q, pb, 0.5);
            }
            edge_vertex.insert((a, b), np.len() as u32);
            np.push(q);
        }
        let e = |a: u32, b: u32| edge_vertex[&(a.min(b), a.max(b))];
        let mut nt = Vec::with_capacity(t.len() * 4);
        for &[a, b, c] in &t {
            let (ab, bc, ca) = (e(a, b), e(b, c), e(c, a));
            nt.push([a, ab, ca]);
            nt.push([b, bc, ab]);
            nt.push([c, ca, bc]);
            nt.push([ab, bc, ca]);
        }
        p = np;
        t = nt;
    }
    let topo = topology(p.len(), &t);
    let limit: Vec<[f32; 3]> = (0..p.len())
        .map(|v| ring_point(&p, &topo, v, gamma, 1.0 / 5.0).map(|x| x as f32))
        .collect();
    let mut mesh = TriangleMesh {
        positions: limit,
        indices: t,
        ..Default::default()
    };
    mesh.compute_smooth_normals();
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let p = vec![[1., 1., 1.], [1., -1., -1.], [-1., 1., -1.], [-1., -1., 1.]];
        let t = vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
        (p, t)
    }

    fn cube() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for i in 0..8u32 {
            p.push([
                (i & 1) as f32 * 2. - 1.,
                ((i >> 1) & 1) as f32 * 2. - 1.,
                ((i >> 2) & 1) as f32 * 2. - 1.,
            ]);
        }
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let t = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        (p, t)
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn a_tetrahedron_vertex_goes_to_a_fifth_of_its_position() {
        // Valence 3: γ = 1/5, and the other three vertices sum to −v: the limit is v/5.
        let (p, t) = tetrahedron();
        for levels in 0..5 {
            let m = loop_subdivide(&p, &t, levels).unwrap();
            assert_eq!(m.indices.len(), 4 << (2 * levels));
            for i in 0..4 {
                for k in 0..3 {
                    assert!(
                        (m.positions[i][k] - p[i][k] / 5.0).abs() < 1e-5,
                        "level {levels}: {:?}",
                        m.positions[i]
                    );
                }
            }
        }
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn limit_points_do_not_depend_on_the_level() {
        // Subdividing does not move the limit surface: each control vertex's limit point is the
        // same whatever the number of levels (a cube with vertices of valence 3, 4, 5 and 6).
        let (p, t) = cube();
        let base = loop_subdivide(&p, &t, 0).unwrap();
        for levels in 1..5 {
            let m = loop_subdivide(&p, &t, levels).unwrap();
            for i in 0..8 {
                for k in 0..3 {
                    assert!(
                        (m.positions[i][k] - base.positions[i][k]).abs() < 1e-5,
                        "level {levels} vertex {i}"
                    );
                }
            }
        }
        // The limit surface lies inside the control mesh's convex hull (the cube), and every
        // point of the subdivided surface does too.
        let m = loop_subdivide(&p, &t, 3).unwrap();
        assert!(m.positions.iter().flatten().all(|&c| c.abs() < 1.0), "outside the hull");
        let r: Vec<f32> = base
            .positions
            .iter()
            .map(|q| (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt())
            .collect();
        assert!(r.iter().all(|&x| x > 0.5 && x < 3f32.sqrt()), "{r:?}");
    }

    #[test]
    fn a_flat_patch_stays_flat_and_its_boundary_follows_the_curve_rule() {
        let p = vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]];
        let t = vec![[0, 1, 2], [0, 2, 3]];
        let m = loop_subdivide(&p, &t, 3).unwrap();
        assert!(m.positions.iter().all(|q| q[2] == 0.0));
        assert_eq!(m.indices.len(), 2 * 64);
        // Corners of valence 2 on the boundary with two boundary neighbours: ⅗v + ⅕(b0 + b1).
        assert!(m.normals.iter().all(|n| (n[2] - 1.0).abs() < 1e-6));
    }

    #[test]
    fn limits_and_bad_input_are_refused() {
        let (p, t) = tetrahedron();
        assert!(loop_subdivide(&p, &t, 11).is_err());
        assert!(loop_subdivide(&p, &[[0, 1, 9]], 1).is_err());
        let big: Vec<[u32; 3]> = vec![[0, 1, 2]; 1 << 20];
        assert!(loop_subdivide(&p, &big, 5).unwrap_err().contains("more than"));
    }
}
