//! Cutting the scene's surfaces into patches (the finite elements of radiosity).
//!
//! Every primitive is covered by a regular lattice whose edges are at most `patch_size`:
//! rectangles (and so cubes), spheres, disks and cylinders by a grid over their (u, v)
//! parameterisation,
//! triangles and each triangle of a mesh by the n²-triangle subdivision of its barycentric
//! lattice, infinite planes by a grid over the region around the scene and the camera,
//! implicit surfaces by marching tetrahedra over a grid of cells of edge `patch_size`
//! ([`crate::shape::implicit::polygonize`]). The lattice is also how a hit point finds its
//! patch again ([`Layout::locate`]): from the shape's own surface coordinates with no search,
//! except on implicit surfaces, whose nearest triangle is looked up in a grid of their centres.
//!
//! A patch is two-sided (lancer's diffuse BSDFs reflect on both sides): it keeps a
//! reflectance and, for emitters, an emitted radiosity per side, +n being the side the
//! shape's geometric normal points to.

use crate::light::Light;
use crate::math::{Frame, Vec2, Vec3A, PI};
use crate::scene::Scene;
use crate::shape::{Shape, Sphere};
use crate::spectrum::Wavelengths;

/// "Not a vertex": the fourth corner of a triangular patch.
pub const NO_VERTEX: u32 = u32::MAX;

/// One patch: a planar triangle or quadrilateral (sphere quads are nearly planar).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    /// Corners (lattice vertices), counter-clockwise around `normal`; `v[3]` is
    /// [`NO_VERTEX`] for triangles.
    pub v: [u32; 4],
    /// Centroid.
    pub centre: Vec3A,
    /// Unit normal: the front (+n) side.
    pub normal: Vec3A,
    /// Area.
    pub area: f32,
    /// Diffuse reflectance (linear RGB) at the centre, both sides.
    pub rho: Vec3A,
    /// Emitted radiosity (π·Le, W/m²) of the front and back sides.
    pub emit: [Vec3A; 2],
    /// The primitive it covers.
    pub prim: u32,
}

impl Element {
    /// Number of corners (3 or 4).
    #[inline]
    pub fn corners(&self) -> usize {
        if self.v[3] == NO_VERTEX {
            3
        } else {
            4
        }
    }
}

/// How one primitive's patches are laid out, to find a hit's patch and its corner weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Layout {
    /// Not cut into patches (never happens for scenes that load).
    None,
    /// A `nu × nv` grid over the shape's surface coordinates.
    Grid {
        /// First element (row-major, u fastest).
        first: u32,
        /// First vertex ((nu + 1) × (nv + 1), row-major).
        vfirst: u32,
        /// Cells along u.
        nu: u32,
        /// Cells along v.
        nv: u32,
        /// Where (u, v) comes from.
        param: GridParam,
    },
    /// Each triangle `t` (0 for a lone triangle, the mesh triangle otherwise) cut into `n²`
    /// triangles over its barycentric lattice.
    Tris {
        /// First element of triangle 0.
        first: u32,
        /// First vertex of triangle 0.
        vfirst: u32,
        /// Subdivisions per edge.
        n: u32,
    },
    /// The triangles of a polygonised implicit surface, found by the point.
    Soup {
        /// First element.
        first: u32,
        /// Its lookup grid in [`Patches::soups`].
        grid: u32,
    },
}

/// A grid of triangle centres, to find the patch nearest a point of an implicit surface.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SoupGrid {
    origin: Vec3A,
    inv_cell: f32,
    /// (cell key, element), sorted.
    cells: Vec<(u64, u32)>,
}

impl SoupGrid {
    fn key(&self, c: [i64; 3]) -> u64 {
        let k = |v: i64| (v.clamp(-(1 << 20), (1 << 20) - 1) + (1 << 20)) as u64;
        k(c[0]) | k(c[1]) << 21 | k(c[2]) << 42
    }

