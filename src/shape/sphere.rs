//! Ray–sphere intersection: the quadratic ‖o + t·d − c‖² = r².

use super::{AreaSample, Geometry};
use crate::math::{gamma, Aabb, Ray, Vec2, Vec3A, PI};
use crate::sampling::square_to_uniform_sphere;

/// A sphere of centre `center` and radius `radius`; its normal points outwards.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3A,
    /// Radius (> 0).
    pub radius: f32,
}

impl Sphere {
    /// Solves |f + t·d|² = r² with f = o − c, i.e. a·t² + 2b'·t + c = 0 with a = d·d,
    /// b' = f·d, c = f·f − r². The discriminant is computed as a·(r² − |f − (b'/a)·d|²),
    /// which does not cancel catastrophically for distant spheres (pbrt-v4 §6.8.5, after
    /// Haines et al. 2019), and the roots as q/a and c/q with q = −(b' + sign(b')·√Δ).
    /// The three cases: Δ < 0 no root (miss); Δ = 0 tangent (one double root, reported as a
    /// hit); Δ > 0 two roots: the nearer positive one is the hit, so a ray starting inside
    /// hits the far side.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        let (t0, t1) = self.roots(ray)?;
        let t = if t0 > 0.0 { t0 } else { t1 };
        (t > 0.0 && t < t_max).then_some((t, Vec2::ZERO))
    }

    /// The two roots t0 ≤ t1 of the ray on the sphere, computed as [`Sphere::intersect`] says.
    #[inline(always)]
    fn roots(&self, ray: &Ray) -> Option<(f32, f32)> {
        let f = ray.o - self.center;
        let a = ray.d.length_squared();
        let b = f.dot(ray.d);
        let c = f.length_squared() - self.radius * self.radius;
        let v = f - (b / a) * ray.d;
        let disc = a * (self.radius * self.radius - v.length_squared());
        if disc < 0.0 {
            return None;
        }
        let root = disc.sqrt();
        let q = if b < 0.0 { -(b - root) } else { -(b + root) };
        let (mut t0, mut t1) = (q / a, c / q);
        if q == 0.0 {
            return None;
        }
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        Some((t0, t1))
    }

    /// Both roots with 0 < t < t_max, nearest first (for opacity masks, which may reject the
    /// first).
    pub fn hits(&self, ray: &Ray, t_max: f32) -> [Option<f32>; 2] {
        match self.roots(ray) {
            Some((t0, t1)) => [t0, t1].map(|t| (t > 0.0 && t < t_max).then_some(t)),
            None => [None; 2],
        }
    }

    /// Hit point reprojected onto the sphere, its error bound (γ(5)·|p − c| in the sphere's
    /// frame, plus the rounding of adding the centre), the outward normal and
    /// (φ/2π, θ/π) coordinates.
    pub fn geometry(&self, ray: &Ray, t: f32) -> Geometry {
        let local = ray.at(t) - self.center;
        let len = local.length();
        let local = if len > 0.0 {
            local * (self.radius / len)
        } else {
            Vec3A::Z * self.radius
        };
        let p = self.center + local;
        let p_err = gamma(5) * local.abs() + gamma(1) * p.abs();
        let n = local / self.radius;
        let phi = n.y.atan2(n.x);
        let phi = if phi < 0.0 { phi + 2.0 * PI } else { phi };
        let theta = n.z.clamp(-1.0, 1.0).acos();
        Geometry {
            p,
            p_err,
            n,
            ns: n,
            uv: Vec2::new(phi / (2.0 * PI), theta / PI),
        }
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(
            self.center - Vec3A::splat(self.radius),
            self.center + Vec3A::splat(self.radius),
        )
    }

    /// 4πr².
    pub fn area(&self) -> f32 {
        4.0 * PI * self.radius * self.radius
    }

    /// Uniform point on the sphere.
    pub fn sample_area(&self, u: Vec2) -> AreaSample {
        let n = square_to_uniform_sphere(u);
        AreaSample {
            p: self.center + self.radius * n,
            n,
            pdf_area: 1.0 / self.area(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Sphere {
        Sphere {
            center: Vec3A::new(0.0, 0.0, -5.0),
            radius: 1.0,
        }
    }

    #[test]
    fn hit_from_outside_gives_near_root() {
        let r = Ray::new(Vec3A::ZERO, -Vec3A::Z);
        let (t, _) = unit().intersect(&r, f32::INFINITY).unwrap();
        assert!((t - 4.0).abs() < 1e-5);
        let g = unit().geometry(&r, t);
        assert!((g.n - Vec3A::Z).length() < 1e-5, "outward normal faces the ray");
        assert!(r.d.dot(g.n) < 0.0);
    }

    #[test]
    fn miss_tangent_behind_and_t_max() {
        let s = unit();
        assert!(s
            .intersect(&Ray::new(Vec3A::new(1.5, 0.0, 0.0), -Vec3A::Z), f32::INFINITY)
            .is_none());
        // Tangent: the ray grazes the sphere at x = 1: a double root at t = 5.
        let (t, _) = s
            .intersect(&Ray::new(Vec3A::new(1.0, 0.0, 0.0), -Vec3A::Z), f32::INFINITY)
            .unwrap();
        assert!((t - 5.0).abs() < 1e-2);
        // Sphere behind the ray.
        assert!(s.intersect(&Ray::new(Vec3A::ZERO, Vec3A::Z), f32::INFINITY).is_none());
        // Beyond t_max.
        assert!(s.intersect(&Ray::new(Vec3A::ZERO, -Vec3A::Z), 3.9).is_none());
    }

    #[test]
    fn from_inside_hits_far_side() {
        let s = unit();
        let r = Ray::new(s.center, Vec3A::X);
        let (t, _) = s.intersect(&r, f32::INFINITY).unwrap();
        assert!((t - 1.0).abs() < 1e-6);
        let g = s.geometry(&r, t);
        assert!(r.d.dot(g.n) > 0.0, "the outward normal faces away: a hit from inside");
    }

    #[test]
    fn distant_sphere_is_still_accurate() {
        let s = Sphere {
            center: Vec3A::new(0.0, 0.0, -1.0e4),
            radius: 1.0,
        };
        let r = Ray::new(Vec3A::new(0.5, 0.0, 0.0), -Vec3A::Z);
        let (t, _) = s.intersect(&r, f32::INFINITY).unwrap();
        let expected = 1.0e4 - (1.0f32 - 0.25).sqrt();
        assert!((t - expected).abs() < 2e-3, "t = {t}");
    }

    use proptest::prelude::*;

    fn dir(theta: f64, phi: f64) -> Vec3A {
        Vec3A::new(
            (theta.sin() * phi.cos()) as f32,
            (theta.sin() * phi.sin()) as f32,
            theta.cos() as f32,
        )
    }

    proptest! {
        // A fixed seed: the same cases on every run, so CI cannot turn red by chance.
        #![proptest_config(ProptestConfig { rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]
        /// Random rays and spheres: a reported hit lies on the sphere, and the hit/miss answer
        /// agrees with the f64 distance from the centre to the ray (away from tangency).
        #[test]
        fn hits_lie_on_the_sphere(
            c in prop::array::uniform3(-10.0f32..10.0), r in 0.1f32..5.0,
            o in prop::array::uniform3(-20.0f32..20.0), theta in 0.0f64..std::f64::consts::PI, phi in 0.0f64..std::f64::consts::TAU,
        ) {
            let s = Sphere { center: Vec3A::from_array(c), radius: r };
            let ray = Ray::new(Vec3A::from_array(o), dir(theta, phi));
            let scale = 1.0 + ray.o.abs().max_element() + s.center.abs().max_element() + r;
            // Closest approach of the ray (t ≥ 0) to the centre, in f64.
            let (oc, d) = ((s.center - ray.o).as_dvec3(), ray.d.as_dvec3());
            let t_close = oc.dot(d).max(0.0);
            let dist = (oc - t_close * d).length();
            let inside = oc.length() < r as f64;
            match s.intersect(&ray, f32::INFINITY) {
                Some((t, _)) => {
                    let p = ray.at(t);
                    prop_assert!(((p - s.center).length() - r).abs() < 2e-5 * scale, "off the surface by {}", (p - s.center).length() - r);
                    let g = s.geometry(&ray, t);
                    prop_assert!(((g.p - s.center).length() - r).abs() < 1e-5 * scale);
                    prop_assert!(dist < r as f64 * (1.0 + 1e-4) + 1e-4);
                }
                None => prop_assert!(!inside && dist > r as f64 * (1.0 - 1e-4) - 1e-4, "missed: dist {dist}, r {r}"),
            }
        }
    }
}
