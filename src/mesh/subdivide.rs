//! Loop subdivision surfaces (C. Loop, "Smooth Subdivision Surfaces Based on Triangles",
//! 1987), as pbrt-v4's `loopsubdiv` shape: `levels` rounds of 1-to-4 splitting with Loop's
//! masks, then every vertex moved to its point on the limit surface, with the exact normal of
//! the limit surface there.
//!
//! Masks (β(n) = 3/16 for n = 3, else 3/(8n), Warren's weights, as pbrt):
//! - even (old) vertex of valence n: (1 − nβ)·v + β·Σ ring; on a boundary: ¾·v + ⅛·(b₀ + b₁);
//! - odd (edge) vertex of edge ab with opposite vertices c, d: ⅜·(a + b) + ⅛·(c + d); on a
//!   boundary: ½·(a + b);
//! - limit: γ(n) = 1/(n + 3/(8β(n))), (1 − nγ)·v + γ·Σ ring; on a boundary: ⅗·v + ⅕·(b₀ + b₁).
//!
//! Normals are the cross product of the two limit tangents (Loop's tangent masks, as pbrt-v3's
//! `loopsubdiv.cpp` and Hoppe et al., "Piecewise Smooth Surface Reconstruction", 1994), applied
//! to the last level's control points, with the one-ring r₀ … r₍ₙ₋₁₎ in counter-clockwise
//! order (the faces' winding):
//! - interior vertex: t₁ = Σ cos(2πi/n)·rᵢ, t₂ = Σ sin(2πi/n)·rᵢ, normal t₁ × t₂;
//! - boundary vertex (ring from one boundary neighbour to the other): along the boundary
//!   s = r₍ₙ₋₁₎ − r₀; across it t = r₀ + r₁ − 2v (n = 2), r₁ − v (n = 3),
//!   −r₀ + 2r₁ + 2r₂ − r₃ − 2v (n = 4), else with θ = π/(n − 1):
//!   −[sin θ·(r₀ + r₍ₙ₋₁₎) + Σ₁ⁿ⁻² (2 cos θ − 2)·sin(iθ)·rᵢ]; normal t × s.
//!
//! Vertices where these do not apply (a corner of more than two boundary edges, a
//! non-manifold or inconsistently wound fan) or give a zero normal get the area-weighted
//! normal of the limit mesh.
//!
//! The control mesh is the input welded by position: vertices at the same place (bit for bit)
//! are one control vertex, so that uv and normal seams, where files split vertices, neither
//! crease nor crack the surface. Edges shared by more than two triangles are treated as
//! boundaries (creases). Texture coordinates are face-varying: the uv corners form their own
//! mesh (split at seams), subdivided and projected with the same masks as the positions, seams
//! being boundaries of that mesh. On a flat patch whose uv is an affine function of the
//! position, the subdivided uv is the same function of the subdivided position. Each child
//! triangle keeps its parent's face material.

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
    // The map's iteration order is random: sorted, the sums over rings are deterministic.
    ring.iter_mut().chain(&mut boundary).for_each(|r| r.sort_unstable());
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

/// The result of one level of [`refine`]: points, triangles, and each edge's new vertex.
type Refined = (Vec<[f64; 3]>, Vec<[u32; 3]>, HashMap<(u32, u32), u32>);

/// One level of Loop subdivision of the points `p` over the triangles `t`: the new points
/// (even vertices first, keeping their indices, then one per edge in sorted edge order), the
/// new triangles (four per triangle, in order) and the index of each edge's new vertex.
fn refine(p: &[[f64; 3]], t: &[[u32; 3]]) -> Refined {
    let topo = topology(p.len(), t);
    let mut np: Vec<[f64; 3]> = (0..p.len()).map(|v| ring_point(p, &topo, v, beta, 1.0 / 8.0)).collect();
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
    for &[a, b, c] in t {
        let (ab, bc, ca) = (e(a, b), e(b, c), e(c, a));
        nt.push([a, ab, ca]);
        nt.push([b, bc, ab]);
        nt.push([c, ca, bc]);
        nt.push([ab, bc, ca]);
    }
    (np, nt, edge_vertex)
}

