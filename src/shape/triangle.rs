//! Ray–triangle intersection by barycentric coordinates, watertight (Woop, Benthin & Wald
//! 2013, "Watertight Ray/Triangle Intersection").

use super::{AreaSample, Geometry};
use crate::math::{gamma, Aabb, Ray, Vec2, Vec3A};
use crate::sampling::square_to_triangle;

/// A ray prepared for watertight triangle tests: the axis kz along which it runs furthest,
/// the two others (swapped when d\[kz\] < 0 to keep the winding), and the shear
/// (−d\[kx\]/d\[kz\], −d\[ky\]/d\[kz\], 1/d\[kz\]) that maps it onto +z.
#[derive(Clone, Copy, Debug)]
pub struct TriangleRay {
    o: Vec3A,
    /// Which of the six axis permutations (kx, ky, kz) applies.
    perm: u8,
    /// (d\[kx\]/d\[kz\], d\[ky\]/d\[kz\], 1/d\[kz\]).
    s: Vec3A,
}

impl TriangleRay {
    /// Prepares `ray`.
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.d;
        let ad = d.abs();
        let kz = if ad.x > ad.y {
            if ad.x > ad.z {
                0
            } else {
                2
            }
        } else if ad.y > ad.z {
            1
        } else {
            2
        };
        let swap = d[kz] < 0.0;
        let perm = kz as u8 * 2 + swap as u8;
        let r = Self {
            o: ray.o,
            perm,
            s: Vec3A::ZERO,
        };
        let dp = r.permute(d);
        Self {
            s: Vec3A::new(dp.x / dp.z, dp.y / dp.z, 1.0 / dp.z),
            ..r
        }
    }

    /// The origin.
    #[inline(always)]
    pub fn origin(&self) -> Vec3A {
        self.o
    }

    /// The axes (kx, ky, kz) of the permutation: sheared coordinate i is taken from axis
    /// `axes()[i]` (what `TriangleRay::permute` does), for SIMD tests that load whole
    /// coordinate lanes instead of permuting each vertex.
    #[inline(always)]
    pub fn axes(&self) -> [usize; 3] {
        const AXES: [[usize; 3]; 6] = [[1, 2, 0], [2, 1, 0], [2, 0, 1], [0, 2, 1], [0, 1, 2], [1, 0, 2]];
        AXES[self.perm as usize % 6]
    }

    /// (v\[kx\], v\[ky\], v\[kz\]): `v` in the axis order of the sheared space.
    #[inline(always)]
    pub fn permuted(&self, v: Vec3A) -> Vec3A {
        self.permute(v)
    }

    /// The shear `(d[kx]/d[kz], d[ky]/d[kz], 1/d[kz])`: a vertex q (relative to the origin,
    /// permuted) maps to (q.x − s.x·q.z, q.y − s.y·q.z, s.z·q.z).
    #[inline(always)]
    pub fn shear_coefficients(&self) -> Vec3A {
        self.s
    }

    /// (v\[kx\], v\[ky\], v\[kz\]); the branch is the same for every triangle tested against this
    /// ray, so it is predicted.
    #[inline(always)]
    fn permute(&self, v: Vec3A) -> Vec3A {
        match self.perm {
            0 => Vec3A::new(v.y, v.z, v.x),
            1 => Vec3A::new(v.z, v.y, v.x),
            2 => Vec3A::new(v.z, v.x, v.y),
            3 => Vec3A::new(v.x, v.z, v.y),
            4 => Vec3A::new(v.x, v.y, v.z),
            _ => Vec3A::new(v.y, v.x, v.z),
        }
    }

    /// The vertex in the sheared ray space: (x − sx·z, y − sy·z, sz·z).
    #[inline(always)]
    fn shear(&self, p: Vec3A) -> Vec3A {
        let q = self.permute(p - self.o);
        Vec3A::new(q.x - self.s.x * q.z, q.y - self.s.y * q.z, self.s.z * q.z)
    }
}

