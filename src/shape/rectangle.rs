//! Ray–rectangle intersection: Mitsuba's `rectangle`, [-1,1]² in the plane z = 0 facing +z,
//! under an affine map, i.e. a parallelogram p₀ + a·eₓ + b·e_y with |a|, |b| ≤ 1.

use super::{AreaSample, Geometry};
use crate::math::{gamma, Aabb, Ray, Transform, Vec2, Vec3A};

/// A parallelogram centred on `center` with half-edge vectors `ex`, `ey`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rectangle {
    /// Centre (the image of the origin).
    pub center: Vec3A,
    /// Half edge along local x (the image of (1, 0, 0)).
    pub ex: Vec3A,
    /// Half edge along local y.
    pub ey: Vec3A,
    /// Unit normal (the image of +z under the normal transform).
    pub n: Vec3A,
    /// The columns of the matrix M whose rows are the dual vectors dx, dy (a = dx·(p − centre),
    /// b = dy·(p − centre) for p in the plane) and the normal: M·v = (dx·v, dy·v, n·v).
    m: [Vec3A; 3],
    /// 1 / area.
    inv_area: f32,
}

impl Rectangle {
    /// The image of [-1,1]² × {0} under `t`; `None` when it is degenerate (zero area).
    pub fn new(t: &Transform) -> Option<Self> {
        Self::from_edges(
            t.point(Vec3A::ZERO),
            t.vector(Vec3A::X),
            t.vector(Vec3A::Y),
            t.normal(Vec3A::Z),
        )
    }

    /// From a centre, half edges and a (not necessarily unit) normal whose side is the front.
    pub fn from_edges(center: Vec3A, ex: Vec3A, ey: Vec3A, normal: Vec3A) -> Option<Self> {
        let c = ex.cross(ey);
        let l2 = c.length_squared();
        if l2.is_nan() || l2 <= 0.0 || !center.is_finite() {
            return None;
        }
        let n = c.normalize();
        let n = if n.dot(normal) < 0.0 { -n } else { n };
        let dx = ey.cross(n) / ex.dot(ey.cross(n));
        let dy = n.cross(ex) / ey.dot(n.cross(ex));
        let m = [
            Vec3A::new(dx.x, dy.x, n.x),
            Vec3A::new(dx.y, dy.y, n.y),
            Vec3A::new(dx.z, dy.z, n.z),
        ];
        Some(Self {
            center,
            ex,
            ey,
            n,
            m,
            inv_area: 1.0 / (4.0 * l2.sqrt()),
        })
    }

    /// The centre and the columns of M (see the field), for SIMD tests that lay many
    /// rectangles out lane by lane and must compute exactly what [`Rectangle::intersect`] does.
    pub(crate) fn frame(&self) -> (Vec3A, [Vec3A; 3]) {
        (self.center, self.m)
    }

    /// M·v = (dx·v, dy·v, n·v): three lanes at once, as a sum of the columns.
    #[inline(always)]
    fn local(&self, v: Vec3A) -> Vec3A {
        self.m[0] * v.x + self.m[1] * v.y + self.m[2] * v.z
    }

    /// Plane hit, then the local coordinates (a, b) of the hit point; inside when both lie in
    /// [-1, 1]. The returned uv are (a, b). In the rectangle's affine frame, o' = M·(o − c)
    /// and d' = M·d: t = −o'_z / d'_z and (a, b) = o'_xy + t·d'_xy (two matrix–vector products
    /// instead of four dot products).
    ///
    /// A ray parallel to the plane (⟨d, n⟩ = 0) gets t = ±∞ or NaN, which the range test
    /// rejects, so it needs no branch of its own.
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        let o = self.local(ray.o - self.center);
        let d = self.local(ray.d);
        let t = -o.z / d.z;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let ab = o + t * d;
        (ab.x.abs() <= 1.0 && ab.y.abs() <= 1.0).then_some((t, Vec2::new(ab.x, ab.y)))
    }

    /// The point centre + a·eₓ + b·e_y (exactly on the plane up to rounding), its error
    /// bound, the normal, and uv = ((a+1)/2, (b+1)/2).
    pub fn geometry(&self, ab: Vec2) -> Geometry {
        let (pa, pb) = (ab.x * self.ex, ab.y * self.ey);
        let p = self.center + pa + pb;
        let p_err = gamma(6) * (self.center.abs() + pa.abs() + pb.abs());
        Geometry {
            p,
            p_err,
            n: self.n,
            ns: self.n,
            uv: (ab + Vec2::ONE) * 0.5,
        }
    }

    /// Bounding box of the four corners.
    pub fn bounds(&self) -> Aabb {
        let mut b = Aabb::EMPTY;
        for (sa, sb) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            b = b.grow(self.center + sa * self.ex + sb * self.ey);
        }
        b
    }

    /// 4·|eₓ × e_y|.
    pub fn area(&self) -> f32 {
        4.0 * self.ex.cross(self.ey).length()
    }

    /// Uniform point by area.
    pub fn sample_area(&self, u: Vec2) -> AreaSample {
        let p = self.center + (2.0 * u.x - 1.0) * self.ex + (2.0 * u.y - 1.0) * self.ey;
        AreaSample {
            p,
            n: self.n,
            pdf_area: self.inv_area,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Affine3A;
    use glam::Vec3;

    #[test]
    fn transformed_rectangle_hits_inside_only() {
        let t = Transform::new(
            Affine3A::from_translation(Vec3::new(0.0, 0.99, 0.0))
                * Affine3A::from_rotation_x(90f32.to_radians())
                * Affine3A::from_scale(Vec3::new(0.25, 0.2, 1.0)),
        )
        .unwrap();
        let r = Rectangle::new(&t).unwrap();
        assert!(
            (r.n - Vec3A::new(0.0, -1.0, 0.0)).length() < 1e-6,
            "rotated +z faces down"
        );
        assert!((r.area() - 0.5 * 0.4).abs() < 1e-6);
        let up = Ray::new(Vec3A::new(0.2, 0.0, 0.1), Vec3A::Y);
        let (t_hit, ab) = r.intersect(&up, f32::INFINITY).unwrap();
        assert!((t_hit - 0.99).abs() < 1e-6);
        let g = r.geometry(ab);
        assert!((g.p - Vec3A::new(0.2, 0.99, 0.1)).length() < 1e-5);
        assert!(r
            .intersect(&Ray::new(Vec3A::new(0.3, 0.0, 0.0), Vec3A::Y), f32::INFINITY)
            .is_none());
        assert!(
            r.intersect(&Ray::new(Vec3A::ZERO, Vec3A::X), f32::INFINITY).is_none(),
            "parallel"
        );
        assert!(Rectangle::new(&Transform::IDENTITY).is_some());
    }
}