/// The points of `p` moved to the limit surface of the triangles `t`.
fn limit_points(p: &[[f64; 3]], topo: &Topology) -> Vec<[f64; 3]> {
    (0..p.len()).map(|v| ring_point(p, topo, v, gamma, 1.0 / 5.0)).collect()
}

/// The uv corners: the input's vertices and their descendants, each with the control vertex
/// it sits on and its uv (as a point with z = 0, so that the position masks apply).
struct Corners {
    control: Vec<u32>,
    uv: Vec<[f64; 3]>,
    tris: Vec<[u32; 3]>,
}

impl Corners {
    /// One level, after the control mesh's: `edge_vertex` numbers the control edges' vertices.
    fn refine(&mut self, t: &[[u32; 3]], edge_vertex: &HashMap<(u32, u32), u32>) {
        let (uv, tris, corner_edge) = refine(&self.uv, &self.tris);
        let mut control = std::mem::take(&mut self.control);
        control.resize(uv.len(), 0);
        for (ct, wt) in t.iter().zip(&self.tris) {
            for k in 0..3 {
                let (a, b) = (wt[k], wt[(k + 1) % 3]);
                let (ca, cb) = (ct[k], ct[(k + 1) % 3]);
                control[corner_edge[&(a.min(b), a.max(b))] as usize] = edge_vertex[&(ca.min(cb), ca.max(cb))];
            }
        }
        *self = Corners { control, uv, tris };
    }
}

/// Unit limit normals of the control points `p` (the last level) over the triangles `t`;
/// `fallback` holds the area-weighted normals of the limit mesh, used where the tangent masks
/// do not apply.
fn limit_normals(p: &[[f64; 3]], t: &[[u32; 3]], topo: &Topology, fallback: &[[f32; 3]]) -> Vec<[f32; 3]> {
    // The fan of each vertex v: (a, b) for each triangle (v, a, b), counter-clockwise.
    let mut start = vec![0usize; p.len() + 1];
    for tri in t {
        for &v in tri {
            start[v as usize + 1] += 1;
        }
    }
    for v in 0..p.len() {
        start[v + 1] += start[v];
    }
    let mut fan = vec![(0u32, 0u32); start[p.len()]];
    let mut fill = start.clone();
    for tri in t {
        for k in 0..3 {
            let v = tri[k] as usize;
            fan[fill[v]] = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            fill[v] += 1;
        }
    }
    let mut ring = Vec::new();
    (0..p.len())
        .map(|v| {
            let pairs = &mut fan[start[v]..start[v + 1]];
            pairs.sort_unstable();
            let boundary = match topo.boundary[v].len() {
                0 => false,
                2 => true,
                _ => return fallback[v],
            };
            if !ordered_ring(pairs, boundary, topo.ring[v].len(), &mut ring) {
                return fallback[v];
            }
            let n = tangent_normal(p, v, &ring, boundary);
            super::normalize(n).unwrap_or(fallback[v])
        })
        .collect()
}

/// The one-ring of a vertex in counter-clockwise order from its fan `pairs` (sorted), into
/// `ring`: `valence` vertices, a cycle for an interior vertex, from one boundary neighbour to
/// the other for a boundary one. False when the fan is not a single consistently wound disc
/// (or half disc).
fn ordered_ring(pairs: &[(u32, u32)], boundary: bool, valence: usize, ring: &mut Vec<u32>) -> bool {
    ring.clear();
    let faces = if boundary { valence.wrapping_sub(1) } else { valence };
    if valence < 2 || pairs.len() != faces || pairs.windows(2).any(|w| w[0].0 == w[1].0) {
        return false;
    }
    let next = |a: u32| pairs.binary_search_by_key(&a, |q| q.0).ok().map(|i| pairs[i].1);
    let first = if boundary {
        match pairs.iter().find(|q| pairs.iter().all(|r| r.1 != q.0)) {
            Some(q) => q.0,
            None => return false,
        }
    } else {
        pairs[0].0
    };
    let mut cur = first;
    ring.push(cur);
    for i in 0..faces {
        let Some(b) = next(cur) else { return false };
        cur = b;
        let last = i + 1 == faces;
        if last && !boundary {
            return cur == first;
        }
        if cur == first {
            return false;
        }
        ring.push(cur);
    }
    ring.len() == valence
}

