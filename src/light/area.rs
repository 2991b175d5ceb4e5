//! Area lights: emissive primitives sampled by solid angle (spheres, rectangles) or by area
//! (others).

use super::LightSample;
use crate::math::{Frame, Vec2, Vec3A};
use crate::sampling::{square_to_cone, square_to_cone_pdf, SphericalRectangle};
use crate::shape::Shape;
use crate::spectrum::{EmissionSpectrum, Spectrum, Wavelengths};

/// The emitter on primitive `prim`, with constant radiance `emission` (W/(m²·sr)) leaving the
/// side its normal faces, or both sides when `two_sided`.
#[derive(Clone, Debug, PartialEq)]
pub struct AreaLight {
    /// Index of the emissive primitive in the scene.
    pub prim: u32,
    /// Emitted radiance Le (linear RGB; for a spectral emitter, its colour).
    pub emission: Spectrum,
    /// Its spectrum, for spectral renders.
    pub spectrum: EmissionSpectrum,
    /// Emit from both sides.
    pub two_sided: bool,
}

impl AreaLight {
    /// False when no point of the emitter `shape` can receive its light directly: planar
    /// emitters (rectangles, triangles, disks) and one-sided spheres and cylinders (they emit outwards, and
    /// neither the outside nor the inside of a sphere sees the outer face of another of its
    /// points). Light sampling from the emitter's own surface is then skipped: from a point on
    /// the emitter, rounding can put the point a hair in front of its own plane, where a
    /// sample would find light at grazing angles that is not there.
    #[inline]
    pub fn lights_itself(&self, shape: &Shape) -> bool {
        match shape {
            Shape::Rectangle(_) | Shape::Triangle(_) | Shape::Disk(_) => false,
            // A cylinder's chords run inside it, where only the back of its outer face shows.
            Shape::Sphere(_) | Shape::Cylinder(_) => self.two_sided,
            _ => true,
        }
    }

    /// Radiance leaving a point with normal `n` in direction `w`.
    #[inline]
    pub fn le(&self, n: Vec3A, w: Vec3A, wl: &Wavelengths) -> Spectrum {
        if self.two_sided || n.dot(w) > 0.0 {
            wl.emission(self.emission, &self.spectrum)
        } else {
            Spectrum::ZERO
        }
    }

    /// The sample of direction `wi` reaching the light at `dist` where its normal is `n`, drawn
    /// with solid-angle density `pdf`; `None` where the light does not emit towards the point.
    #[inline]
    fn solid_angle_sample(&self, n: Vec3A, wi: Vec3A, dist: f32, pdf: f32, wl: &Wavelengths) -> Option<LightSample> {
        let li = self.le(n, -wi, wl);
        if li.is_black() {
            return None;
        }
        Some(LightSample {
            wi,
            dist,
            li,
            pdf,
            is_delta: false,
            n,
        })
    }

    /// A direction towards the emitter. Spheres seen from outside are sampled uniformly
    /// inside the cone they subtend (pdf 1/(2π(1 − cos θmax)), pbrt-v4 §6.2.4); rectangles
    /// uniformly in the solid angle they subtend (pdf 1/Ω, Ureña et al. 2013) where
    /// `spherical_rectangle` allows it; other shapes uniformly by area, converted to solid
    /// angle by pdf_ω = pdf_A · r² / |cos θ_light|.
    #[inline]
    pub fn sample_li(&self, shape: &Shape, p: Vec3A, u: Vec2, wl: &Wavelengths) -> Option<LightSample> {
        if let Shape::Rectangle(r) = shape {
            // The back of a one-sided emitter sends nothing: no need to sample it.
            if !self.two_sided && r.n.dot(p - r.center) <= 0.0 {
                return None;
            }
            if let Some(sr) = spherical_rectangle(r, p) {
                let d = sr.sample(u) - p;
                let dist = d.length();
                if dist.is_nan() || dist <= 0.0 {
                    return None;
                }
                let wi = d / dist;
                return self.solid_angle_sample(r.n, wi, dist, 1.0 / sr.solid_angle, wl);
            }
        }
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
                return self.solid_angle_sample(n, wi, dist, square_to_cone_pdf(cos_max), wl);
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
        self.solid_angle_sample(a.n, wi, dist, a.pdf_area * dist2 / cos_l, wl)
    }
}