/// A triangle with vertices p0, p1, p2; its normal is (p1 − p0) × (p2 − p0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Vertices, counter-clockwise seen from the front.
    pub p: [Vec3A; 3],
}

impl Triangle {
    /// The ray is sheared so it runs along +z from the origin; the triangle's vertices, projected
    /// to the xy plane, give three 2-D edge functions U, V, W (twice the signed areas of the
    /// sub-triangles opposite p0, p1, p2). The hit is inside when all three have the same sign;
    /// the barycentric coordinates are (U, V, W)/(U + V + W), the area ratios of the course.
    /// Shared edges are evaluated with the same floating-point operations in both triangles,
    /// so no ray slips between them; an edge function that is exactly zero (the ray goes
    /// through the edge) is decided first in f64, then by a top-left rule on the projected
    /// edge, so a ray through a shared edge of two consistently wound triangles hits exactly
    /// one of them.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        self.intersect_prepared(&TriangleRay::new(ray), t_max)
    }

    /// [`Triangle::intersect`] with the per-ray work (axis permutation and shear) done once
    /// in `r`, for testing many triangles against the same ray.
    #[inline]
    pub fn intersect_prepared(&self, r: &TriangleRay, t_max: f32) -> Option<(f32, Vec2)> {
        let (pa, pb, pc) = (r.shear(self.p[0]), r.shear(self.p[1]), r.shear(self.p[2]));
        let (ax, ay, bx, by, cx, cy) = (pa.x, pa.y, pb.x, pb.y, pc.x, pc.y);
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // An edge function that rounds to exactly zero is recomputed in f64 (products of f32
        // are exact there). Each is redone on its own, so the two triangles sharing an edge
        // always evaluate it the same way and get exact negatives of each other.
        let f = |px: f32, py: f32, qx: f32, qy: f32| (px as f64 * qy as f64 - py as f64 * qx as f64) as f32;
        if u == 0.0 {
            u = f(cx, cy, bx, by);
        }
        if v == 0.0 {
            v = f(ax, ay, cx, cy);
        }
        if w == 0.0 {
            w = f(bx, by, ax, ay);
        }
        // Top-left tie-break for points exactly on an edge: the edge from vertex i to vertex j
        // counts as inside only when its projected direction is "top-left".
        let top_left = |ex: f32, ey: f32| ey > 0.0 || (ey == 0.0 && ex < 0.0);
        let inside = |e: f32, ex: f32, ey: f32, s: f32| if e == 0.0 { top_left(ex, ey) } else { e * s > 0.0 };
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let s = det.signum();
        if !(inside(u, cx - bx, cy - by, s) && inside(v, ax - cx, ay - cy, s) && inside(w, bx - ax, by - ay, s)) {
            return None;
        }
        let (az, bz, cz) = (pa.z, pb.z, pc.z);
        let tt = u * az + v * bz + w * cz;
        // t = tt / det must lie in (0, t_max): compare without dividing.
        if (det > 0.0 && (tt <= 0.0 || tt >= t_max * det)) || (det < 0.0 && (tt >= 0.0 || tt <= t_max * det)) {
            return None;
        }
        let inv = 1.0 / det;
        let t = tt * inv;
        (t > 0.0).then_some((t, Vec2::new(v * inv, w * inv)))
    }

    /// Hit point b0·p0 + b1·p1 + b2·p2 from the barycentrics (b1, b2), its error bound
    /// γ(7)·Σ|bᵢ·pᵢ| (pbrt-v4 §6.8.4), and the geometric normal. uv are the barycentrics.
    pub fn geometry(&self, b: Vec2) -> Geometry {
        let b0 = (1.0 - b.x - b.y).max(0.0);
        let (q0, q1, q2) = (b0 * self.p[0], b.x * self.p[1], b.y * self.p[2]);
        let p = q0 + q1 + q2;
        let p_err = gamma(7) * (q0.abs() + q1.abs() + q2.abs());
        let n = self.normal();
        Geometry {
            p,
            p_err,
            n,
            ns: n,
            uv: b,
        }
    }

    /// Unit normal (p1 − p0) × (p2 − p0) / ‖·‖ (zero for a degenerate triangle).
    pub fn normal(&self) -> Vec3A {
        (self.p[1] - self.p[0]).cross(self.p[2] - self.p[0]).normalize_or_zero()
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.p[0], self.p[1]).grow(self.p[2])
    }

    /// Area ½‖(p1 − p0) × (p2 − p0)‖.
    pub fn area(&self) -> f32 {
        0.5 * (self.p[1] - self.p[0]).cross(self.p[2] - self.p[0]).length()
    }

    /// Uniform point by area.
    pub fn sample_area(&self, u: Vec2) -> AreaSample {
        let b = square_to_triangle(u);
        let p = b.x * self.p[0] + b.y * self.p[1] + (1.0 - b.x - b.y) * self.p[2];
        AreaSample {
            p,
            n: self.normal(),
            pdf_area: 1.0 / self.area(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    fn tri() -> Triangle {
        Triangle {
            p: [
                Vec3A::new(-1.0, -1.0, -1.0),
                Vec3A::new(1.0, -1.0, -1.0),
                Vec3A::new(0.0, 1.0, -1.0),
            ],
        }
    }

    /// Area of a triangle, for the area-ratio definition of barycentric coordinates.
    fn area(a: Vec3A, b: Vec3A, c: Vec3A) -> f32 {
        0.5 * (b - a).cross(c - a).length()
    }

    #[test]
    fn barycentrics_match_area_ratios() {
        let t = tri();
        let mut rng = Rng::new(9, 9);
        for _ in 0..1000 {
            let o = Vec3A::new(rng.uniform() * 4.0 - 2.0, rng.uniform() * 4.0 - 2.0, 2.0);
            let target = Vec3A::new(rng.uniform() * 2.0 - 1.0, rng.uniform() * 2.0 - 1.0, -1.0);
            let r = Ray::new(o, (target - o).normalize());
            let total = area(t.p[0], t.p[1], t.p[2]);
            let (a0, a1, a2) = (
                area(target, t.p[1], t.p[2]) / total,
                area(t.p[0], target, t.p[2]) / total,
                area(t.p[0], t.p[1], target) / total,
            );
            // Inside, the three sub-areas add up to the whole; outside they exceed it.
            let sum = a0 + a1 + a2;
            let clearly_inside = (sum - 1.0).abs() < 1e-4 && a0.min(a1).min(a2) > 1e-3;
            let clearly_outside = sum > 1.0 + 1e-3;
            match t.intersect(&r, f32::INFINITY) {
                Some((th, b)) => {
                    assert!(!clearly_outside, "hit outside the triangle");
                    assert!((b.x - a1).abs() < 1e-3 && (b.y - a2).abs() < 1e-3, "{b:?} vs {a1} {a2}");
                    let b0 = 1.0 - b.x - b.y;
                    for bi in [b0, b.x, b.y] {
                        assert!((-1e-6..=1.0 + 1e-6).contains(&bi));
                    }
                    assert!((r.at(th) - target).length() < 1e-4);
                }
                None => assert!(!clearly_inside, "missed a point inside the triangle"),
            }
        }
    }

    #[test]
    fn parallel_behind_and_back_side() {
        let t = tri();
        assert!(t
            .intersect(&Ray::new(Vec3A::new(0.0, 0.0, 0.0), Vec3A::X), f32::INFINITY)
            .is_none());
        assert!(
            t.intersect(&Ray::new(Vec3A::ZERO, Vec3A::Z), f32::INFINITY).is_none(),
            "behind"
        );
        // From behind, the triangle is still hit (two-sided intersection).
        let (th, _) = t
            .intersect(&Ray::new(Vec3A::new(0.0, 0.0, -3.0), Vec3A::Z), f32::INFINITY)
            .unwrap();
        assert!((th - 2.0).abs() < 1e-6);
        assert!(t
            .intersect(&Ray::new(Vec3A::new(0.0, 0.0, -3.0), Vec3A::Z), 1.9)
            .is_none());
        assert!((t.normal() - Vec3A::Z).length() < 1e-6);
    }

    #[test]
    fn shared_edge_is_hit_exactly_once() {
        // Two triangles of a quad, sharing the diagonal from (0,0) to (1,1), wound consistently.
        let a = Triangle {
            p: [
                Vec3A::new(0.0, 0.0, 0.0),
                Vec3A::new(1.0, 0.0, 0.0),
                Vec3A::new(1.0, 1.0, 0.0),
            ],
        };
        let b = Triangle {
            p: [
                Vec3A::new(0.0, 0.0, 0.0),
                Vec3A::new(1.0, 1.0, 0.0),
                Vec3A::new(0.0, 1.0, 0.0),
            ],
        };
        let mut rng = Rng::new(5, 5);
        for i in 0..20_000 {
            let s = if i < 100 { i as f32 / 100.0 } else { rng.uniform() };
            let on_edge = Vec3A::new(s, s, 0.0);
            // Exactly vertical rays for the first ones (edge functions exactly zero), then random
            // origins above and below.
            let o = if i < 100 {
                on_edge + Vec3A::Z
            } else {
                Vec3A::new(
                    rng.uniform() * 4.0 - 2.0,
                    rng.uniform() * 4.0 - 2.0,
                    if i % 2 == 0 { 3.0 } else { -3.0 },
                )
            };
            let r = Ray::new(o, (on_edge - o).normalize());
            if s <= 0.0 || s >= 1.0 {
                continue;
            }
            let hits =
                a.intersect(&r, f32::INFINITY).is_some() as u32 + b.intersect(&r, f32::INFINITY).is_some() as u32;
            assert_eq!(
                hits, 1,
                "ray {i} through the shared edge at s = {s} hit {hits} triangles"
            );
        }
    }

    use proptest::prelude::*;

    proptest! {
        // A fixed seed: the same cases on every run, so CI cannot turn red by chance.
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]
        /// Random rays and triangles: a reported hit lies in the triangle's plane with
        /// barycentrics in [0, 1] that reproduce the point, and points clearly inside (by an
        /// f64 computation) are never missed.
        #[test]
        fn hits_lie_on_the_triangle(
            v in prop::array::uniform3(prop::array::uniform3(-5.0f32..5.0)),
            o in prop::array::uniform3(-10.0f32..10.0),
            b in prop::array::uniform2(0.0f32..1.0),
        ) {
            let t = Triangle { p: v.map(Vec3A::from_array) };
            prop_assume!(t.area() > 1e-2);
            // Aim at a point of the triangle's plane given by (possibly outside) barycentrics.
            let (b1, b2) = (b[0] * 1.4 - 0.2, b[1] * 1.4 - 0.2);
            let target = (1.0 - b1 - b2) * t.p[0] + b1 * t.p[1] + b2 * t.p[2];
            let ray = Ray::new(Vec3A::from_array(o), (target - Vec3A::from_array(o)).normalize_or_zero());
            prop_assume!(ray.d != Vec3A::ZERO);
            let n = t.normal();
            prop_assume!(ray.d.dot(n).abs() > 1e-3);
            let clearly_inside = b1 > 1e-3 && b2 > 1e-3 && b1 + b2 < 1.0 - 1e-3;
            match t.intersect(&ray, f32::INFINITY) {
                Some((th, bc)) => {
                    let p = ray.at(th);
                    let scale = 1.0 + ray.o.abs().max_element() + 5.0;
                    prop_assert!((p - t.p[0]).dot(n).abs() < 1e-4 * scale, "off the plane");
                    let b0 = 1.0 - bc.x - bc.y;
                    for bi in [b0, bc.x, bc.y] {
                        prop_assert!((-1e-5..=1.0 + 1e-5).contains(&bi));
                    }
                    let g = t.geometry(bc);
                    prop_assert!((g.p - p).length() < 1e-3 * scale);
                }
                None => prop_assert!(!clearly_inside, "missed barycentrics ({b1}, {b2})"),
            }
        }
    }
}
