//! A surface hit with everything shading needs.

use crate::math::{offset_ray_origin, Frame, Ray, Vec3A};
use crate::shape::Geometry;

/// The second phase of intersection: the hit point, its frame, material and light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interaction {
    /// Geometry of the hit.
    pub geo: Geometry,
    /// Unit direction back towards the ray origin (world space).
    pub wo: Vec3A,
    /// Local shading frame around the shading normal `geo.ns`.
    pub frame: Frame,
    /// Primitive index.
    pub prim: u32,
    /// Material index.
    pub material: u32,
    /// Light index when the primitive emits.
    pub light: Option<u32>,
}

impl Interaction {
    /// Builds the frame around the shape's normal.
    pub fn new(geo: Geometry, wo: Vec3A, prim: u32, material: u32, light: Option<u32>) -> Self {
        Self {
            geo,
            wo,
            frame: Frame::from_normal(geo.ns),
            prim,
            material,
            light,
        }
    }

    /// True when the ray arrived at the back of the surface (e.g. from inside a sphere).
    pub fn back_face(&self) -> bool {
        self.wo.dot(self.geo.n) < 0.0
    }

    /// A ray leaving the surface in direction `w`, its origin offset by the error bound.
    #[inline]
    pub fn spawn_ray(&self, w: Vec3A) -> Ray {
        Ray::new(offset_ray_origin(self.geo.p, self.geo.p_err, self.geo.n, w), w)
    }

    /// The shadow ray for a light sample: towards the sampled point, or unbounded towards a
    /// light at infinity.
    #[inline]
    pub fn shadow_ray(&self, ls: &crate::light::LightSample) -> (Ray, f32) {
        if ls.dist.is_finite() {
            self.spawn_ray_to(self.geo.p + ls.wi * ls.dist)
        } else {
            (self.spawn_ray(ls.wi), f32::INFINITY)
        }
    }

    /// A ray towards point `target` and the t at which it reaches it shortened by a relative
    /// 10⁻⁴ (pbrt's ShadowEpsilon), so the target's own surface does not occlude it.
    #[inline]
    pub fn spawn_ray_to(&self, target: Vec3A) -> (Ray, f32) {
        let d = target - self.geo.p;
        let o = offset_ray_origin(self.geo.p, self.geo.p_err, self.geo.n, d);
        let d = target - o;
        let dist = d.length();
        (Ray::new(o, d / dist), dist * (1.0 - 1e-4))
    }
}