    fn cell(&self, p: Vec3A) -> [i64; 3] {
        let c = ((p - self.origin) * self.inv_cell)
            .floor()
            .clamp(Vec3A::splat(-1e9), Vec3A::splat(1e9));
        [c.x as i64, c.y as i64, c.z as i64]
    }

    fn new(elements: &[Element], first: u32, cell: f32) -> Self {
        let origin = elements
            .iter()
            .fold(Vec3A::splat(f32::INFINITY), |m, e| m.min(e.centre));
        let mut g = SoupGrid {
            origin,
            inv_cell: 1.0 / cell,
            cells: Vec::with_capacity(elements.len()),
        };
        for (i, e) in elements.iter().enumerate() {
            let key = g.key(g.cell(e.centre));
            g.cells.push((key, first + i as u32));
        }
        g.cells.sort_unstable();
        g
    }

    /// The patch nearest `p` among those whose centres lie in its cell and the 26 around it,
    /// with the barycentric weights of `p` projected onto it (clamped to the triangle).
    fn nearest(&self, p: Vec3A, patches: &Patches) -> Option<Location> {
        if self.cells.is_empty() || !p.is_finite() {
            return None;
        }
        let c = self.cell(p);
        let mut best: Option<(f32, Location)> = None;
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let key = self.key([
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ]);
                    let lo = self.cells.partition_point(|x| x.0 < key);
                    for &(k, e) in &self.cells[lo..] {
                        if k != key {
                            break;
                        }
                        let el = &patches.elements[e as usize];
                        let v = [el.v[0], el.v[1], el.v[2]].map(|i| patches.positions[i as usize]);
                        let w = clamped_barycentrics(p, v);
                        let q = w[0] * v[0] + w[1] * v[1] + w[2] * v[2];
                        let d = (p - q).length_squared();
                        if best.as_ref().is_none_or(|b| d < b.0) {
                            best = Some((
                                d,
                                Location {
                                    element: e,
                                    w: [w[0], w[1], w[2], 0.0],
                                },
                            ));
                        }
                    }
                }
            }
        }
        best.map(|b| b.1)
    }
}

/// Barycentric coordinates of `p` projected onto triangle `v`, clamped to ≥ 0 and summing to
/// one.
fn clamped_barycentrics(p: Vec3A, v: [Vec3A; 3]) -> [f32; 3] {
    let (e1, e2, d) = (v[1] - v[0], v[2] - v[0], p - v[0]);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (d1, d2) = (d.dot(e1), d.dot(e2));
    let det = d11 * d22 - d12 * d12;
    if det.is_nan() || det == 0.0 {
        return [1.0 / 3.0; 3];
    }
    let b1 = ((d22 * d1 - d12 * d2) / det).max(0.0);
    let b2 = ((d11 * d2 - d12 * d1) / det).max(0.0);
    let b0 = (1.0 - b1 - b2).max(0.0);
    let s = b0 + b1 + b2;
    [b0 / s, b1 / s, b2 / s]
}

/// The surface coordinates a grid is laid over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GridParam {
    /// The shape's own `uv` (rectangles, spheres).
    Uv,
    /// Coordinates in a plane's frame: u = (p − origin)·ax, v = (p − origin)·ay, both in \[0, 1\].
    Plane {
        /// The grid's corner (u = v = 0).
        origin: Vec3A,
        /// Dual axis along u (1/length²-scaled).
        ax: Vec3A,
        /// Dual axis along v.
        ay: Vec3A,
    },
}

/// Where a point lies on the patches: the element and its corners' weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Location {
    /// The element.
    pub element: u32,
    /// Weights of its corners (the fourth zero for triangles), summing to one.
    pub w: [f32; 4],
}

/// Elements per triangle side count `n`: n².
fn tri_elements(n: u32) -> u64 {
    n as u64 * n as u64
}

/// Vertices of a barycentric lattice of `n` cells per edge.
fn tri_vertices(n: u32) -> u64 {
    (n as u64 + 1) * (n as u64 + 2) / 2
}