/// The unnormalised limit normal at control vertex `v` from its ordered one-ring.
fn tangent_normal(p: &[[f64; 3]], v: usize, ring: &[u32], boundary: bool) -> [f64; 3] {
    // Masks whose weights sum to zero act on differences, taken from v for precision.
    let d = |i: usize| {
        let (q, c) = (p[ring[i] as usize], p[v]);
        [q[0] - c[0], q[1] - c[1], q[2] - c[2]]
    };
    let n = ring.len();
    let mut s = [0.0; 3];
    let mut t = [0.0; 3];
    if !boundary {
        for i in 0..n {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            add(&mut s, d(i), a.cos());
            add(&mut t, d(i), a.sin());
        }
        return super::cross(s, t);
    }
    add(&mut s, d(n - 1), 1.0);
    add(&mut s, d(0), -1.0);
    match n {
        2 => {
            add(&mut t, d(0), 1.0);
            add(&mut t, d(1), 1.0);
        }
        3 => add(&mut t, d(1), 1.0),
        4 => {
            add(&mut t, d(0), -1.0);
            add(&mut t, d(1), 2.0);
            add(&mut t, d(2), 2.0);
            add(&mut t, d(3), -1.0);
        }
        _ => {
            let theta = std::f64::consts::PI / (n - 1) as f64;
            add(&mut t, d(0), -theta.sin());
            add(&mut t, d(n - 1), -theta.sin());
            for i in 1..n - 1 {
                add(&mut t, d(i), -(2.0 * theta.cos() - 2.0) * (i as f64 * theta).sin());
            }
        }
    }
    super::cross(t, s)
}

/// Subdivides the triangles `tris` over `positions` `levels` times and projects the vertices
/// to the limit surface: [`subdivide_mesh`] of a mesh with only positions and triangles.
pub fn loop_subdivide(positions: &[[f32; 3]], tris: &[[u32; 3]], levels: u32) -> Result<TriangleMesh, String> {
    let mesh = TriangleMesh {
        positions: positions.to_vec(),
        indices: tris.to_vec(),
        ..Default::default()
    };
    subdivide_mesh(&mesh, levels)
}

