//! Fresnel equations, Snell's law and the mirror reflection, in the local frame.

use crate::math::Vec3A;

/// Mirror direction of `w` about the normal `n`: 2(w·n)n − w.
#[inline]
pub fn reflect(w: Vec3A, n: Vec3A) -> Vec3A {
    2.0 * w.dot(n) * n - w
}

/// Refraction of `wi` (pointing away from the surface, on the side `n` points to) through an
/// interface with relative index `eta` = η_t/η_i, by Snell's law η_i sin θi = η_t sin θt.
/// Returns the transmitted direction (pointing away, on the other side), or `None` under
/// total internal reflection.
#[inline]
pub fn refract(wi: Vec3A, n: Vec3A, eta: f32) -> Option<Vec3A> {
    let cos_i = n.dot(wi);
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-wi / eta + (cos_i / eta - cos_t) * n)
}

/// Unpolarised Fresnel reflectance of a dielectric interface (exact equations, the mean of
/// the s and p polarisations). `cos_i` is the cosine on the incident side (negative means
/// the ray arrives from the other side, and `eta` is then inverted); `eta` = η_t/η_i seen
/// from the side the normal points to. Returns 1 under total internal reflection.
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let (cos_i, eta) = if cos_i < 0.0 { (-cos_i, 1.0 / eta) } else { (cos_i, eta) };
    let cos_i = cos_i.min(1.0);
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (r_parl * r_parl + r_perp * r_perp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_and_grazing() {
        // ((η − 1)/(η + 1))² = 0.04 for glass at normal incidence, from either side.
        assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
        assert!((fresnel_dielectric(-1.0, 1.5) - 0.04).abs() < 1e-6);
        assert!((fresnel_dielectric(1e-4, 1.5) - 1.0).abs() < 1e-2);
        // Total internal reflection beyond the critical angle asin(1/1.5) ≈ 41.8° inside.
        let cos_45 = 45f32.to_radians().cos();
        assert_eq!(fresnel_dielectric(-cos_45, 1.5), 1.0);
        assert!(fresnel_dielectric(-(40f32.to_radians().cos()), 1.5) < 1.0);
        // Brewster's angle atan(1.5): the p polarisation vanishes, R = R_s / 2 ≈ 0.0740.
        let cb = 1.5f32.atan().cos();
        assert!((fresnel_dielectric(cb, 1.5) - 0.0740).abs() < 1e-3);
    }

    #[test]
    fn snell_law_holds() {
        let n = Vec3A::Z;
        let wi = Vec3A::new(0.5, 0.0, 0.75f32.sqrt());
        let wt = refract(wi, n, 1.5).unwrap();
        assert!((wt.length() - 1.0).abs() < 1e-5);
        let sin_i = 0.5;
        let sin_t = (wt.x * wt.x + wt.y * wt.y).sqrt();
        assert!((sin_i - 1.5 * sin_t).abs() < 1e-5 && wt.z < 0.0 && wt.x < 0.0);
        // Inside → out beyond the critical angle: total internal reflection.
        let wi = Vec3A::new(0.8, 0.0, 0.6);
        assert!(refract(wi, n, 1.0 / 1.5).is_none());
        assert!((reflect(wi, n) - Vec3A::new(-0.8, 0.0, 0.6)).length() < 1e-6);
    }
}