/// Index of lattice vertex (i, j) (i + j ≤ n) in its triangle's lattice.
#[inline]
fn lattice(n: u32, i: u32, j: u32) -> u32 {
    // Rows j' < j hold n + 1 − j' vertices each.
    j * (n + 1) - j * (j.saturating_sub(1)) / 2 + i
}

impl Layout {
    /// The element under a hit: its surface coordinates `uv` (rectangles, spheres), the
    /// barycentrics `bary` of its triangle `sub` (triangles, meshes), or its point `p`
    /// (planes).
    #[inline]
    pub fn locate(&self, uv: Vec2, bary: Vec2, sub: u32, p: Vec3A) -> Option<Location> {
        match *self {
            Layout::None | Layout::Soup { .. } => None,
            Layout::Grid {
                first, nu, nv, param, ..
            } => {
                let uv = match param {
                    GridParam::Uv => uv,
                    GridParam::Plane { origin, ax, ay } => Vec2::new((p - origin).dot(ax), (p - origin).dot(ay)),
                };
                let x = (uv.x.clamp(0.0, 1.0) * nu as f32).min(nu as f32);
                let y = (uv.y.clamp(0.0, 1.0) * nv as f32).min(nv as f32);
                let (i, j) = ((x as u32).min(nu - 1), (y as u32).min(nv - 1));
                let (fx, fy) = ((x - i as f32).clamp(0.0, 1.0), (y - j as f32).clamp(0.0, 1.0));
                Some(Location {
                    element: first + j * nu + i,
                    w: [(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), fx * fy, (1.0 - fx) * fy],
                })
            }
            Layout::Tris { first, n, .. } => {
                let base = first + sub * n * n;
                let (x, y) = (bary.x.max(0.0) * n as f32, bary.y.max(0.0) * n as f32);
                let j = (y as u32).min(n - 1);
                let i = (x as u32).min(n - 1 - j);
                let (fx, fy) = ((x - i as f32).clamp(0.0, 1.0), (y - j as f32).clamp(0.0, 1.0));
                let ups = n * (n + 1) / 2;
                if fx + fy <= 1.0 || i + j + 2 > n {
                    let s = (fx + fy).max(1.0);
                    let (fx, fy) = (fx / s, fy / s);
                    Some(Location {
                        element: base + up_index(n, i, j),
                        w: [1.0 - fx - fy, fx, fy, 0.0],
                    })
                } else {
                    Some(Location {
                        element: base + ups + down_index(n, i, j),
                        w: [1.0 - fy, fx + fy - 1.0, 1.0 - fx, 0.0],
                    })
                }
            }
        }
    }
}

/// Index of the upward cell (i, j) (i + j ≤ n − 1): rows j' < j hold n − j' of them.
#[inline]
fn up_index(n: u32, i: u32, j: u32) -> u32 {
    j * n - j * (j.saturating_sub(1)) / 2 + i
}

/// Index of the downward cell (i, j) (i + j ≤ n − 2): rows j' < j hold n − 1 − j' of them.
#[inline]
fn down_index(n: u32, i: u32, j: u32) -> u32 {
    j * (n - 1) - j * (j.saturating_sub(1)) / 2 + i
}

/// The patches of a scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Patches {
    /// Lattice vertices.
    pub positions: Vec<Vec3A>,
    /// The normal of the surface each vertex was made for (to weld only across smooth joins).
    pub vertex_normals: Vec<Vec3A>,
    /// The patches.
    pub elements: Vec<Element>,
    /// Per primitive, how its patches are laid out.
    pub layouts: Vec<Layout>,
    /// Remarks for `lancer info` (planes clipped, and so on).
    pub notes: Vec<String>,
    /// Lookup grids of the polygonised implicit surfaces.
    pub soups: Vec<SoupGrid>,
}

/// What one primitive will be cut into, counted before anything is allocated.
#[derive(Clone, Debug)]
enum Plan {
    Grid { nu: u32, nv: u32, param: GridParam },
    Tris { n: u32, count: u32 },
    Soup { tris: Vec<[Vec3A; 3]>, cell: f32 },
}

