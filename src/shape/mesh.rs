//! Triangle meshes: one copy of the vertex and index arrays and its own BVH, shared by every
//! instance that uses the same file (two-level BVH: the scene's hierarchy holds instances,
//! each instance traverses its mesh's hierarchy in object space).

use super::{AreaSample, Geometry, ShapeHit, Triangle};
use crate::accel::{leaf, Bvh, HitFilter};
use crate::math::{gamma, Aabb, Ray, Transform, Vec2, Vec3A};
use crate::mesh::TriangleMesh;
use crate::sampling::{square_to_triangle, Distribution1D};
use std::sync::Arc;

/// A loaded mesh with its hierarchy (whose leaves hold copies of the triangles' vertices).
/// (`Debug` leaves out the build time: the scene's content hash is taken from it.)
pub struct MeshData {
    /// Vertices, normals, uvs and triangles, in the file's order.
    pub mesh: TriangleMesh,
    /// Hierarchy over the triangles, its leaves packed into SIMD blocks ([`leaf::pack`]).
    pub bvh: Bvh,
    /// Seconds spent building `bvh`.
    pub build_seconds: f64,
}

impl std::fmt::Debug for MeshData {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshData")
            .field("mesh", &self.mesh)
            .field("bvh", &self.bvh)
            .finish_non_exhaustive()
    }
}

impl MeshData {
    /// Builds the hierarchy over `mesh`; its triangles are gathered into the hierarchy's SIMD
    /// leaf blocks, so the mesh itself keeps its order (hits name triangles by their index in
    /// `mesh.indices`).
    pub fn new(mesh: TriangleMesh) -> Self {
        let start = std::time::Instant::now();
        let n = mesh.indices.len() as u32;
        let mut bvh = Bvh::build_blocked_with(n, |i| tri_of(&mesh, i).bounds(), leaf::LEAF_TRIANGLES);
        leaf::pack(&mut bvh, |i| tri_of(&mesh, i).p);
        Self {
            mesh,
            bvh,
            build_seconds: start.elapsed().as_secs_f64(),
        }
    }

    /// The object-space triangle `i`.
    #[inline]
    pub fn triangle(&self, i: u32) -> Triangle {
        tri_of(&self.mesh, i)
    }

    /// Closest hit in object space.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeHit> {
        leaf::closest(&self.bvh, ray, t_max).map(|h| ShapeHit {
            t: h.t,
            uv: h.uv,
            sub: h.prim,
        })
    }

    /// Any hit in object space.
    #[inline]
    pub fn occludes(&self, ray: &Ray, t_max: f32) -> bool {
        leaf::any(&self.bvh, ray, t_max)
    }

    /// Closest hit in object space among those `f` keeps (opacity masks).
    pub fn intersect_kept<F: HitFilter>(&self, ray: &Ray, t_max: f32, f: &F) -> Option<ShapeHit> {
        leaf::closest_kept(&self.bvh, ray, t_max, f).map(|h| ShapeHit {
            t: h.t,
            uv: h.uv,
            sub: h.prim,
        })
    }

    /// Any hit in object space among those `f` keeps.
    pub fn occludes_kept<F: HitFilter>(&self, ray: &Ray, t_max: f32, f: &F) -> bool {
        leaf::any_kept(&self.bvh, ray, t_max, f)
    }

    /// Bytes of vertex, index and hierarchy data.
    pub fn memory_bytes(&self) -> usize {
        let m = &self.mesh;
        m.positions.len() * 12
            + m.normals.len() * 12
            + m.uvs.len() * 8
            + m.indices.len() * 12
            + m.face_materials.len() * 4
            + self.bvh.memory_bytes()
    }
}

#[inline]
fn tri_of(m: &TriangleMesh, i: u32) -> Triangle {
    let [a, b, c] = m.indices[i as usize];
    let p = |k: u32| Vec3A::from_array(m.positions[k as usize]);
    Triangle { p: [p(a), p(b), p(c)] }
}

/// One placement of a mesh in the scene.
#[derive(Clone, Debug)]
pub struct MeshInstance {
    /// The shared mesh.
    pub data: Arc<MeshData>,
    /// Object → world.
    pub to_world: Transform,
    /// True when `to_world` is the identity (rays need no transforming).
    pub identity: bool,
    /// Interpolate vertex normals for shading.
    pub smooth: bool,
    /// World-space bounds.
    pub bounds: Aabb,
    /// World-space triangle areas as a distribution, for emissive meshes.
    pub area_distribution: Option<Arc<Distribution1D>>,
}

impl MeshInstance {
    /// Places `data` with `to_world`; `emissive` prepares area sampling.
    pub fn new(data: Arc<MeshData>, to_world: Transform, smooth: bool, emissive: bool) -> Self {
        let identity = to_world == Transform::IDENTITY;
        let mut bounds = Aabb::EMPTY;
        for p in &data.mesh.positions {
            bounds = bounds.grow(to_world.point(Vec3A::from_array(*p)));
        }
        let area_distribution = emissive
            .then(|| {
                let areas: Vec<f32> = (0..data.mesh.indices.len() as u32)
                    .map(|i| world_triangle(&data, &to_world, i).area())
                    .collect();
                Distribution1D::new(&areas).map(Arc::new)
            })
            .flatten();
        Self {
            data,
            to_world,
            identity,
            smooth,
            bounds,
            area_distribution,
        }
    }

