//! Ray–disk intersection: Mitsuba's `disk` (the unit disk in z = 0 facing +z) and pbrt-v4's
//! `disk` (radius, inner radius, φ_max), under an affine map: a plane hit, then a radius and
//! an angle test in the disk's own coordinates.
//!
//! The disk reuses [`Rectangle`]'s plane test on its bounding square [−r, r]² (so hits, error
//! bounds and offsets are those of a rectangle) and keeps the hits whose local coordinates
//! (a, b), in units of the outer radius, satisfy k² ≤ a² + b² ≤ 1 with k = r_inner / r and,
//! for a partial disk, φ = atan2(b, a) ∈ [0, φ_max] (pbrt-v4 §6.5.1).

use super::{AreaSample, Geometry, Rectangle};
use crate::math::{Aabb, Ray, Transform, Vec2, Vec3A, PI};
use crate::sampling::square_to_disk_concentric;

/// An annular sector {ρ·(cos φ, sin φ, 0) : r_inner ≤ ρ ≤ r, 0 ≤ φ ≤ φ_max} of the plane
/// z = 0 under an affine map (an ellipse when the map scales unevenly); its normal is the
/// image of +z under the normal transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    /// The bounding square [−r, r]² under the map: its centre is the disk's, its half edges
    /// the images of (r, 0, 0) and (0, r, 0), its normal the disk's.
    pub square: Rectangle,
    /// r_inner / r, in [0, 1).
    pub inner: f32,
    /// φ_max in radians, in (0, 2π].
    pub phi_max: f32,
    /// 1 / area.
    inv_area: f32,
}

/// φ = atan2(y, x), brought to [0, 2π).
#[inline]
pub(super) fn angle(y: f32, x: f32) -> f32 {
    let phi = y.atan2(x);
    if phi < 0.0 {
        phi + 2.0 * PI
    } else {
        phi
    }
}

impl Disk {
    /// The disk of outer radius `radius`, inner radius `inner_radius` (0 for a full disk) and
    /// angle `phi_max` (radians) in z = 0 of object space, placed by `t`. `None` when it is
    /// degenerate: zero area after the map, radius ≤ 0, inner radius outside [0, radius), or
    /// φ_max outside (0, 2π].
    pub fn new(t: &Transform, radius: f32, inner_radius: f32, phi_max: f32) -> Option<Self> {
        let ok = radius > 0.0
            && radius.is_finite()
            && (0.0..radius).contains(&inner_radius)
            && phi_max > 0.0
            && phi_max <= 2.0 * PI;
        if !ok {
            return None;
        }
        let square = Rectangle::from_edges(
            t.point(Vec3A::ZERO),
            t.vector(Vec3A::X * radius),
            t.vector(Vec3A::Y * radius),
            t.normal(Vec3A::Z),
        )?;
        let inner = inner_radius / radius;
        // Area of the unit-radius sector, φ_max/2 · (1 − k²), times |eₓ × e_y| (= the square's
        // area / 4), the map's area scale.
        let area = 0.5 * phi_max * (1.0 - inner * inner) * square.ex.cross(square.ey).length();
        (area > 0.0 && area.is_finite()).then_some(Self {
            square,
            inner,
            phi_max,
            inv_area: 1.0 / area,
        })
    }

    /// Whether the disk is an annulus or a sector, not a whole disk.
    #[inline(always)]
    fn is_partial(&self) -> bool {
        self.inner > 0.0 || self.phi_max < 2.0 * PI
    }

