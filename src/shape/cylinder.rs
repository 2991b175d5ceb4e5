//! Ray–cylinder intersection: an open circular cylinder (no caps), Mitsuba's `cylinder`
//! (axis from p₀ to p₁, radius r) with pbrt-v4's φ_max, hit from outside or inside.
//!
//! In the cylinder's orthonormal frame (s, t, a) at p₀, with f = o − p₀ and d the ray
//! direction in that frame, the lateral surface is x² + y² = r², 0 ≤ z ≤ h: the quadratic
//! A·t² + 2B·t + C = 0 with A = d_x² + d_y², B = f_x d_x + f_y d_y, C = f_x² + f_y² − r²,
//! solved as the sphere is (pbrt-v4 §6.8.5): the discriminant as A·(r² − |f_xy − (B/A)·d_xy|²)
//! and the roots as q/A and C/q, q = −(B + sign(B)·√Δ). The nearer root whose point lies on
//! the cylinder (0 ≤ z ≤ h, 0 ≤ φ ≤ φ_max) is the hit, so rays through an open end, or past
//! the gap of a partial cylinder, hit its inside.

use super::disk::angle;
use super::{AreaSample, Geometry};
use crate::math::{gamma, Aabb, Frame, Ray, Transform, Vec2, Vec3A, PI};

/// A circular cylinder of radius `radius` around the axis from `base` along `frame.n` over
/// `height`, covering the angles φ ∈ [0, φ_max] measured from `frame.s` towards `frame.t`.
/// Its normal points outwards (away from the axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// p₀, the centre of the z = 0 end.
    pub base: Vec3A,
    /// Orthonormal: `s` (φ = 0), `t` (φ = 90°) and the unit axis `n` (towards p₁).
    pub frame: Frame,
    /// Radius (> 0).
    pub radius: f32,
    /// |p₁ − p₀| (> 0).
    pub height: f32,
    /// φ_max in radians, in (0, 2π].
    pub phi_max: f32,
    /// The columns of the matrix whose rows are s, t, n: M·v = (s·v, t·v, n·v).
    m: [Vec3A; 3],
}

impl Cylinder {
    /// Mitsuba's cylinder: object space is the cylinder of radius `radius` around the segment
    /// p₀ → p₁, its angle φ measured in the frame `Frame::from_normal((p₁ − p₀)/|p₁ − p₀|)`
    /// (Duff et al. 2017, Mitsuba's `coordinate_system`: for an axis along +z, φ is measured
    /// from +x towards +y, as in pbrt), mapped to world space by `t`. `None` when it is
    /// degenerate or when `t` does not keep its cross-sections circles (see
    /// [`Cylinder::from_axes`]).
    pub fn new(t: &Transform, p0: Vec3A, p1: Vec3A, radius: f32, phi_max: f32) -> Option<Self> {
        let axis = p1 - p0;
        let len = axis.length();
        if !(len > 0.0 && len.is_finite() && radius > 0.0 && radius.is_finite()) {
            return None;
        }
        let f = Frame::from_normal(axis / len);
        Self::from_axes(
            t.point(p0),
            t.vector(radius * f.s),
            t.vector(radius * f.t),
            t.vector(axis),
            phi_max,
        )
    }