/// Cells of at most `size` along a length `len`, at least `min`, saturating.
fn cells(len: f32, size: f32, min: u32) -> u32 {
    let c = (len / size).ceil();
    if c.is_nan() {
        min
    } else {
        (c.min(1.0e9) as u32).max(min)
    }
}

impl Patches {
    /// Cuts every primitive of `scene` into patches of edge at most `patch_size`; an error
    /// when there would be more than `max_patches` (checked before allocating), which says
    /// `raise` (how to raise the limit, such as "raise `max_patches` in `[integrator]`").
    pub fn build(scene: &Scene, patch_size: f32, max_patches: u64, raise: &str) -> Result<Self, String> {
        let bounds = scene.bounds();
        // Infinite planes are cut over the region around the other shapes and the camera,
        // grown by half its diagonal on every side; beyond it, a hit reads the nearest edge
        // patch (far from everything, where the light varies slowly).
        let camera = scene.camera.generate_ray(Vec2::splat(0.5), Vec2::splat(0.5)).o;
        let around = bounds.grow(camera);
        let margin = Vec3A::splat(0.5 * around.extent().length());
        let around = crate::math::Aabb::from_points(around.min - margin, around.max + margin);
        let mut notes = Vec::new();
        let mut plans = Vec::with_capacity(scene.shapes.len());
        for shape in &scene.shapes {
            plans.push(match shape {
                Shape::Rectangle(r) => Plan::Grid {
                    nu: cells(2.0 * r.ex.length(), patch_size, 1),
                    nv: cells(2.0 * r.ey.length(), patch_size, 1),
                    param: GridParam::Uv,
                },
                Shape::Sphere(s) => Plan::Grid {
                    nu: cells(2.0 * PI * s.radius, patch_size, 8),
                    nv: cells(PI * s.radius, patch_size, 4),
                    param: GridParam::Uv,
                },
                // Rings × sectors, and sectors × rows: the grid over (φ/φ_max, v).
                Shape::Disk(d) => Plan::Grid {
                    nu: cells(d.phi_max * d.outer_radius(), patch_size, 8),
                    nv: cells((1.0 - d.inner) * d.outer_radius(), patch_size, 1),
                    param: GridParam::Uv,
                },
                Shape::Cylinder(c) => Plan::Grid {
                    nu: cells(c.phi_max * c.radius, patch_size, 8),
                    nv: cells(c.height, patch_size, 1),
                    param: GridParam::Uv,
                },
                Shape::Triangle(t) => Plan::Tris {
                    n: cells(longest_edge(t.p), patch_size, 1),
                    count: 1,
                },
                Shape::Mesh(m) => {
                    let longest = (0..m.data.mesh.indices.len() as u32)
                        .map(|i| longest_edge(world_triangle(m, i)))
                        .fold(0.0f32, f32::max);
                    Plan::Tris {
                        n: cells(longest, patch_size, 1),
                        count: m.data.mesh.indices.len() as u32,
                    }
                }
                Shape::Plane(pl) => {
                    if bounds.is_empty() {
                        return Err(
                            "radiosity needs bounded shapes: an infinite plane is clipped to the bounds of the others, and there are none"
                                .to_string(),
                        );
                    }
                    let f = Frame::from_normal(pl.normal);
                    let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
                    for k in 0..8 {
                        let c = Vec3A::new(
                            if k & 1 == 0 { around.min.x } else { around.max.x },
                            if k & 2 == 0 { around.min.y } else { around.max.y },
                            if k & 4 == 0 { around.min.z } else { around.max.z },
                        ) - pl.point;
                        let q = Vec2::new(c.dot(f.s), c.dot(f.t));
                        lo = lo.min(q);
                        hi = hi.max(q);
                    }
                    let size = (hi - lo).max(Vec2::splat(1e-6));
                    notes.push(format!(
                        "an infinite plane is cut into patches over {} × {} around the scene and the camera; beyond, it takes the values of its edge",
                        size.x, size.y
                    ));
                    let origin = pl.point + lo.x * f.s + lo.y * f.t;
                    Plan::Grid {
                        nu: cells(size.x, patch_size, 1),
                        nv: cells(size.y, patch_size, 1),
                        param: GridParam::Plane {
                            origin,
                            ax: f.s / size.x,
                            ay: f.t / size.y,
                        },
                    }
                }
                Shape::Masked(m) => {
                    return Err(format!(
                        "radiosity does not support opacity masks (a masked {}): remove its `opacity`, or render the scene with another integrator",
                        m.shape.kind()
                    ))
                }
                Shape::Implicit(imp) => {
                    use crate::shape::implicit::polygonize;
                    // Cells of about `patch_size` in world units, at most 192 per axis.
                    let scale = imp.to_world.as_ref().map_or(1.0, |t| {
                        let l = t.linear();
                        (l.x_axis.length() + l.y_axis.length() + l.z_axis.length()) / 3.0
                    });
                    let extent = imp.surface.grid.surface_bounds().extent();
                    let res = polygonize::resolution(extent, patch_size / scale, 192);
                    let cells = res.iter().map(|&r| r as u64).product::<u64>();
                    if cells * 12 > max_patches.saturating_mul(64) {
                        return Err(format!("polygonising an implicit surface over {res:?} cells could exceed the limit of {max_patches} patches; {raise} or make `patch_size` larger (it is {patch_size})"));
                    }
                    let mut tris = polygonize::polygonize(&imp.surface, res);
                    if let Some(t) = &imp.to_world {
                        for tri in &mut tris {
                            *tri = tri.map(|p| t.point(p));
                        }
                    }
                    notes.push(format!(
                        "implicit surfaces are polygonised by marching tetrahedra ({} × {} × {} cells)",
                        res[0], res[1], res[2]
                    ));
                    // The lookup grid's cells: the polygonisation's own, in world units.
                    let step = (extent / Vec3A::new(res[0] as f32, res[1] as f32, res[2] as f32)).max_element();
                    Plan::Soup {
                        tris,
                        cell: (step * scale).max(patch_size),
                    }
                }
            });
        }
        // Count before allocating.
        let (mut ne, mut nv) = (0u64, 0u64);
        for p in &plans {
            match p {
                Plan::Soup { tris, .. } => {
                    ne += tris.len() as u64;
                    nv += 3 * tris.len() as u64;
                }
                &Plan::Grid { nu, nv: v, .. } => {
                    ne += nu as u64 * v as u64;
                    nv += (nu as u64 + 1) * (v as u64 + 1);
                }
                &Plan::Tris { n, count } => {
                    ne += tri_elements(n) * count as u64;
                    nv += tri_vertices(n) * count as u64;
                }
            }
        }
        if ne > max_patches || nv > u32::MAX as u64 / 2 {
            return Err(format!(
                "the scene would be cut into {ne} patches, more than the limit of {max_patches}; {raise} or make `patch_size` larger (it is {patch_size})"
            ));
        }
        let mut out = Patches {
            positions: Vec::with_capacity(nv as usize),
            vertex_normals: Vec::with_capacity(nv as usize),
            elements: Vec::with_capacity(ne as usize),
            layouts: Vec::with_capacity(plans.len()),
            notes,
            soups: Vec::new(),
        };
        for (prim, (shape, plan)) in scene.shapes.iter().zip(plans).enumerate() {
            let layout = match plan {
                Plan::Soup { tris, cell } => out.add_soup(scene, prim as u32, &tris, cell),
                plan => out.add(scene, prim as u32, shape, plan),
            };
            out.layouts.push(layout);
        }
        out.notes.sort();
        out.notes.dedup();
        Ok(out)
    }