impl AreaLight {
    /// The density `sample_li` gives to the direction from `p` to the point `pl` (normal `nl`)
    /// of the emitter: the cone density for spheres seen from outside, else the area density
    /// converted to solid angle, pdf_A · r² / |cos θ_light|.
    pub fn pdf_li(&self, shape: &Shape, p: Vec3A, pl: Vec3A, nl: Vec3A) -> f32 {
        if let Shape::Rectangle(r) = shape {
            if let Some(sr) = spherical_rectangle(r, p) {
                return 1.0 / sr.solid_angle;
            }
        }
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

/// Smallest solid angle (sr) sampled as a spherical rectangle: below it, Ω = Σγᵢ − 2π loses
/// its digits to cancellation in f32 (about 5·10⁻⁷ absolute), while the light is then so
/// small or far that area sampling has almost no variance left to remove.
pub const MIN_SPHERICAL_SOLID_ANGLE: f32 = 1e-3;

/// A rectangle is sampled by solid angle from points where its half-diagonal is at least
/// √`CLOSE` = ½ of the distance to its centre; farther away, r² and the emitter's cosine
/// vary little across it and area sampling is cheaper. Measured on the Cornell box, where
/// every lit point is farther than that: solid-angle sampling everywhere lowered the 64-spp
/// RMSE by 1.8 % but cost 35 % more time (about 110 ns per light sample, four acos and a
/// sincos), a net loss at equal time.
pub const CLOSE: f32 = 0.25;

/// The spherical rectangle of `r` seen from `p`, when `p` is close to it (see [`CLOSE`]), `r`'s
/// edges are perpendicular (a true rectangle, not a sheared parallelogram) and it subtends at
/// least [`MIN_SPHERICAL_SOLID_ANGLE`]. `sample_li` and `pdf_li` both decide by this one test,
/// so the pdf always matches the strategy that sampled.
#[inline]
pub fn spherical_rectangle(r: &crate::shape::Rectangle, p: Vec3A) -> Option<SphericalRectangle> {
    let (ex2, ey2) = (r.ex.length_squared(), r.ey.length_squared());
    if ex2 + ey2 < CLOSE * (p - r.center).length_squared() {
        return None;
    }
    if r.ex.dot(r.ey).abs() > 1e-5 * ex2.max(ey2) {
        return None;
    }
    let sr = SphericalRectangle::new(p, r.center - r.ex - r.ey, 2.0 * r.ex, 2.0 * r.ey)?;
    (sr.solid_angle >= MIN_SPHERICAL_SOLID_ANGLE).then_some(sr)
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
            spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
            two_sided: false,
        };
        let mut rng = Rng::new(17, 1);
        let count = 200_000;
        let (mut s, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..count {
            if let Some(ls) = light.sample_li(shape, p, rng.uniform2(), &Wavelengths::Rgb) {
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
        // h = 0.3 and 1.5 are sampled by solid angle, h = 4 by area (see CLOSE).
        let corner = |x: f64, y: f64, h: f64| {
            let a = x / (x * x + h * h).sqrt();
            let b = y / (y * y + h * h).sqrt();
            0.5 * (a * (y / (x * x + h * h).sqrt()).atan() + b * (x / (y * y + h * h).sqrt()).atan())
        };
        for h in [0.3f32, 1.5, 4.0] {
            let rect = Rectangle::from_edges(Vec3A::new(0.0, 0.0, h), Vec3A::X, Vec3A::Y, -Vec3A::Z).unwrap();
            assert_eq!(spherical_rectangle(&rect, Vec3A::ZERO).is_some(), h < 3.0);
            let (e, se) = irradiance(&Shape::Rectangle(rect), Vec3A::ZERO, Vec3A::Z);
            let exact = 4.0 * corner(1.0, 1.0, h as f64);
            assert!((e - exact).abs() < 5.0 * se + 1e-4, "h = {h}: {e} ± {se} vs {exact}");
        }
        let h = 1.5f32;
        let rect = Rectangle::from_edges(Vec3A::new(0.0, 0.0, h), Vec3A::X, Vec3A::Y, -Vec3A::Z).unwrap();
        // Behind a one-sided emitter nothing arrives.
        let (e, _) = irradiance(&Shape::Rectangle(rect), Vec3A::new(0.0, 0.0, 3.0), -Vec3A::Z);
        assert_eq!(e, 0.0);
    }

    #[test]
    fn rectangle_pdf_li_matches_the_sampled_pdf() {
        // For MIS, pdf_li at the sampled point must be the density sample_li reported, on both
        // sides of the solid-angle/area switch and for a sheared parallelogram (area only).
        let light = AreaLight {
            prim: 0,
            emission: Spectrum::ONE,
            spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
            two_sided: true,
        };
        let square =
            Rectangle::from_edges(Vec3A::new(0.0, 0.0, 1.0), Vec3A::X * 0.5, Vec3A::Y * 0.4, -Vec3A::Z).unwrap();
        let sheared = Rectangle::from_edges(
            Vec3A::new(0.0, 0.0, 1.0),
            Vec3A::X * 0.5,
            Vec3A::new(0.3, 0.4, 0.0),
            -Vec3A::Z,
        )
        .unwrap();
        let mut rng = Rng::new(3, 4);
        for rect in [square, sheared] {
            let shape = Shape::Rectangle(rect);
            for p in [
                Vec3A::new(0.1, 0.0, 0.2),
                Vec3A::new(0.9, -0.3, 0.6),
                Vec3A::new(0.0, 0.0, 1.4),
                Vec3A::new(2.0, 1.0, -3.0),
            ] {
                for _ in 0..200 {
                    let ls = light.sample_li(&shape, p, rng.uniform2(), &Wavelengths::Rgb).unwrap();
                    let pl = p + ls.wi * ls.dist;
                    let pdf = light.pdf_li(&shape, p, pl, rect.n);
                    assert!((pdf - ls.pdf).abs() <= 2e-3 * ls.pdf, "{p:?}: {pdf} vs {}", ls.pdf);
                    assert!(rect.n.dot(pl - rect.center).abs() < 1e-4, "on the light's plane");
                }
            }
        }
    }
}