    /// The cylinder {base + r cos φ·ŝ + r sin φ·t̂ + z·â} with r = |eₛ|, ŝ = eₛ/r, t̂ = e_t/r,
    /// â = eₐ/|eₐ|, 0 ≤ z ≤ |eₐ|, 0 ≤ φ ≤ `phi_max`. `None` unless eₛ and e_t have the same
    /// length and eₛ, e_t, eₐ are mutually perpendicular (within a relative 10⁻⁴, as for
    /// spheres): otherwise the image is an elliptic or oblique cylinder, whose area has no
    /// closed form. The frame is re-orthonormalised (Gram–Schmidt from the axis).
    pub fn from_axes(base: Vec3A, es: Vec3A, et: Vec3A, ea: Vec3A, phi_max: f32) -> Option<Self> {
        let (r, h) = (es.length(), ea.length());
        let ok = r > 0.0 && h > 0.0 && (r * h).is_finite() && base.is_finite() && phi_max > 0.0 && phi_max <= 2.0 * PI;
        if !ok {
            return None;
        }
        let tol = 1e-4;
        let circular = (et.length() - r).abs() < tol * r
            && es.dot(et).abs() < tol * r * r
            && es.dot(ea).abs() < tol * r * h
            && et.dot(ea).abs() < tol * r * h;
        if !circular {
            return None;
        }
        let n = ea / h;
        let s = (es - es.dot(n) * n).normalize();
        let t = (et - et.dot(n) * n - et.dot(s) * s).normalize();
        Some(Self {
            base,
            frame: Frame { s, t, n },
            radius: r,
            height: h,
            phi_max,
            m: [
                Vec3A::new(s.x, t.x, n.x),
                Vec3A::new(s.y, t.y, n.y),
                Vec3A::new(s.z, t.z, n.z),
            ],
        })
    }

    /// M·v = (s·v, t·v, n·v), as a sum of the columns.
    #[inline(always)]
    fn local(&self, v: Vec3A) -> Vec3A {
        self.m[0] * v.x + self.m[1] * v.y + self.m[2] * v.z
    }

    /// Whether the root `t` of the ray (f, d) in the local frame lies in (0, t_max) and on
    /// the cylinder: 0 ≤ z ≤ h and, for a partial cylinder, φ ≤ φ_max.
    #[inline(always)]
    fn on_surface(&self, f: Vec3A, d: Vec3A, t: f32, t_max: f32) -> bool {
        if !(t > 0.0 && t < t_max) {
            return false;
        }
        let z = f.z + t * d.z;
        if !(0.0..=self.height).contains(&z) {
            return false;
        }
        self.phi_max >= 2.0 * PI || angle(f.y + t * d.y, f.x + t * d.x) <= self.phi_max
    }

    /// The ray in the local frame and its two roots t0 ≤ t1 on the infinite cylinder. A ray
    /// parallel to the axis (A = 0) has none: the discriminant is NaN, and rejected.
    #[inline(always)]
    fn roots(&self, ray: &Ray) -> Option<(Vec3A, Vec3A, f32, f32)> {
        let f = self.local(ray.o - self.base);
        let d = self.local(ray.d);
        let r2 = self.radius * self.radius;
        let a = d.x * d.x + d.y * d.y;
        let b = f.x * d.x + f.y * d.y;
        let c = f.x * f.x + f.y * f.y - r2;
        let k = b / a;
        let (vx, vy) = (f.x - k * d.x, f.y - k * d.y);
        let disc = a * (r2 - (vx * vx + vy * vy));
        if disc.is_nan() || disc < 0.0 {
            return None;
        }
        let root = disc.sqrt();
        let q = if b < 0.0 { -(b - root) } else { -(b + root) };
        if q == 0.0 {
            return None;
        }
        let (mut t0, mut t1) = (q / a, c / q);
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        Some((f, d, t0, t1))
    }