/// Subdivides `mesh` `levels` times and projects its vertices to the limit surface, with the
/// limit surface's normals. The uvs (where the mesh has one per vertex) are subdivided
/// face-varying (see the module docs), each child triangle keeps its parent's
/// `face_materials` entry, and `materials` are kept. When no two vertices share a position
/// and the mesh has no uvs, vertex i of the input is vertex i of the output, and the output's
/// vertices are the control vertices; with uvs, they are the uv corners (vertex i of the input
/// still vertex i). Triangles with a repeated (welded) vertex are dropped and counted. Errors
/// when the result would exceed [`MAX_SUBDIVIDED_TRIANGLES`] or `levels` exceeds
/// [`MAX_LEVELS`].
pub fn subdivide_mesh(mesh: &TriangleMesh, levels: u32) -> Result<TriangleMesh, String> {
    let (positions, tris) = (&mesh.positions, &mesh.indices);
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
    // Weld: control vertex of each input vertex, numbered by first appearance (`+ 0.0` makes
    // −0 and +0 one place).
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    let mut p: Vec<[f64; 3]> = Vec::with_capacity(positions.len());
    let weld: Vec<u32> = positions
        .iter()
        .map(|q| {
            *first.entry(q.map(|c| (c + 0.0).to_bits())).or_insert_with(|| {
                p.push(q.map(f64::from));
                p.len() as u32 - 1
            })
        })
        .collect();
    drop(first);
    let has_uvs = !mesh.uvs.is_empty() && mesh.uvs.len() == positions.len();
    let has_materials = !mesh.face_materials.is_empty() && mesh.face_materials.len() == tris.len();
    let kept: Vec<usize> = (0..tris.len())
        .filter(|&i| {
            let c = tris[i].map(|v| weld[v as usize]);
            c[0] != c[1] && c[1] != c[2] && c[0] != c[2]
        })
        .collect();
    let mut t: Vec<[u32; 3]> = kept.iter().map(|&i| tris[i].map(|v| weld[v as usize])).collect();
    let mut face_materials: Vec<u32> = if has_materials {
        kept.iter().map(|&i| mesh.face_materials[i]).collect()
    } else {
        Vec::new()
    };
    let mut corners = has_uvs.then(|| Corners {
        control: weld.clone(),
        uv: mesh.uvs.iter().map(|uv| [uv[0] as f64, uv[1] as f64, 0.0]).collect(),
        tris: kept.iter().map(|&i| tris[i]).collect(),
    });
    for _ in 0..levels {
        let (np, nt, edge_vertex) = refine(&p, &t);
        if let Some(c) = &mut corners {
            c.refine(&t, &edge_vertex);
        }
        face_materials = face_materials.iter().flat_map(|&m| [m; 4]).collect();
        p = np;
        t = nt;
    }
    let topo = topology(p.len(), &t);
    let limit: Vec<[f32; 3]> = limit_points(&p, &topo)
        .into_iter()
        .map(|q| q.map(|x| x as f32))
        .collect();
    let mut out = TriangleMesh {
        positions: limit,
        indices: t,
        ..Default::default()
    };
    out.compute_smooth_normals();
    out.normals = limit_normals(&p, &out.indices, &topo, &out.normals);
    drop(topo);
    if let Some(c) = corners {
        let uv_topo = topology(c.uv.len(), &c.tris);
        out.uvs = limit_points(&c.uv, &uv_topo)
            .into_iter()
            .map(|q| [q[0] as f32, q[1] as f32])
            .collect();
        out.positions = c.control.iter().map(|&v| out.positions[v as usize]).collect();
        out.normals = c.control.iter().map(|&v| out.normals[v as usize]).collect();
        out.indices = c.tris;
    }
    out.face_materials = face_materials;
    out.materials = mesh.materials.clone();
    out.degenerate_dropped = mesh.degenerate_dropped + (tris.len() - kept.len());
    Ok(out)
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

    fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    fn unit(a: [f32; 3]) -> [f32; 3] {
        let l = dot(a, a).sqrt();
        a.map(|c| c / l)
    }

    /// The angle between two vectors, in degrees (atan2 of |a × b| and a·b, accurate near 0).
    fn degrees(a: [f32; 3], b: [f32; 3]) -> f32 {
        let (a, b) = (a.map(f64::from), b.map(f64::from));
        let c = super::super::cross(a, b);
        let sin = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let cos = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        sin.atan2(cos).to_degrees() as f32
    }

    /// Each control vertex's limit normal does not depend on the level, and it is the normal
    /// of the limit surface: the area-weighted normals of a much finer limit mesh converge to
    /// it.
    fn check_normals(p: &[[f32; 3]], t: &[[u32; 3]], coarse: u32, fine: u32, max_degrees: f32) {
        check_normals_but(p, t, coarse, fine, max_degrees, &[]);
    }

    /// [`check_normals`], with the vertices `rough` (irregular boundary vertices of the control
    /// mesh, where Hoppe's masks, exact for Hoppe's modified boundary rules, are not for
    /// pbrt's plain ones) only within 10°.
    fn check_normals_but(p: &[[f32; 3]], t: &[[u32; 3]], coarse: u32, fine: u32, max_degrees: f32, rough: &[usize]) {
        let m = loop_subdivide(p, t, coarse).unwrap();
        let f = loop_subdivide(p, t, fine).unwrap();
        let mut area = TriangleMesh {
            positions: f.positions.clone(),
            indices: f.indices.clone(),
            ..Default::default()
        };
        area.compute_smooth_normals();
        for i in 0..m.positions.len() {
            let (n, nf) = (m.normals[i], f.normals[i]);
            if rough.contains(&i) {
                let d = degrees(n, area.normals[i]);
                assert!(d < 10.0, "vertex {i}: {d}° from the fine mesh's normal");
                continue;
            }
            assert!(
                degrees(n, nf) < 1e-3,
                "vertex {i}: {n:?} at level {coarse}, {nf:?} at {fine}"
            );
            let d = degrees(n, area.normals[i]);
            assert!(d < max_degrees, "vertex {i}: {d}° from the fine mesh's normal");
        }
    }

    #[test]
    fn an_icosahedron_has_radial_limit_normals_at_its_vertices() {
        // By symmetry the limit normal at each of the 12 vertices (valence 5) is radial, and it
        // is what t1 × t2 gives on the first ring.
        let ico = crate::mesh::icosphere(0, 0.0);
        for levels in 0..4 {
            let m = loop_subdivide(&ico.positions, &ico.indices, levels).unwrap();
            for i in 0..12 {
                let d = degrees(m.normals[i], unit(ico.positions[i]));
                assert!(d < 1e-3, "level {levels} vertex {i}: {d}°");
            }
            // Everywhere else the limit surface is close to a sphere: normals within a few
            // degrees of radial.
            let worst = (0..m.positions.len())
                .map(|i| degrees(m.normals[i], unit(m.positions[i])))
                .fold(0.0, f32::max);
            assert!(worst < 5.0, "level {levels}: {worst}°");
        }
        check_normals(&ico.positions, &ico.indices, 1, 5, 0.05);
    }

    #[test]
    fn limit_normals_match_the_limit_surface_at_every_valence() {
        // A tetrahedron's limit normals at its vertices are radial (symmetry); the cube has
        // vertices of valence 3 to 6, the displaced icosphere an uneven surface.
        let (p, t) = tetrahedron();
        let m = loop_subdivide(&p, &t, 2).unwrap();
        for (n, q) in m.normals.iter().zip(&p) {
            assert!(degrees(*n, unit(*q)) < 1e-3);
        }
        check_normals(&p, &t, 1, 5, 0.2);
        let (p, t) = cube();
        check_normals(&p, &t, 1, 5, 0.2);
        let ico = crate::mesh::icosphere(1, 0.15);
        check_normals(&ico.positions, &ico.indices, 1, 4, 0.2);
    }

    /// A triangulated n × n grid of the unit square in z = 0, counter-clockwise seen from +z.
    fn grid(n: u32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let p = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| [i as f32 / n as f32, j as f32 / n as f32, 0.0]))
            .collect();
        let v = |i: u32, j: u32| j * (n + 1) + i;
        let t = (0..n)
            .flat_map(|j| {
                (0..n).flat_map(move |i| {
                    [
                        [v(i, j), v(i + 1, j), v(i + 1, j + 1)],
                        [v(i, j), v(i + 1, j + 1), v(i, j + 1)],
                    ]
                })
            })
            .collect();
        (p, t)
    }

    #[test]
    fn a_flat_patch_has_exactly_the_plane_normal() {
        // Interior vertices of valence 6, boundary ones of valence 2 to 4 (and more after
        // subdivision), corners.
        for n in [1, 3] {
            let (p, t) = grid(n);
            for levels in 0..4 {
                let m = loop_subdivide(&p, &t, levels).unwrap();
                assert!(
                    m.normals.iter().all(|&q| q == [0.0, 0.0, 1.0]),
                    "grid {n} level {levels}"
                );
            }
            // Wound the other way, the normal flips.
            let flipped: Vec<[u32; 3]> = t.iter().map(|&[a, b, c]| [a, c, b]).collect();
            let m = loop_subdivide(&p, &flipped, 2).unwrap();
            assert!(m.normals.iter().all(|&q| q == [0.0, 0.0, -1.0]));
        }
    }

    #[test]
    fn boundary_normals_match_the_limit_surface() {
        // An icosahedron with the cap around vertex 0 removed: an open surface whose boundary
        // is a pentagon of valence-4 vertices, and whose boundary vertices after subdivision
        // have valence 4 (regular) or 3.
        let ico = crate::mesh::icosphere(0, 0.0);
        let open: Vec<[u32; 3]> = ico.indices.iter().copied().filter(|t| !t.contains(&0)).collect();
        let m = loop_subdivide(&ico.positions, &open, 2).unwrap();
        let boundary = [1usize, 5, 7, 10, 11];
        for &i in &boundary {
            // By symmetry the normal lies in the plane of the axis and the vertex, and points out.
            let n = m.normals[i];
            assert!(dot(n, unit(ico.positions[i])) > 0.5, "vertex {i}: {n:?}");
            let axis = unit(ico.positions[0]);
            let off = dot(
                unit(super::super::cross(ico.positions[i].map(f64::from), axis.map(f64::from)).map(|c| c as f32)),
                n,
            );
            assert!(off.abs() < 1e-5, "vertex {i}: {off}");
        }
        check_normals(&ico.positions, &open, 1, 5, 0.5);
        // A flat patch's boundary normals are covered above; an open cylinder-like strip is not
        // flat along its boundary.
        let (p, t) = cube();
        let open: Vec<[u32; 3]> = t[2..].to_vec();
        check_normals_but(&p, &open, 1, 5, 0.5, &[0, 1, 2, 3]);
    }

    #[test]
    fn uvs_follow_the_position_on_a_flat_patch() {
        // uv = A·p + b at the control vertices stays so at every subdivided vertex: the uvs are
        // subdivided and projected with the positions' masks.
        let uv_of = |q: [f32; 3]| [0.5 * q[0] + 0.25 * q[1] + 0.1, -0.3 * q[0] + 0.8 * q[1]];
        for n in [1, 3] {
            let (p, t) = grid(n);
            let mesh = TriangleMesh {
                uvs: p.iter().map(|&q| uv_of(q)).collect(),
                positions: p,
                indices: t,
                ..Default::default()
            };
            let m = subdivide_mesh(&mesh, 3).unwrap();
            assert_eq!(m.uvs.len(), m.positions.len());
            assert!(m.positions.len() >= 81);
            for (q, uv) in m.positions.iter().zip(&m.uvs) {
                let want = uv_of(*q);
                assert!(
                    (uv[0] - want[0]).abs() < 1e-6 && (uv[1] - want[1]).abs() < 1e-6,
                    "{q:?}: {uv:?} vs {want:?}"
                );
            }
        }
    }

    #[test]
    fn a_uv_seam_neither_creases_nor_cracks_the_surface() {
        // The cube with face 0 (z = −1) on its own copies of its four vertices, as an OBJ with a
        // uv chart per face gives: welded by position, the surface is the cube's; the uvs on
        // each side of the seam are each side's own.
        let (p, t) = cube();
        let mut split = p.clone();
        let mut copy = HashMap::new();
        let mut ts = t.clone();
        for tri in &mut ts[0..2] {
            for v in tri.iter_mut() {
                *v = *copy.entry(*v).or_insert_with(|| {
                    split.push(p[*v as usize]);
                    split.len() as u32 - 1
                });
            }
        }
        let uvs: Vec<[f32; 2]> = (0..split.len())
            .map(|i| if i < 8 { [0.0, 0.0] } else { [1.0, 1.0] })
            .collect();
        let seam = TriangleMesh {
            positions: split,
            uvs,
            indices: ts,
            ..Default::default()
        };
        let plain = loop_subdivide(&p, &t, 3).unwrap();
        let m = subdivide_mesh(&seam, 3).unwrap();
        assert_eq!(m.indices.len(), plain.indices.len());
        assert!(m.positions.len() > plain.positions.len());
        for (a, b) in m.indices.iter().zip(&plain.indices) {
            for k in 0..3 {
                let (i, j) = (a[k] as usize, b[k] as usize);
                assert_eq!(m.positions[i], plain.positions[j]);
                assert_eq!(m.normals[i], plain.normals[j]);
            }
        }
        // Triangles from face 0 have uv (1, 1) at every corner, the others (0, 0).
        let per_parent = 64;
        for (k, tri) in m.indices.iter().enumerate() {
            let want = if k < 2 * per_parent { [1.0, 1.0] } else { [0.0, 0.0] };
            assert!(tri.iter().all(|&v| m.uvs[v as usize] == want), "triangle {k}");
        }
        // The input's vertices keep their indices.
        assert_eq!(&m.positions[..8], &plain.positions[..8]);
    }

    #[test]
    fn child_triangles_keep_their_parents_material() {
        let (p, t) = cube();
        let mesh = TriangleMesh {
            positions: p,
            face_materials: (0..t.len() as u32).map(|i| i % 3).collect(),
            indices: t,
            materials: (0..3)
                .map(|i| super::super::MeshMaterial {
                    name: format!("m{i}"),
                    diffuse: None,
                })
                .collect(),
            ..Default::default()
        };
        let m = subdivide_mesh(&mesh, 2).unwrap();
        assert_eq!(m.materials, mesh.materials);
        assert_eq!(m.face_materials.len(), m.indices.len());
        for (k, &f) in m.face_materials.iter().enumerate() {
            assert_eq!(f, mesh.face_materials[k / 16]);
        }
        let mut v = m.clone();
        v.validate().unwrap();
        assert_eq!(v, m);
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
