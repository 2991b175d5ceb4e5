//! Energy-normalised (modified) Phong: f = k_d/π + k_s·(n+2)/(2π)·cos^n α
//! (Lafortune & Willems 1994, "Using the modified Phong reflectance model for physically
//! based rendering"), where α is the angle between wi and the mirror direction of wo.

use super::{same_hemisphere, BsdfSample};
use crate::math::{Frame, Vec2, Vec3A, INV_PI, PI};
use crate::sampling::square_to_cosine_hemisphere;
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

    /// Probability of sampling the glossy lobe rather than the diffuse one, ∝ their albedos.
    #[inline]
    fn specular_probability(&self) -> f32 {
        let (d, s) = (self.diffuse.average(), self.specular.average());
        if d + s > 0.0 {
            s / (d + s)
        } else {
            0.5
        }
    }

    /// Mixture pdf: (1 − p_s)·|cos θi|/π + p_s·(n+1)/(2π)·cos^n α.
    #[inline]
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        if !same_hemisphere(wo, wi) {
            return 0.0;
        }
        let ps = self.specular_probability();
        let r = Vec3A::new(-wo.x, -wo.y, wo.z);
        let cos_a = r.dot(wi).max(0.0);
        (1.0 - ps) * wi.z.abs() * INV_PI + ps * (self.exponent + 1.0) * 0.5 * INV_PI * cos_a.powf(self.exponent)
    }

    /// Picks the diffuse lobe (cosine sampling) or the glossy lobe (cos^n α around the mirror
    /// direction, cos α = u^(1/(n+1))) with `uc`, and weights by the mixture pdf.
    pub fn sample(&self, wo: Vec3A, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let ps = self.specular_probability();
        let wi = if uc < ps {
            let r = Vec3A::new(-wo.x, -wo.y, wo.z).normalize();
            let cos_a = u.x.powf(1.0 / (self.exponent + 1.0));
            let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
            let phi = 2.0 * PI * u.y;
            Frame::from_normal(r).to_world(Vec3A::new(sin_a * phi.cos(), sin_a * phi.sin(), cos_a))
        } else {
            let mut w = square_to_cosine_hemisphere(u);
            if wo.z < 0.0 {
                w.z = -w.z;
            }
            w
        };
        BsdfSample::smooth(wi, self.eval(wo, wi), self.pdf(wo, wi))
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
