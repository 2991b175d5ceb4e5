//! The GGX / Trowbridge–Reitz microfacet distribution (Walter et al. 2007) with Smith masking
//! and visible-normal sampling (Heitz 2018, "Sampling the GGX Distribution of Visible
//! Normals"), in the local frame (z = macro normal). α is the roughness as in Mitsuba.

use crate::math::{Vec2, Vec3A, PI};

/// Isotropic GGX distribution of roughness α.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    /// Roughness α (the distribution's width; 0 is a perfect mirror).
    pub alpha: f32,
}

/// Below this roughness a surface is treated as perfectly smooth (delta lobes).
pub const SMOOTH_ALPHA: f32 = 1e-3;

impl Ggx {
    /// D(m) = 1 / (π α² cos⁴θm (1 + tan²θm / α²)²) for m above the macro surface, 0 below.
    #[inline]
    pub fn d(&self, m: Vec3A) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let cos2 = m.z * m.z;
        let a2 = self.alpha * self.alpha;
        let tan2 = (1.0 - cos2).max(0.0) / cos2;
        let e = 1.0 + tan2 / a2;
        1.0 / (PI * a2 * cos2 * cos2 * e * e)
    }

    /// Smith Λ(w) = (−1 + √(1 + α² tan²θ)) / 2.
    #[inline]
    pub fn lambda(&self, w: Vec3A) -> f32 {
        let cos2 = w.z * w.z;
        if cos2 <= 0.0 {
            return f32::INFINITY;
        }
        let tan2 = (1.0 - cos2).max(0.0) / cos2;
        0.5 * (-1.0 + (1.0 + self.alpha * self.alpha * tan2).sqrt())
    }

    /// Masking G1(w) = 1 / (1 + Λ(w)).
    #[inline]
    pub fn g1(&self, w: Vec3A) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// Height-correlated masking-shadowing G(wo, wi) = 1 / (1 + Λ(wo) + Λ(wi)).
    #[inline]
    pub fn g(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// Density of visible normals seen from w: D_w(m) = G1(w)·max(0, w·m)·D(m)/|cos θw|.
    #[inline]
    pub fn d_visible(&self, w: Vec3A, m: Vec3A) -> f32 {
        let c = w.z.abs();
        if c == 0.0 {
            return 0.0;
        }
        self.g1(w) * w.dot(m).max(0.0) * self.d(m) / c
    }

    /// A visible normal from w (on w's side of the macro surface) for the uniform sample u.
    pub fn sample_visible(&self, w: Vec3A, u: Vec2) -> Vec3A {
        // Stretch to the hemisphere configuration, sample a disk section, unstretch.
        let mut wh = Vec3A::new(self.alpha * w.x, self.alpha * w.y, w.z).normalize();
        if wh.z < 0.0 {
            wh = -wh;
        }
        let t1 = if wh.z < 0.99999 {
            Vec3A::Z.cross(wh).normalize()
        } else {
            Vec3A::X
        };
        let t2 = wh.cross(t1);
        let r = u.x.sqrt();
        let phi = 2.0 * PI * u.y;
        let (mut px, py) = (r * phi.cos(), r * phi.sin());
        let h = (1.0 - px * px).max(0.0).sqrt();
        let s = 0.5 * (1.0 + wh.z);
        let py = (1.0 - s) * h + s * py;
        let pz = (1.0 - px * px - py * py).max(0.0).sqrt();
        if !px.is_finite() {
            px = 0.0;
        }
        let nh = px * t1 + py * t2 + pz * wh;
        Vec3A::new(self.alpha * nh.x, self.alpha * nh.y, nh.z.max(1e-6)).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{square_to_uniform_sphere, Rng};

    #[test]
    fn projected_area_is_one_and_visible_normals_integrate_to_one() {
        for alpha in [0.05f32, 0.3, 0.8] {
            let g = Ggx { alpha };
            let mut rng = Rng::new(3, alpha.to_bits() as u64);
            let n = 400_000;
            let wo = Vec3A::new(0.5, 0.1, 0.7).normalize();
            let (mut proj, mut vis) = (0.0f64, 0.0f64);
            for _ in 0..n {
                let m = square_to_uniform_sphere(rng.uniform2());
                let w = 4.0 * PI as f64;
                proj += (g.d(m) * m.z.max(0.0)) as f64 * w;
                vis += g.d_visible(wo, m) as f64 * w;
            }
            // ∫ D(m) cos θm dm = 1 and ∫ D_wo(m) dm = 1 (loose: the narrow lobes are noisy).
            let tol = if alpha < 0.1 { 0.2 } else { 0.03 };
            assert!(
                ((proj / n as f64) - 1.0).abs() < tol,
                "α {alpha}: ∫D cos = {}",
                proj / n as f64
            );
            assert!(
                ((vis / n as f64) - 1.0).abs() < tol,
                "α {alpha}: ∫D_wo = {}",
                vis / n as f64
            );
        }
    }
}
