//! Ray–plane intersection: solve ⟨o + t·d − p₀, n⟩ = 0.

use super::Geometry;
use crate::math::{gamma, Frame, Ray, Vec2, Vec3A};

/// The infinite plane through `point` with unit normal `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point of the plane.
    pub point: Vec3A,
    /// Unit normal.
    pub normal: Vec3A,
}

impl Plane {
    /// t = ⟨p₀ − o, n⟩ / ⟨d, n⟩; a ray parallel to the plane (⟨d, n⟩ = 0) has no hit, and only
    /// 0 < t < t_max counts.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        let denom = ray.d.dot(self.normal);
        if denom == 0.0 {
            return None;
        }
        let t = (self.point - ray.o).dot(self.normal) / denom;
        (t > 0.0 && t < t_max).then_some((t, Vec2::ZERO))
    }

    /// Hit point projected back onto the plane, with its error bound; uv are the point's
    /// coordinates in the plane's tangent frame (unbounded).
    pub fn geometry(&self, ray: &Ray, t: f32) -> Geometry {
        let p = ray.at(t);
        let rel = p - self.point;
        let p = p - rel.dot(self.normal) * self.normal;
        let p_err = gamma(6) * (p.abs() + self.point.abs());
        let f = Frame::from_normal(self.normal);
        let rel = p - self.point;
        Geometry {
            p,
            p_err,
            n: self.normal,
            ns: self.normal,
            uv: Vec2::new(rel.dot(f.s), rel.dot(f.t)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor() -> Plane {
        Plane {
            point: Vec3A::new(0.0, -1.0, 0.0),
            normal: Vec3A::Y,
        }
    }

    #[test]
    fn hit_miss_parallel_behind() {
        let p = floor();
        let r = Ray::new(Vec3A::new(0.3, 1.0, 0.2), Vec3A::new(0.0, -1.0, 0.0));
        let (t, _) = p.intersect(&r, f32::INFINITY).unwrap();
        assert!((t - 2.0).abs() < 1e-6);
        let g = p.geometry(&r, t);
        assert!((g.p - Vec3A::new(0.3, -1.0, 0.2)).length() < 1e-6);
        // From below, the hit is still found (planes are two-sided for intersection).
        let below = Ray::new(Vec3A::new(0.0, -3.0, 0.0), Vec3A::Y);
        assert!((p.intersect(&below, f32::INFINITY).unwrap().0 - 2.0).abs() < 1e-6);
        assert!(
            p.intersect(&Ray::new(Vec3A::ZERO, Vec3A::X), f32::INFINITY).is_none(),
            "parallel"
        );
        assert!(
            p.intersect(&Ray::new(Vec3A::ZERO, Vec3A::Y), f32::INFINITY).is_none(),
            "behind"
        );
        assert!(p.intersect(&r, 1.5).is_none(), "beyond t_max");
    }
}
