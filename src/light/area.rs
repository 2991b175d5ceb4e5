//! Area lights: emissive primitives sampled by solid angle (spheres) or by area (others).

use super::LightSample;
use crate::math::{Frame, Vec2, Vec3A};
use crate::sampling::{square_to_cone, square_to_cone_pdf};
use crate::shape::Shape;
use crate::spectrum::Spectrum;

/// The emitter on primitive `prim`, with constant radiance `emission` (W/(m²·sr)) leaving the
/// side its normal faces, or both sides when `two_sided`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AreaLight {
    /// Index of the emissive primitive in the scene.
    pub prim: u32,
    /// Emitted radiance Le.
    pub emission: Spectrum,
    /// Emit from both sides.
    pub two_sided: bool,
}

impl AreaLight {
    /// Radiance leaving a point with normal `n` in direction `w`.
    #[inline]
    pub fn le(&self, n: Vec3A, w: Vec3A) -> Spectrum {
        if self.two_sided || n.dot(w) > 0.0 {
            self.emission
        } else {
            Spectrum::ZERO
        }
    }

    /// A direction towards the emitter. Spheres seen from outside are sampled uniformly
    /// inside the cone they subtend (pdf 1/(2π(1 − cos θmax)), pbrt-v4 §6.2.4); other shapes
    /// uniformly by area, converted to solid angle by pdf_ω = pdf_A · r² / |cos θ_light|.
    pub fn sample_li(&self, shape: &Shape, p: Vec3A, u: Vec2) -> Option<LightSample> {
        if let Shape::Sphere(s) = shape {
            let to_c = s.center - p;
            let dc2 = to_c.length_squared();
            let r2 = s.radius * s.radius;
            if dc2 > r2 * 1.0001 {
                let dc = dc2.sqrt();
                let sin2_max = r2 / dc2;
                let cos_max = (1.0 - sin2_max).max(0.0).sqrt();
                let frame = Frame::from_normal(to_c / dc);
                let wi = frame.to_world(square_to_cone(u, cos_max));
                // The point on the sphere along wi (nearest root; tangent rays clamp to it).
                let b = to_c.dot(wi);
                let disc = (r2 - (dc2 - b * b)).max(0.0);
                let dist = b - disc.sqrt();
                let n = (p + dist * wi - s.center).normalize();
                let li = self.le(n, -wi);
                if li.is_black() {
                    return None;
                }
                return Some(LightSample {
                    wi,
                    dist,
                    li,
                    pdf: square_to_cone_pdf(cos_max),
                    is_delta: false,
                });
            }
        }
        let a = shape.sample_area(u)?;
        let d = a.p - p;
        let dist2 = d.length_squared();
        if dist2 == 0.0 {
            return None;
        }
        let dist = dist2.sqrt();
        let wi = d / dist;
        let cos_l = a.n.dot(-wi).abs();
        if cos_l == 0.0 {
            return None;
        }
        let li = self.le(a.n, -wi);
        if li.is_black() {
            return None;
        }
        Some(LightSample {
            wi,
            dist,
            li,
            pdf: a.pdf_area * dist2 / cos_l,
            is_delta: false,
        })
    }
}

impl AreaLight {
    /// The density `sample_li` gives to the direction from `p` to the point `pl` (normal `nl`)
    /// of the emitter: the cone density for spheres seen from outside, else the area density
    /// converted to solid angle, pdf_A · r² / |cos θ_light|.
    pub fn pdf_li(&self, shape: &Shape, p: Vec3A, pl: Vec3A, nl: Vec3A) -> f32 {
        if let Shape::Sphere(s) = shape {
            let dc2 = (s.center - p).length_squared();
            let r2 = s.radius * s.radius;
            if dc2 > r2 * 1.0001 {
                let cos_max = (1.0 - r2 / dc2).max(0.0).sqrt();
                return square_to_cone_pdf(cos_max);
            }
        }
        let d = pl - p;
        let dist2 = d.length_squared();
        let cos_l = nl.dot(d).abs() / dist2.sqrt();
        if cos_l == 0.0 || dist2 == 0.0 {
            return 0.0;
        }
        let area = shape.area();
        if area.is_nan() || area <= 0.0 || !area.is_finite() {
            return 0.0;
        }
        dist2 / (cos_l * area)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;
    use crate::shape::{Rectangle, Sphere};

    /// Irradiance E = ∫ L cos θ dω at a point estimated by light sampling, with its standard
    /// error, for a Lambertian emitter of radiance 1.
    fn irradiance(shape: &Shape, p: Vec3A, n: Vec3A) -> (f64, f64) {
        let light = AreaLight {
            prim: 0,
            emission: Spectrum::ONE,
            two_sided: false,
        };
        let mut rng = Rng::new(17, 1);
        let count = 200_000;
        let (mut s, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..count {
            if let Some(ls) = light.sample_li(shape, p, rng.uniform2()) {
                let v = (ls.li.0.x * ls.wi.dot(n).max(0.0) / ls.pdf) as f64;
                s += v;
                s2 += v * v;
            }
        }
        let m = s / count as f64;
        (m, ((s2 / count as f64 - m * m) / count as f64).sqrt())
    }

    #[test]
    fn sphere_light_gives_analytic_irradiance() {
        // A sphere of radiance 1 seen at distance d on the axis: E = π sin²θmax = π r²/d².
        let s = Shape::Sphere(Sphere {
            center: Vec3A::new(0.0, 0.0, 3.0),
            radius: 1.0,
        });
        let (e, se) = irradiance(&s, Vec3A::ZERO, Vec3A::Z);
        let exact = std::f64::consts::PI / 9.0;
        assert!((e - exact).abs() < 5.0 * se + 1e-4, "{e} ± {se} vs {exact}");
    }

    #[test]
    fn rectangle_light_gives_analytic_irradiance() {
        // A square [-1,1]² at height h facing down, seen from the point below its centre: four
        // corner-aligned 1×1 rectangles, each with the differential-area-to-parallel-rectangle
        // form factor F = 1/(2π)·[A/√(1+A²)·atan(B/√(1+A²)) + B/√(1+B²)·atan(A/√(1+B²))],
        // A = x/h, B = y/h, and E = π·L·F.
        let h = 1.5f32;
        let rect = Rectangle::from_edges(Vec3A::new(0.0, 0.0, h), Vec3A::X, Vec3A::Y, -Vec3A::Z).unwrap();
        let (e, se) = irradiance(&Shape::Rectangle(rect), Vec3A::ZERO, Vec3A::Z);
        let corner = |x: f64, y: f64, h: f64| {
            let a = x / (x * x + h * h).sqrt();
            let b = y / (y * y + h * h).sqrt();
            0.5 * (a * (y / (x * x + h * h).sqrt()).atan() + b * (x / (y * y + h * h).sqrt()).atan())
        };
        let exact = 4.0 * corner(1.0, 1.0, h as f64);
        assert!((e - exact).abs() < 5.0 * se + 1e-4, "{e} ± {se} vs {exact}");
        // Behind a one-sided emitter nothing arrives.
        let (e, _) = irradiance(&Shape::Rectangle(rect), Vec3A::new(0.0, 0.0, 3.0), -Vec3A::Z);
        assert_eq!(e, 0.0);
    }
}