    /// The nearest root on the surface (see the module documentation). A ray parallel to the
    /// axis (A = 0) misses. The returned uv are unused (zero).
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        let (f, d, t0, t1) = self.roots(ray)?;
        if self.on_surface(f, d, t0, t_max) {
            return Some((t0, Vec2::ZERO));
        }
        self.on_surface(f, d, t1, t_max).then_some((t1, Vec2::ZERO))
    }

    /// Both roots on the surface with 0 < t < t_max, nearest first (for opacity masks, which
    /// may reject the first).
    pub fn hits(&self, ray: &Ray, t_max: f32) -> [Option<f32>; 2] {
        match self.roots(ray) {
            Some((f, d, t0, t1)) => [
                self.on_surface(f, d, t0, t_max).then_some(t0),
                self.on_surface(f, d, t1, t_max).then_some(t1),
            ],
            None => [None; 2],
        }
    }

    /// The hit point reprojected onto the cylinder (x, y scaled to radius r, pbrt-v4 §6.8.5),
    /// its error bound, the outward normal and pbrt's parameterisation (φ/φ_max, z/h).
    ///
    /// Error bound: the reprojected local (x, y) is within γ(3)·|(x, y)| of the circle; the
    /// world point base + x·s + y·t + z·n is a sum of four terms with one product each, within
    /// γ(6)·(|base| + |x·s| + |y·t| + |z·n|) (as the rectangle's); the first propagates
    /// through the orthonormal frame as γ(3)·(|x·s| + |y·t|).
    pub fn geometry(&self, ray: &Ray, t: f32) -> Geometry {
        let f = self.local(ray.o - self.base);
        let d = self.local(ray.d);
        let (mut x, mut y) = (f.x + t * d.x, f.y + t * d.y);
        let z = (f.z + t * d.z).clamp(0.0, self.height);
        let len = (x * x + y * y).sqrt();
        if len > 0.0 {
            let k = self.radius / len;
            x *= k;
            y *= k;
        } else {
            (x, y) = (self.radius, 0.0);
        }
        let (ps, pt, pn) = (x * self.frame.s, y * self.frame.t, z * self.frame.n);
        let p = self.base + ps + pt + pn;
        let p_err = gamma(6) * (self.base.abs() + ps.abs() + pt.abs() + pn.abs()) + gamma(3) * (ps.abs() + pt.abs());
        let n = ((ps + pt) / self.radius).normalize();
        let u = (angle(y, x) / self.phi_max).clamp(0.0, 1.0);
        Geometry {
            p,
            p_err,
            n,
            ns: n,
            uv: Vec2::new(u, z / self.height),
        }
    }

    /// The point at surface coordinates (u, v) = (φ/φ_max, z/h) and the outward normal there:
    /// for sampling and for cutting the cylinder into patches.
    pub fn point(&self, u: f32, v: f32) -> (Vec3A, Vec3A) {
        let (sin, cos) = (u * self.phi_max).sin_cos();
        let n = cos * self.frame.s + sin * self.frame.t;
        (self.base + self.radius * n + (v * self.height) * self.frame.n, n)
    }

    /// Bounding box of the two end circles: a circle of radius r around the unit axis â
    /// reaches r·√(1 − âᵢ²) from its centre along world axis i.
    pub fn bounds(&self) -> Aabb {
        let a = self.frame.n;
        let e = self.radius * (Vec3A::ONE - a * a).max(Vec3A::ZERO).sqrt();
        let top = self.base + self.height * a;
        Aabb::from_points(self.base - e, self.base + e).union(&Aabb::from_points(top - e, top + e))
    }

    /// φ_max · r · h.
    pub fn area(&self) -> f32 {
        self.phi_max * self.radius * self.height
    }

    /// A point distributed uniformly by area: φ = u₀·φ_max, z = u₁·h (the lateral surface
    /// unrolls to a φ_max·r × h rectangle); density 1/area.
    pub fn sample_area(&self, u: Vec2) -> AreaSample {
        let (p, n) = self.point(u.x, u.y);
        AreaSample {
            p,
            n,
            pdf_area: 1.0 / self.area(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{offset_ray_origin, Affine3A};
    use crate::sampling::{square_to_uniform_sphere, Rng};
    use glam::Vec3;

    /// Radius 1 around the z axis from z = 0 to 2.
    fn upright() -> Cylinder {
        Cylinder::new(
            &Transform::IDENTITY,
            Vec3A::ZERO,
            Vec3A::new(0.0, 0.0, 2.0),
            1.0,
            2.0 * PI,
        )
        .unwrap()
    }

    /// Tilted, moved far from the origin and scaled uniformly and along its axis.
    fn placed(phi_max: f32) -> Cylinder {
        let t = Transform::new(
            Affine3A::from_translation(Vec3::new(30.0, -12.0, 55.0))
                * Affine3A::from_rotation_y(0.6)
                * Affine3A::from_rotation_x(-1.1)
                * Affine3A::from_scale(Vec3::new(0.7, 0.7, 2.5)),
        )
        .unwrap();
        Cylinder::new(&t, Vec3A::new(0.1, 0.2, -0.5), Vec3A::new(0.1, 0.2, 0.7), 0.8, phi_max).unwrap()
    }

    #[test]
    fn hits_from_outside_and_inside() {
        let c = upright();
        let r = Ray::new(Vec3A::new(-5.0, 0.0, 1.0), Vec3A::X);
        let (t, _) = c.intersect(&r, f32::INFINITY).unwrap();
        assert!((t - 4.0).abs() < 1e-5);
        let g = c.geometry(&r, t);
        assert!((g.p - Vec3A::new(-1.0, 0.0, 1.0)).length() < 1e-6);
        assert!((g.n + Vec3A::X).length() < 1e-6, "outward, towards the ray: {}", g.n);
        assert!(
            (g.uv - Vec2::new(0.5, 0.5)).length() < 1e-6,
            "φ = 180°, z = 1: {}",
            g.uv
        );
        // From the axis: the far wall, normal facing away from the ray.
        let r = Ray::new(Vec3A::new(0.0, 0.0, 0.5), Vec3A::new(0.0, 1.0, 0.0));
        let (t, _) = c.intersect(&r, f32::INFINITY).unwrap();
        assert!((t - 1.0).abs() < 1e-6);
        let g = c.geometry(&r, t);
        assert!(g.n.dot(r.d) > 0.99 && (g.uv.x - 0.25).abs() < 1e-6);
        // Through the open top, down and out of the wall: the inside.
        let r = Ray::new(Vec3A::new(0.0, 0.0, 3.0), Vec3A::new(1.0, 0.0, -2.0).normalize());
        let (t, _) = c.intersect(&r, f32::INFINITY).unwrap();
        let g = c.geometry(&r, t);
        assert!((g.p - Vec3A::new(1.0, 0.0, 1.0)).length() < 1e-5, "{}", g.p);
        assert!(g.n.dot(r.d) > 0.0, "hit from inside");
    }

    #[test]
    fn misses_grazing_and_parallel_rays() {
        let c = upright();
        // Beside it, above it, below it, behind the ray, beyond t_max.
        assert!(c
            .intersect(&Ray::new(Vec3A::new(-5.0, 1.5, 1.0), Vec3A::X), f32::INFINITY)
            .is_none());
        assert!(c
            .intersect(&Ray::new(Vec3A::new(-5.0, 0.0, 2.5), Vec3A::X), f32::INFINITY)
            .is_none());
        assert!(c
            .intersect(&Ray::new(Vec3A::new(-5.0, 0.0, -0.1), Vec3A::X), f32::INFINITY)
            .is_none());
        assert!(c
            .intersect(&Ray::new(Vec3A::new(-5.0, 0.0, 1.0), -Vec3A::X), f32::INFINITY)
            .is_none());
        assert!(c
            .intersect(&Ray::new(Vec3A::new(-5.0, 0.0, 1.0), Vec3A::X), 3.9)
            .is_none());
        // Parallel to the axis, inside, outside and in the wall: no hit (no caps).
        for x in [0.0, 0.5, 1.0, 1.5] {
            assert!(c
                .intersect(&Ray::new(Vec3A::new(x, 0.0, -1.0), Vec3A::Z), f32::INFINITY)
                .is_none());
        }
        // Tangent: the double root at y = 1.
        let (t, _) = c
            .intersect(&Ray::new(Vec3A::new(-5.0, 1.0, 1.0), Vec3A::X), f32::INFINITY)
            .unwrap();
        assert!((t - 5.0).abs() < 1e-2);
        // Grazing: nearly parallel to the axis, entering through the bottom end, reaching the
        // wall (x = 1) after 1 in z.
        let d = Vec3A::new(1e-3, 0.0, 1.0).normalize();
        let r = Ray::new(Vec3A::new(0.999, 0.0, -0.5), d);
        let (t, _) = c.intersect(&r, f32::INFINITY).unwrap();
        let g = c.geometry(&r, t);
        assert!((g.p.z - 0.5).abs() < 1e-3 && g.n.dot(d) > 0.0, "{}", g.p);
    }

    #[test]
    fn partial_cylinder_is_open_on_the_gap() {
        // φ_max = 90°: the quarter in x, y > 0.
        let c = Cylinder::new(&Transform::IDENTITY, Vec3A::ZERO, Vec3A::Z, 1.0, 0.5 * PI).unwrap();
        // Along −x at y = 0.5: the near root (x = +0.87) is in the quarter.
        let r = Ray::new(Vec3A::new(5.0, 0.5, 0.5), -Vec3A::X);
        let (t, _) = c.intersect(&r, f32::INFINITY).unwrap();
        assert!((r.at(t).x - 0.75f32.sqrt()).abs() < 1e-5);
        // Along +x: the near root (x = −0.87) is in the gap, so the far one (inside) is hit.
        let r = Ray::new(Vec3A::new(-5.0, 0.5, 0.5), Vec3A::X);
        let (t, _) = c.intersect(&r, f32::INFINITY).unwrap();
        let g = c.geometry(&r, t);
        assert!((g.p.x - 0.75f32.sqrt()).abs() < 1e-5 && g.n.dot(r.d) > 0.0);
        assert!((g.uv.x - 1.0 / 3.0).abs() < 1e-5, "φ = 30° of 90°: {}", g.uv);
        // At y = −0.5 both roots are in the gap.
        assert!(c
            .intersect(&Ray::new(Vec3A::new(-5.0, -0.5, 0.5), Vec3A::X), f32::INFINITY)
            .is_none());
        assert!((c.area() - 0.5 * PI).abs() < 1e-6);
    }

    #[test]
    fn mitsuba_frame_and_transforms() {
        // p0 → p1 along +z: φ from +x (pbrt's convention too).
        let c = Cylinder::new(&Transform::IDENTITY, Vec3A::ZERO, Vec3A::Z, 2.0, 2.0 * PI).unwrap();
        assert!((c.frame.s - Vec3A::X).length() < 1e-6 && (c.frame.t - Vec3A::Y).length() < 1e-6);
        assert!((c.area() - 4.0 * PI).abs() < 1e-5);
        // A uniform scale and a scale along the axis keep it circular; across it, not.
        let s = |v: Vec3| Transform::new(Affine3A::from_scale(v)).unwrap();
        let c = Cylinder::new(&s(Vec3::new(2.0, 2.0, 5.0)), Vec3A::ZERO, Vec3A::Z, 1.0, PI).unwrap();
        assert!((c.radius - 2.0).abs() < 1e-6 && (c.height - 5.0).abs() < 1e-6);
        assert!(Cylinder::new(&s(Vec3::new(2.0, 1.0, 1.0)), Vec3A::ZERO, Vec3A::Z, 1.0, PI).is_none());
        // The same scale is fine for a cylinder along x (it is then along the axis).
        assert!(Cylinder::new(&s(Vec3::new(2.0, 1.0, 1.0)), Vec3A::ZERO, Vec3A::X, 1.0, PI).is_some());
        let shear = Transform::new(Affine3A::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0, 0.0,
        ]))
        .unwrap();
        assert!(Cylinder::new(&shear, Vec3A::ZERO, Vec3A::Z, 1.0, PI).is_none());
        // A mirror keeps the normal outwards.
        let c = Cylinder::new(&s(Vec3::new(-1.0, 1.0, 1.0)), Vec3A::ZERO, Vec3A::Z, 1.0, 2.0 * PI).unwrap();
        let r = Ray::new(Vec3A::new(-5.0, 0.0, 0.5), Vec3A::X);
        let (t, _) = c.intersect(&r, f32::INFINITY).unwrap();
        assert!(c.geometry(&r, t).n.dot(r.d) < 0.0);
        // Degenerate.
        assert!(Cylinder::new(&Transform::IDENTITY, Vec3A::Z, Vec3A::Z, 1.0, PI).is_none());
        assert!(Cylinder::new(&Transform::IDENTITY, Vec3A::ZERO, Vec3A::Z, 1.0, 0.0).is_none());
    }

    #[test]
    fn samples_lie_on_it_with_a_pdf_that_integrates_to_one() {
        let c = placed(1.4 * PI);
        let b = c.bounds();
        let b = Aabb::from_points(b.min - Vec3A::splat(1e-4), b.max + Vec3A::splat(1e-4));
        let mut rng = Rng::new(1, 4);
        // ∫ pdf dA over the surface, as a Riemann sum over the (φ, z) grid: the cell area is
        // r·dφ·dz (the Jacobian of the unrolled rectangle), computed here from the points.
        let n = 400;
        let mut integral = 0.0f64;
        for j in 0..n {
            for i in 0..n {
                let (u, v) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let du = 1.0 / n as f32;
                let (p, _) = c.point(u, v);
                let pu = c.point(u + 0.5 * du, v).0 - c.point(u - 0.5 * du, v).0;
                let pv = c.point(u, v + 0.5 * du).0 - c.point(u, v - 0.5 * du).0;
                let s = c.sample_area(Vec2::new(u, v));
                assert!((s.p - p).length() < 1e-6);
                integral += (s.pdf_area * pu.cross(pv).length()) as f64;
            }
        }
        assert!((integral - 1.0).abs() < 1e-3, "∫ pdf dA = {integral}");
        for _ in 0..2000 {
            let s = c.sample_area(rng.uniform2());
            assert!(b.min.cmple(s.p).all() && s.p.cmple(b.max).all());
            let ray = Ray::new(s.p + 0.5 * s.n, -s.n);
            let (t, _) = c.intersect(&ray, f32::INFINITY).expect("a ray at a sample hits it");
            let g = c.geometry(&ray, t);
            assert!((g.p - s.p).length() < 1e-4 && (g.n - s.n).length() < 1e-3);
            assert!((0.0..=1.0).contains(&g.uv.x) && (0.0..=1.0).contains(&g.uv.y));
        }
    }

    /// Random rays through random points of the surface, from outside and inside: a spawned
    /// ray (offset by the hit's error bound to the side it leaves on) never hits the same
    /// point again. Leaving inwards it may hit the far wall, which is a legitimate hit at a
    /// distance of the order of the radius, never near zero.
    #[test]
    fn spawned_rays_do_not_self_intersect() {
        for c in [placed(2.0 * PI), placed(1.4 * PI), upright()] {
            let mut rng = Rng::new(11, 3);
            let mut tested = 0;
            for _ in 0..20_000 {
                let (target, _) = c.point(rng.uniform(), rng.uniform());
                let dir = square_to_uniform_sphere(rng.uniform2());
                let ray = Ray::new(target - 0.3 * c.radius * dir, dir);
                let Some((t, _)) = c.intersect(&ray, f32::INFINITY) else {
                    continue;
                };
                let g = c.geometry(&ray, t);
                let w = square_to_uniform_sphere(rng.uniform2());
                let o = offset_ray_origin(g.p, g.p_err, g.n, w);
                if let Some((t2, _)) = c.intersect(&Ray::new(o, w), f32::INFINITY) {
                    // The chord to the far wall: t = −2r(n·w)/|w_⊥|², w_⊥ = w − (w·a)a.
                    let (wn, wa) = (w.dot(g.n) as f64, w.dot(c.frame.n) as f64);
                    let chord = -2.0 * c.radius as f64 * wn / (1.0 - wa * wa);
                    if chord < 1e-4 * c.radius as f64 {
                        continue; // Grazing so closely that the far wall is within rounding.
                    }
                    assert!(
                        wn < 0.0 && (t2 as f64) > 0.5 * chord,
                        "re-hit at t = {t2} (chord {chord}) from {} along {w} (n {})",
                        g.p,
                        g.n
                    );
                }
                tested += 1;
            }
            assert!(tested > 10_000, "{tested}");
        }
    }
}
