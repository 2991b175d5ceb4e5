//! Energy-normalised (modified) Phong: f = k_d/π + k_s·(n+2)/(2π)·cos^n α
//! (Lafortune & Willems 1994, "Using the modified Phong reflectance model for physically
//! based rendering"), where α is the angle between wi and the mirror direction of wo.

use super::same_hemisphere;
use crate::math::{Vec3A, INV_PI};
use crate::spectrum::Spectrum;

/// Modified Phong BRDF. With k_d + k_s ≤ 1 per channel (checked when a scene is loaded) it
/// never reflects more energy than it receives. Reflects on both sides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phong {
    /// Diffuse coefficient k_d.
    pub diffuse: Spectrum,
    /// Specular coefficient k_s.
    pub specular: Spectrum,
    /// Phong exponent n (shininess).
    pub exponent: f32,
}

impl Phong {
    /// k_d/π + k_s·(n+2)/(2π)·max(0, cos α)^n on the side of wo, zero across the surface.
    #[inline]
    pub fn eval(&self, wo: Vec3A, wi: Vec3A) -> Spectrum {
        if !same_hemisphere(wo, wi) {
            return Spectrum::ZERO;
        }
        let r = Vec3A::new(-wo.x, -wo.y, wo.z);
        let cos_a = r.dot(wi).max(0.0);
        let lobe = (self.exponent + 2.0) * 0.5 * INV_PI * cos_a.powf(self.exponent);
        self.diffuse * INV_PI + self.specular * lobe
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{square_to_uniform_sphere, Rng};

    /// Directional albedo ∫ f cos θ dω by uniform sphere sampling, with its standard error.
    fn albedo(p: &Phong, wo: Vec3A) -> (f64, f64) {
        let mut rng = Rng::new(11, 3);
        let n = 400_000;
        let (mut s, mut s2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let wi = square_to_uniform_sphere(rng.uniform2());
            let v = (p.eval(wo, wi).0.x * wi.z.abs() * 4.0 * std::f32::consts::PI) as f64;
            s += v;
            s2 += v * v;
        }
        let mean = s / n as f64;
        (mean, ((s2 / n as f64 - mean * mean) / n as f64).sqrt())
    }

    #[test]
    fn normalised_lobe_conserves_energy() {
        // Pure specular lobe at normal incidence: ∫ (n+2)/2π cos^n α cos θ dω = 1 exactly
        // when the mirror direction is the normal.
        let p = Phong {
            diffuse: Spectrum::ZERO,
            specular: Spectrum::ONE,
            exponent: 20.0,
        };
        let (a, se) = albedo(&p, Vec3A::Z);
        assert!((a - 1.0).abs() < 5.0 * se + 1e-3, "albedo {a} ± {se}");
        // At oblique incidence part of the lobe falls below the horizon: less than 1.
        let wo = Vec3A::new(0.8, 0.0, 0.6);
        let (a, se) = albedo(&p, wo);
        assert!(a < 1.0 + 5.0 * se);
        // And from the back side it is the same as from the front.
        let back = Phong {
            diffuse: Spectrum::splat(0.5),
            specular: Spectrum::splat(0.4),
            exponent: 60.0,
        };
        let wi = Vec3A::new(-0.3, 0.1, 0.9).normalize();
        let f = back.eval(wo, wi).0.x;
        let fb = back.eval(-wo, -wi).0.x;
        assert!((f - fb).abs() < 1e-6 && f > 0.0);
        assert_eq!(back.eval(wo, -wi), Spectrum::ZERO);
    }
}
