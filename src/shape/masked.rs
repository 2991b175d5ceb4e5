//! A shape under an opacity mask ([`Opacity`]): rays pass through it where the mask rejects
//! the hit, for closest-hit and shadow queries alike, and go on to the next surface (the far
//! side of a sphere or cylinder, the next triangle of a mesh: the mesh's traversal filters
//! its triangle hits in the SIMD leaf tests, [`HitFilter`]).
//!
//! Masked shapes are wrapped only when the scene gives an opacity, so opaque shapes keep
//! their inline tests; the wrapper is one more `match` arm, intersected out of line.

use super::opacity::{ray_hash, Opacity};
use super::{Geometry, Shape, ShapeHit};
use crate::accel::HitFilter;
use crate::math::{Ray, Vec2};
use crate::mesh::TriangleMesh;

/// A shape and its opacity.
#[derive(Clone, Debug)]
pub struct Masked {
    /// The shape (never an implicit surface or another masked shape).
    pub shape: Shape,
    /// α over the shape's surface coordinates ([`Geometry::uv`]).
    pub opacity: Opacity,
    /// The shape's index in the scene, mixed into the stochastic test.
    pub salt: u32,
}

/// The triangle filter of a masked mesh: α at the triangle's interpolated uv (its
/// barycentrics when the mesh has no uvs, as [`MeshInstance::geometry`] gives).
///
/// [`MeshInstance::geometry`]: super::MeshInstance::geometry
struct MeshMask<'a> {
    mesh: &'a TriangleMesh,
    opacity: &'a Opacity,
    hash: u64,
}

impl HitFilter for MeshMask<'_> {
    const KEEPS_ALL: bool = false;
    #[inline]
    fn keep(&self, prim: u32, b: Vec2) -> bool {
        let m = self.mesh;
        let uv = if m.uvs.is_empty() {
            b
        } else {
            let [i, j, k] = m.indices[prim as usize];
            let t = |v: u32| Vec2::from_array(m.uvs[v as usize]);
            (1.0 - b.x - b.y) * t(i) + b.x * t(j) + b.y * t(k)
        };
        self.opacity.keeps(uv, self.hash, prim)
    }
}

impl Masked {
    /// The nearest hit that the mask keeps, with 0 < t < t_max.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeHit> {
        let hash = ray_hash(ray, self.salt);
        // Root k of a sphere or cylinder, if there and kept.
        let kept = |(k, t): (usize, Option<f32>)| {
            let hit = ShapeHit {
                t: t?,
                uv: Vec2::ZERO,
                sub: 0,
            };
            self.opacity
                .keeps(self.shape.geometry(ray, &hit).uv, hash, k as u32)
                .then_some(hit)
        };
        match &self.shape {
            Shape::Mesh(m) => {
                let mask = MeshMask {
                    mesh: &m.data.mesh,
                    opacity: &self.opacity,
                    hash,
                };
                m.intersect_kept(ray, t_max, &mask)
            }
            // The far root when the near one is rejected (each decided on its own).
            Shape::Sphere(s) => s.hits(ray, t_max).into_iter().enumerate().find_map(kept),
            Shape::Cylinder(c) => c.hits(ray, t_max).into_iter().enumerate().find_map(kept),
            // Planar shapes have one hit at most.
            shape => {
                let hit = shape.intersect(ray, t_max)?;
                self.opacity.keeps(shape.geometry(ray, &hit).uv, hash, 0).then_some(hit)
            }
        }
    }

    /// True when the mask keeps a hit with 0 < t < t_max.
    pub fn occludes(&self, ray: &Ray, t_max: f32) -> bool {
        match &self.shape {
            Shape::Mesh(m) => {
                let mask = MeshMask {
                    mesh: &m.data.mesh,
                    opacity: &self.opacity,
                    hash: ray_hash(ray, self.salt),
                };
                m.occludes_kept(ray, t_max, &mask)
            }
            _ => self.intersect(ray, t_max).is_some(),
        }
    }

    /// The hit's geometry, as the shape gives it.
    pub fn geometry(&self, ray: &Ray, hit: &ShapeHit) -> Geometry {
        self.shape.geometry(ray, hit)
    }
}