    fn add(&mut self, scene: &Scene, prim: u32, shape: &Shape, plan: Plan) -> Layout {
        let (first, vfirst) = (self.elements.len() as u32, self.positions.len() as u32);
        match plan {
            Plan::Grid { nu, nv, param } => {
                let point = |u: f32, v: f32| -> (Vec3A, Vec3A) {
                    match (shape, param) {
                        (Shape::Rectangle(r), _) => (r.center + (2.0 * u - 1.0) * r.ex + (2.0 * v - 1.0) * r.ey, r.n),
                        (Shape::Sphere(s), _) => sphere_point(s, u, v),
                        (Shape::Disk(d), _) => d.point(u, v),
                        (Shape::Cylinder(c), _) => c.point(u, v),
                        (Shape::Plane(pl), GridParam::Plane { origin, ax, ay }) => {
                            let (ex, ey) = (ax / ax.length_squared(), ay / ay.length_squared());
                            (origin + u * ex + v * ey, pl.normal)
                        }
                        _ => (Vec3A::ZERO, Vec3A::Z),
                    }
                };
                for j in 0..=nv {
                    for i in 0..=nu {
                        let (p, n) = point(i as f32 / nu as f32, j as f32 / nv as f32);
                        self.positions.push(p);
                        self.vertex_normals.push(n);
                    }
                }
                let vid = |i: u32, j: u32| vfirst + j * (nu + 1) + i;
                for j in 0..nv {
                    for i in 0..nu {
                        let v = [vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)];
                        let uv = Vec2::new((i as f32 + 0.5) / nu as f32, (j as f32 + 0.5) / nv as f32);
                        let (pc, nc) = point(uv.x, uv.y);
                        let mut e = self.quad(v, nc, prim);
                        // Corners stay in lattice order (the lookup's weights follow it); the
                        // front is the outward side whatever the lattice's winding.
                        if matches!(shape, Shape::Sphere(_)) {
                            if e.normal.dot(nc) < 0.0 {
                                e.normal = -e.normal;
                            }
                        } else {
                            e.normal = nc;
                        }
                        // Textures are looked up with the shape's own uv (a plane's: in its frame).
                        let tex_uv = match shape {
                            Shape::Plane(pl) => {
                                let f = Frame::from_normal(pl.normal);
                                Vec2::new((pc - pl.point).dot(f.s), (pc - pl.point).dot(f.t))
                            }
                            _ => uv,
                        };
                        self.finish(scene, &mut e, tex_uv, 0);
                        self.elements.push(e);
                    }
                }
                Layout::Grid {
                    first,
                    vfirst,
                    nu,
                    nv,
                    param,
                }
            }
            Plan::Tris { n, count } => {
                for t in 0..count {
                    let (p, normal) = match shape {
                        Shape::Triangle(tr) => (tr.p, tr.normal()),
                        Shape::Mesh(m) => {
                            // The normal the renderer's hits report (turned towards the vertex
                            // normals, through the normal transform), so both agree on the front.
                            let hit = crate::shape::ShapeHit {
                                t: 0.0,
                                uv: Vec2::splat(1.0 / 3.0),
                                sub: t,
                            };
                            (world_triangle(m, t), m.geometry(&hit).n)
                        }
                        _ => ([Vec3A::ZERO; 3], Vec3A::Z),
                    };
                    let tv = self.positions.len() as u32;
                    for j in 0..=n {
                        for i in 0..=(n - j) {
                            let (b1, b2) = (i as f32 / n as f32, j as f32 / n as f32);
                            self.positions.push((1.0 - b1 - b2) * p[0] + b1 * p[1] + b2 * p[2]);
                            self.vertex_normals.push(normal);
                        }
                    }
                    let l = |i: u32, j: u32| tv + lattice(n, i, j);
                    let third = 1.0 / 3.0;
                    for j in 0..n {
                        for i in 0..(n - j) {
                            let v = [l(i, j), l(i + 1, j), l(i, j + 1), NO_VERTEX];
                            let b = Vec2::new((i as f32 + third) / n as f32, (j as f32 + third) / n as f32);
                            let mut e = self.tri(v, normal, prim);
                            self.finish(scene, &mut e, b, t);
                            self.elements.push(e);
                        }
                    }
                    for j in 0..n {
                        for i in 0..(n - j).saturating_sub(1) {
                            let v = [l(i + 1, j), l(i + 1, j + 1), l(i, j + 1), NO_VERTEX];
                            let b = Vec2::new((i as f32 + 2.0 * third) / n as f32, (j as f32 + 2.0 * third) / n as f32);
                            let mut e = self.tri(v, normal, prim);
                            self.finish(scene, &mut e, b, t);
                            self.elements.push(e);
                        }
                    }
                }
                Layout::Tris { first, vfirst, n }
            }
            Plan::Soup { .. } => Layout::None,
        }
    }

    fn add_soup(&mut self, scene: &Scene, prim: u32, tris: &[[Vec3A; 3]], cell: f32) -> Layout {
        let first = self.elements.len() as u32;
        for t in tris {
            let v0 = self.positions.len() as u32;
            let normal = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
            for p in t {
                self.positions.push(*p);
                self.vertex_normals.push(normal);
            }
            let mut e = self.tri([v0, v0 + 1, v0 + 2, NO_VERTEX], normal, prim);
            self.finish(scene, &mut e, Vec2::splat(0.5), 0);
            self.elements.push(e);
        }
        let grid = SoupGrid::new(&self.elements[first as usize..], first, cell.max(1e-6));
        self.soups.push(grid);
        Layout::Soup {
            first,
            grid: self.soups.len() as u32 - 1,
        }
    }

    fn quad(&self, v: [u32; 4], n: Vec3A, prim: u32) -> Element {
        let p = v.map(|k| self.positions[k as usize]);
        let c = (p[2] - p[0]).cross(p[3] - p[1]);
        let area = 0.5 * c.length();
        Element {
            v,
            centre: 0.25 * (p[0] + p[1] + p[2] + p[3]),
            normal: c.try_normalize().unwrap_or(n),
            area,
            rho: Vec3A::ZERO,
            emit: [Vec3A::ZERO; 2],
            prim,
        }
    }

    fn tri(&self, v: [u32; 4], n: Vec3A, prim: u32) -> Element {
        let p = [v[0], v[1], v[2]].map(|k| self.positions[k as usize]);
        let c = (p[1] - p[0]).cross(p[2] - p[0]);
        Element {
            v,
            centre: (p[0] + p[1] + p[2]) / 3.0,
            normal: n,
            area: 0.5 * c.length(),
            rho: Vec3A::ZERO,
            emit: [Vec3A::ZERO; 2],
            prim,
        }
    }

    /// Sets the reflectance (at surface coordinates `uv` of triangle `sub`) and emission.
    fn finish(&self, scene: &Scene, e: &mut Element, uv: Vec2, sub: u32) {
        let info = &scene.prims[e.prim as usize];
        let m = match &info.face_materials {
            Some(f) => f[sub as usize],
            None => info.material,
        };
        let tex_uv = match &scene.shapes[e.prim as usize] {
            Shape::Mesh(mesh) => mesh_uv(mesh, sub, uv),
            _ => uv,
        };
        let rho = scene.materials[m as usize]
            .bsdf(tex_uv, &mut Wavelengths::Rgb)
            .diffuse_albedo();
        e.rho = rgb(rho).clamp(Vec3A::ZERO, Vec3A::splat(0.999));
        if let Some(Light::Area(a)) = info.light.map(|l| &scene.lights[l as usize]) {
            let b = PI * rgb(a.emission);
            e.emit = [b, if a.two_sided { b } else { Vec3A::ZERO }];
        }
    }

    /// The patch under a hit of primitive `prim`.
    #[inline]
    pub fn locate(&self, prim: u32, uv: Vec2, bary: Vec2, sub: u32, p: Vec3A) -> Option<Location> {
        match self.layouts.get(prim as usize)? {
            Layout::Soup { grid, .. } => self.soups.get(*grid as usize)?.nearest(p, self),
            layout => layout.locate(uv, bary, sub, p),
        }
    }

    /// Total area of the patches.
    pub fn area(&self) -> f64 {
        self.elements.iter().map(|e| e.area as f64).sum()
    }

    /// Power emitted (W, summed over r, g, b and both sides).
    pub fn emitted_power(&self) -> f64 {
        self.elements
            .iter()
            .map(|e| ((e.emit[0] + e.emit[1]).element_sum() * e.area) as f64)
            .sum()
    }
}