    /// The square's plane test, then k² ≤ a² + b² ≤ 1 and 0 ≤ atan2(b, a) ≤ φ_max. A ray
    /// parallel to the plane misses (the square's test rejects t = ±∞ and NaN). The returned
    /// uv are the local coordinates (a, b).
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        let (t, ab) = self.square.intersect(ray, t_max)?;
        let r2 = ab.length_squared();
        if r2 > 1.0 {
            return None;
        }
        if self.is_partial() && (r2 < self.inner * self.inner || angle(ab.y, ab.x) > self.phi_max) {
            return None;
        }
        Some((t, ab))
    }

    /// The point, its error bound and normal (the square's: centre + a·eₓ + b·e_y lies on the
    /// plane up to rounding), and pbrt's parameterisation u = φ/φ_max,
    /// v = (r − ρ)/(r − r_inner) (1 at the centre of a full disk, 0 on the rim).
    pub fn geometry(&self, ab: Vec2) -> Geometry {
        let mut g = self.square.geometry(ab);
        let rho = ab.length();
        let u = (angle(ab.y, ab.x) / self.phi_max).clamp(0.0, 1.0);
        let v = ((1.0 - rho) / (1.0 - self.inner)).clamp(0.0, 1.0);
        g.uv = Vec2::new(u, v);
        g
    }

    /// The point at surface coordinates (u, v) (see [`Disk::geometry`]) and the normal
    /// there: for cutting the disk into patches.
    pub fn point(&self, u: f32, v: f32) -> (Vec3A, Vec3A) {
        let rho = 1.0 - v * (1.0 - self.inner);
        let (s, c) = (u * self.phi_max).sin_cos();
        let p = self.square.center + rho * c * self.square.ex + rho * s * self.square.ey;
        (p, self.square.n)
    }

    /// The semi-major axis of the outer ellipse c + cos φ·eₓ + sin φ·e_y (the outer radius in
    /// world units when the map does not scale unevenly): the square root of the larger
    /// eigenvalue of the Gram matrix [[eₓ·eₓ, eₓ·e_y], [eₓ·e_y, e_y·e_y]], the maximum of
    /// |cos φ·eₓ + sin φ·e_y|².
    pub fn outer_radius(&self) -> f32 {
        let (ex, ey) = (self.square.ex, self.square.ey);
        let (a, b, e) = (ex.length_squared(), ey.length_squared(), ex.dot(ey));
        (0.5 * (a + b) + (0.25 * (a - b) * (a - b) + e * e).sqrt()).sqrt()
    }

    /// Bounding box of the whole ellipse: centre ± √(eₓ,ᵢ² + e_y,ᵢ²) on each axis i (the
    /// extremes of c + cos φ·eₓ + sin φ·e_y).
    pub fn bounds(&self) -> Aabb {
        let (ex, ey) = (self.square.ex, self.square.ey);
        let half = (ex * ex + ey * ey).sqrt();
        Aabb::from_points(self.square.center - half, self.square.center + half)
    }

    /// φ_max/2 · (r² − r_inner²), scaled by the map.
    pub fn area(&self) -> f32 {
        1.0 / self.inv_area
    }

    /// A point distributed uniformly by area: Shirley & Chiu's concentric map for a whole
    /// disk (it keeps the strata of `u` compact); otherwise ρ = √(k² + u₀(1 − k²)) and
    /// φ = u₁·φ_max, uniform on the annular sector (pbrt-v4's `Disk::Sample` ignores the inner
    /// radius and φ_max; this does not). An affine map scales every area by the same factor,
    /// so the density stays 1/area.
    pub fn sample_area(&self, u: Vec2) -> AreaSample {
        let ab = if self.is_partial() {
            let k2 = self.inner * self.inner;
            let rho = (k2 + u.x * (1.0 - k2)).sqrt();
            let (s, c) = (u.y * self.phi_max).sin_cos();
            Vec2::new(rho * c, rho * s)
        } else {
            square_to_disk_concentric(u)
        };
        AreaSample {
            p: self.square.center + ab.x * self.square.ex + ab.y * self.square.ey,
            n: self.square.n,
            pdf_area: self.inv_area,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{offset_ray_origin, Affine3A};
    use crate::sampling::Rng;
    use glam::Vec3;

    fn tilted() -> Transform {
        Transform::new(
            Affine3A::from_translation(Vec3::new(3.0, -2.0, 40.0))
                * Affine3A::from_rotation_x(0.7)
                * Affine3A::from_rotation_z(0.3)
                * Affine3A::from_scale(Vec3::new(1.5, 0.5, 1.0)),
        )
        .unwrap()
    }

    #[test]
    fn hits_inside_the_radius_only() {
        let d = Disk::new(&Transform::IDENTITY, 2.0, 0.0, 2.0 * PI).unwrap();
        let down = |x: f32, y: f32| Ray::new(Vec3A::new(x, y, 3.0), -Vec3A::Z);
        let (t, ab) = d.intersect(&down(1.0, 1.0), f32::INFINITY).unwrap();
        assert!((t - 3.0).abs() < 1e-6);
        let g = d.geometry(ab);
        assert!((g.p - Vec3A::new(1.0, 1.0, 0.0)).length() < 1e-6);
        assert_eq!(g.n, Vec3A::Z);
        // Inside the bounding square, outside the circle.
        assert!(d.intersect(&down(1.5, 1.5), f32::INFINITY).is_none());
        assert!(d.intersect(&down(2.1, 0.0), f32::INFINITY).is_none());
        // From below (the back) it is hit too.
        let up = Ray::new(Vec3A::new(0.5, 0.0, -1.0), Vec3A::Z);
        assert!((d.intersect(&up, f32::INFINITY).unwrap().0 - 1.0).abs() < 1e-6);
        // Parallel to the plane, in it or above it; behind the ray; beyond t_max.
        assert!(d
            .intersect(&Ray::new(Vec3A::new(-5.0, 0.0, 0.0), Vec3A::X), f32::INFINITY)
            .is_none());
        assert!(d
            .intersect(&Ray::new(Vec3A::new(-5.0, 0.0, 0.1), Vec3A::X), f32::INFINITY)
            .is_none());
        assert!(d
            .intersect(&Ray::new(Vec3A::new(0.0, 0.0, 1.0), Vec3A::Z), f32::INFINITY)
            .is_none());
        assert!(d.intersect(&down(0.0, 0.0), 2.9).is_none());
        // Grazing: nearly parallel, hitting near the rim.
        let dir = Vec3A::new(1.0, 0.0, -1e-4).normalize();
        let graze = Ray::new(Vec3A::new(-1.0e4 + 1.9, 0.0, 1.0), dir);
        let (t, ab) = d.intersect(&graze, f32::INFINITY).unwrap();
        assert!((graze.at(t).z).abs() < 1e-3 && ab.x > 0.9, "{ab}");
    }

    #[test]
    fn annulus_and_sector_follow_pbrt() {
        // r = 2, r_inner = 1, φ_max = 90°: the quarter annulus in x, y > 0.
        let d = Disk::new(&Transform::IDENTITY, 2.0, 1.0, 0.5 * PI).unwrap();
        let down = |x: f32, y: f32| Ray::new(Vec3A::new(x, y, 1.0), -Vec3A::Z);
        assert!(d.intersect(&down(0.5, 0.5), f32::INFINITY).is_none(), "in the hole");
        assert!(d.intersect(&down(-1.5, 0.1), f32::INFINITY).is_none(), "beyond φ_max");
        assert!(d.intersect(&down(1.0, -0.1), f32::INFINITY).is_none(), "φ < 0");
        let (_, ab) = d.intersect(&down(0.0, 1.5), f32::INFINITY).unwrap();
        let g = d.geometry(ab);
        // φ = 90° → u = 1; ρ = 1.5 → v = (2 − 1.5)/(2 − 1) = 0.5.
        assert!((g.uv - Vec2::new(1.0, 0.5)).length() < 1e-5, "{}", g.uv);
        let (_, ab) = d.intersect(&down(1.99, 0.001), f32::INFINITY).unwrap();
        assert!(d.geometry(ab).uv.x < 1e-3 && d.geometry(ab).uv.y < 1e-2);
        assert!((d.area() - 0.25 * PI * 3.0).abs() < 1e-5);
        assert!((d.point(0.5, 0.5).0 - Vec3A::new(1.5 * 0.5f32.sqrt(), 1.5 * 0.5f32.sqrt(), 0.0)).length() < 1e-5);
        // Degenerate descriptions.
        assert!(Disk::new(&Transform::IDENTITY, 1.0, 1.0, PI).is_none());
        assert!(Disk::new(&Transform::IDENTITY, 1.0, 0.0, 0.0).is_none());
        assert!(Disk::new(&Transform::IDENTITY, 0.0, 0.0, PI).is_none());
        assert!(Disk::new(&Transform::IDENTITY, 1.0, 0.0, 7.0).is_none());
    }

    #[test]
    fn uv_cover_the_unit_square_and_bounds_hold_the_hits() {
        let d = Disk::new(&tilted(), 1.3, 0.4, 1.5 * PI).unwrap();
        let b = d.bounds();
        let b = Aabb::from_points(b.min - Vec3A::splat(1e-4), b.max + Vec3A::splat(1e-4));
        let mut rng = Rng::new(3, 0);
        let (mut lo, mut hi) = (Vec2::splat(1.0), Vec2::splat(0.0));
        let mut hits = 0;
        for _ in 0..20_000 {
            let s = d.sample_area(rng.uniform2());
            let o = s.p + 5.0 * s.n + Vec3A::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
            let ray = Ray::new(o, (s.p - o).normalize());
            if let Some((t, ab)) = d.intersect(&ray, f32::INFINITY) {
                hits += 1;
                let g = d.geometry(ab);
                assert!((g.p - ray.at(t)).length() < 1e-4);
                assert!(
                    b.min.cmple(g.p).all() && g.p.cmple(b.max).all(),
                    "{} outside the bounds",
                    g.p
                );
                lo = lo.min(g.uv);
                hi = hi.max(g.uv);
            }
        }
        assert!(hits > 19_000, "{hits}");
        assert!(
            lo.max_element() < 0.01 && hi.min_element() > 0.99,
            "uv from {lo} to {hi}"
        );
    }

    /// Σ over a grid of the pdf times the cell areas is 1: a pdf of 1/area integrates to one
    /// over the disk, whose area the grid measures independently (the fraction of a bounding
    /// box's cells inside the sector).
    #[test]
    fn area_pdf_integrates_to_one() {
        let d = Disk::new(&tilted(), 1.3, 0.4, 1.5 * PI).unwrap();
        let pdf = d.sample_area(Vec2::splat(0.3)).pdf_area;
        // The object-space sector [−r, r]², scaled to world by |eₓ × e_y| / r² per unit area.
        let n = 1000;
        let mut inside = 0u64;
        for j in 0..n {
            for i in 0..n {
                let (a, b) = (
                    (i as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                    (j as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                );
                let r2 = a * a + b * b;
                if r2 <= 1.0 && r2 >= d.inner * d.inner && angle(b, a) <= d.phi_max {
                    inside += 1;
                }
            }
        }
        let cell = 4.0 * d.square.ex.cross(d.square.ey).length() / (n * n) as f32;
        let integral = pdf * cell * inside as f32;
        assert!((integral - 1.0).abs() < 2e-3, "∫ pdf dA = {integral}");
        // And the samples are where the pdf says: each lands on the disk.
        let mut rng = Rng::new(9, 1);
        for _ in 0..1000 {
            let s = d.sample_area(rng.uniform2());
            let ray = Ray::new(s.p + s.n, -s.n);
            assert!(
                d.intersect(&ray, f32::INFINITY).is_some() || {
                    // Samples on the rim may round just outside it.
                    let (_, ab) = d.square.intersect(&ray, f32::INFINITY).unwrap();
                    (ab.length() - 1.0).abs() < 1e-5 || (ab.length() - d.inner).abs() < 1e-5
                }
            );
        }
    }

    /// Rays spawned from a hit (offset by its error bound, to either side) never hit the same
    /// disk again, even far from the origin.
    #[test]
    fn spawned_rays_do_not_self_intersect() {
        let d = Disk::new(&tilted(), 1.3, 0.0, 2.0 * PI).unwrap();
        let mut rng = Rng::new(5, 2);
        let mut tested = 0;
        for _ in 0..20_000 {
            let s = d.sample_area(rng.uniform2());
            let dir = crate::sampling::square_to_uniform_sphere(rng.uniform2());
            let o = s.p - 3.0 * dir;
            let ray = Ray::new(o, dir);
            let Some((_, ab)) = d.intersect(&ray, f32::INFINITY) else {
                continue;
            };
            let g = d.geometry(ab);
            let w = crate::sampling::square_to_uniform_sphere(rng.uniform2());
            let spawned = Ray::new(offset_ray_origin(g.p, g.p_err, g.n, w), w);
            assert!(
                d.intersect(&spawned, f32::INFINITY).is_none(),
                "re-hit from {} along {w}",
                g.p
            );
            tested += 1;
        }
        assert!(tested > 15_000);
    }
}