    #[inline]
    fn object_ray(&self, ray: &Ray) -> Ray {
        if self.identity {
            *ray
        } else {
            // The direction is not renormalised, so t is the same in both spaces.
            Ray::new(
                self.to_world.inv.transform_point3a(ray.o),
                self.to_world.inv.transform_vector3a(ray.d),
            )
        }
    }

    /// Closest hit.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeHit> {
        self.data.intersect(&self.object_ray(ray), t_max)
    }

    /// Any hit.
    #[inline]
    pub fn occludes(&self, ray: &Ray, t_max: f32) -> bool {
        self.data.occludes(&self.object_ray(ray), t_max)
    }

    /// Closest hit among those `f` keeps (opacity masks).
    pub fn intersect_kept<F: HitFilter>(&self, ray: &Ray, t_max: f32, f: &F) -> Option<ShapeHit> {
        self.data.intersect_kept(&self.object_ray(ray), t_max, f)
    }

    /// Any hit among those `f` keeps.
    pub fn occludes_kept<F: HitFilter>(&self, ray: &Ray, t_max: f32, f: &F) -> bool {
        self.data.occludes_kept(&self.object_ray(ray), t_max, f)
    }

    /// Hit point, error bound, normals and uv of triangle `hit.sub`. The geometric normal is
    /// turned to the side of the interpolated vertex normal when the mesh has normals (files
    /// define their outside by their normals more reliably than by their winding).
    pub fn geometry(&self, hit: &ShapeHit) -> Geometry {
        let m = &self.data.mesh;
        let tri = self.data.triangle(hit.sub);
        let local = tri.geometry(hit.uv);
        let (p, p_err) = if self.identity {
            (local.p, local.p_err)
        } else {
            let l = self.to_world.m.matrix3;
            let abs = crate::math::Mat3A::from_cols(l.x_axis.abs(), l.y_axis.abs(), l.z_axis.abs());
            let p = self.to_world.point(local.p);
            let err = abs * local.p_err + gamma(3) * (abs * local.p.abs() + self.to_world.m.translation.abs());
            (p, err)
        };
        let mut n = if self.identity {
            local.n
        } else {
            self.to_world.normal(local.n).normalize_or_zero()
        };
        let [a, b, c] = m.indices[hit.sub as usize];
        let (b1, b2) = (hit.uv.x, hit.uv.y);
        let b0 = 1.0 - b1 - b2;
        let mut ns = n;
        if !m.normals.is_empty() {
            let v = |k: u32| Vec3A::from_array(m.normals[k as usize]);
            let interp = b0 * v(a) + b1 * v(b) + b2 * v(c);
            let interp = if self.identity {
                interp
            } else {
                self.to_world.normal(interp)
            };
            if let Some(interp) = interp.try_normalize() {
                if n.dot(interp) < 0.0 {
                    n = -n;
                }
                if self.smooth {
                    ns = interp;
                }
            }
        }
        let uv = if m.uvs.is_empty() {
            hit.uv
        } else {
            let t = |k: u32| Vec2::from_array(m.uvs[k as usize]);
            b0 * t(a) + b1 * t(b) + b2 * t(c)
        };
        Geometry { p, p_err, n, ns, uv }
    }

    /// Total world-space area.
    pub fn area(&self) -> f32 {
        match &self.area_distribution {
            Some(d) => d.total() as f32,
            None => (0..self.data.mesh.indices.len() as u32)
                .map(|i| world_triangle(&self.data, &self.to_world, i).area())
                .sum(),
        }
    }

    /// A point uniform by area: a triangle chosen in proportion to its area, then a uniform
    /// point in it; `None` unless the instance was prepared as emissive.
    pub fn sample_area(&self, u: Vec2) -> Option<AreaSample> {
        let d = self.area_distribution.as_ref()?;
        let (i, ux) = d.sample(u.x);
        let tri = world_triangle(&self.data, &self.to_world, i as u32);
        let b = square_to_triangle(Vec2::new(ux, u.y));
        let p = b.x * tri.p[0] + b.y * tri.p[1] + (1.0 - b.x - b.y) * tri.p[2];
        let sh = ShapeHit {
            t: 0.0,
            uv: Vec2::ZERO,
            sub: i as u32,
        };
        let n = self.geometry(&sh).n;
        Some(AreaSample {
            p,
            n,
            pdf_area: 1.0 / d.total() as f32,
        })
    }
}

fn world_triangle(data: &MeshData, t: &Transform, i: u32) -> Triangle {
    let tri = data.triangle(i);
    Triangle {
        p: tri.p.map(|p| t.point(p)),
    }
}