/// A spectrum's r, g, b.
#[inline]
pub fn rgb(s: crate::spectrum::Spectrum) -> Vec3A {
    Vec3A::new(s.0.x, s.0.y, s.0.z)
}

fn longest_edge(p: [Vec3A; 3]) -> f32 {
    (p[1] - p[0])
        .length()
        .max((p[2] - p[1]).length())
        .max((p[0] - p[2]).length())
}

fn world_triangle(m: &crate::shape::MeshInstance, i: u32) -> [Vec3A; 3] {
    let t = m.data.triangle(i);
    if m.identity {
        t.p
    } else {
        t.p.map(|p| m.to_world.point(p))
    }
}

/// A mesh's texture coordinates at barycentrics `b` of triangle `t` (the barycentrics when
/// it has none).
fn mesh_uv(m: &crate::shape::MeshInstance, t: u32, b: Vec2) -> Vec2 {
    let mesh = &m.data.mesh;
    if mesh.uvs.is_empty() {
        return b;
    }
    let [i0, i1, i2] = mesh.indices[t as usize];
    let uv = |k: u32| Vec2::from_array(mesh.uvs[k as usize]);
    (1.0 - b.x - b.y) * uv(i0) + b.x * uv(i1) + b.y * uv(i2)
}

/// The point of a sphere at its surface coordinates (φ/2π, θ/π), and its outward normal.
fn sphere_point(s: &Sphere, u: f32, v: f32) -> (Vec3A, Vec3A) {
    let (phi, theta) = (2.0 * PI * u, PI * v);
    let n = Vec3A::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
    (s.center + s.radius * n, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_indices_are_dense() {
        for n in 1..6u32 {
            let mut seen = vec![false; tri_vertices(n) as usize];
            for j in 0..=n {
                for i in 0..=(n - j) {
                    seen[lattice(n, i, j) as usize] = true;
                }
            }
            assert!(seen.iter().all(|&s| s), "n = {n}");
            let ups = n * (n + 1) / 2;
            let mut cells = vec![false; (n * n) as usize];
            for j in 0..n {
                for i in 0..(n - j) {
                    cells[up_index(n, i, j) as usize] = true;
                }
                for i in 0..(n - j).saturating_sub(1) {
                    cells[(ups + down_index(n, i, j)) as usize] = true;
                }
            }
            assert!(cells.iter().all(|&s| s), "n = {n}");
        }
    }

    #[test]
    fn triangle_lookup_weights_reproduce_the_point() {
        let n = 4;
        let layout = Layout::Tris { first: 0, vfirst: 0, n };
        // Lattice coordinates of each element's corners, in element order.
        let mut corners = Vec::new();
        for j in 0..n {
            for i in 0..(n - j) {
                corners.push([(i, j), (i + 1, j), (i, j + 1)]);
            }
        }
        for j in 0..n {
            for i in 0..(n - j).saturating_sub(1) {
                corners.push([(i + 1, j), (i + 1, j + 1), (i, j + 1)]);
            }
        }
        for k in 0..200 {
            let b1 = ((k * 37) % 101) as f32 / 101.0;
            let b2 = (((k * 53) % 97) as f32 / 97.0) * (1.0 - b1);
            let loc = layout.locate(Vec2::ZERO, Vec2::new(b1, b2), 0, Vec3A::ZERO).unwrap();
            let c = corners[loc.element as usize];
            let (mut x, mut y) = (0.0, 0.0);
            for (w, (i, j)) in loc.w.iter().zip(c) {
                assert!(*w >= -1e-5, "{loc:?}");
                x += w * i as f32;
                y += w * j as f32;
            }
            assert!(
                (x - b1 * n as f32).abs() < 1e-4 && (y - b2 * n as f32).abs() < 1e-4,
                "{b1} {b2} {loc:?}"
            );
        }
    }
}
