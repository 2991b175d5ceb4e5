//! Fresnel equations, Snell's law and the mirror reflection, in the local frame.

use crate::math::Vec3A;
use crate::spectrum::Spectrum;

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

/// Fresnel reflectance of a conductor with complex index η + i·k (per lane), unpolarised,
/// at incidence cos θ (pbrt-v4 §9.3.6, `FrComplex`).
pub fn fresnel_conductor(cos_i: f32, eta: Spectrum, k: Spectrum) -> Spectrum {
    let c = cos_i.abs().min(1.0);
    let one = |e: f32, k: f32| -> f32 {
        let eta = Complex { re: e, im: k };
        let sin2 = 1.0 - c * c;
        let sin2_t = Complex { re: sin2, im: 0.0 }.div(eta.mul(eta));
        let cos_t = Complex {
            re: 1.0 - sin2_t.re,
            im: -sin2_t.im,
        }
        .sqrt();
        let ci = Complex { re: c, im: 0.0 };
        let r_parl = eta.mul(ci).sub(cos_t).div(eta.mul(ci).add(cos_t));
        let r_perp = ci.sub(eta.mul(cos_t)).div(ci.add(eta.mul(cos_t)));
        0.5 * (r_parl.norm2() + r_perp.norm2())
    };
    let (r, g, b) = (one(eta.0.x, k.0.x), one(eta.0.y, k.0.y), one(eta.0.z, k.0.z));
    // RGB values repeat green in the fourth lane (no fourth evaluation); spectral ones need it.
    let w = if eta.0.w == eta.0.y && k.0.w == k.0.y {
        g
    } else {
        one(eta.0.w, k.0.w)
    };
    Spectrum::lanes([r, g, b, w])
}

/// Hemispherical average of the dielectric Fresnel reflectance seen from the side with
/// relative index `eta` (F_dr = ∫ F(cos θ) 2 cos θ sin θ dθ), by the midpoint rule; used by
/// the plastic BSDF for light reflected back into the coating.
pub fn fresnel_diffuse_reflectance(eta: f32) -> f32 {
    let n = 512;
    (0..n)
        .map(|i| {
            let c = (i as f32 + 0.5) / n as f32; // cos θ, with d(cos²θ) = 2 cos θ d(cos θ)
            fresnel_dielectric(c, eta) * 2.0 * c / n as f32
        })
        .sum()
}

#[derive(Clone, Copy)]
struct Complex {
    re: f32,
    im: f32,
}

impl Complex {
    fn add(self, o: Complex) -> Complex {
        Complex {
            re: self.re + o.re,
            im: self.im + o.im,
        }
    }
    fn sub(self, o: Complex) -> Complex {
        Complex {
            re: self.re - o.re,
            im: self.im - o.im,
        }
    }
    fn mul(self, o: Complex) -> Complex {
        Complex {
            re: self.re * o.re - self.im * o.im,
            im: self.re * o.im + self.im * o.re,
        }
    }
    fn div(self, o: Complex) -> Complex {
        let d = o.re * o.re + o.im * o.im;
        Complex {
            re: (self.re * o.re + self.im * o.im) / d,
            im: (self.im * o.re - self.re * o.im) / d,
        }
    }
    fn norm2(self) -> f32 {
        self.re * self.re + self.im * self.im
    }
    fn sqrt(self) -> Complex {
        let n = self.norm2().sqrt();
        if n == 0.0 {
            return Complex { re: 0.0, im: 0.0 };
        }
        let t1 = (0.5 * (n + self.re.abs())).sqrt();
        let t2 = 0.5 * self.im / t1;
        if self.re >= 0.0 {
            Complex { re: t1, im: t2 }
        } else {
            Complex {
                re: t2.abs(),
                im: t1.copysign(self.im),
            }
        }
    }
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
    fn conductor_fresnel_limits() {
        // k = 0 reduces to the dielectric formula; gold at normal incidence is
        // ((η−1)² + k²)/((η+1)² + k²) per channel.
        let f = fresnel_conductor(0.6, Spectrum::splat(1.5), Spectrum::ZERO);
        assert!((f.0.x - fresnel_dielectric(0.6, 1.5)).abs() < 1e-5);
        let (e, k) = (0.143f32, 3.983f32);
        let exact = ((e - 1.0).powi(2) + k * k) / ((e + 1.0).powi(2) + k * k);
        let f = fresnel_conductor(1.0, Spectrum::splat(e), Spectrum::splat(k));
        assert!((f.0.x - exact).abs() < 1e-4, "{f:?} vs {exact}");
        assert!((fresnel_conductor(0.0, Spectrum::splat(e), Spectrum::splat(k)).0.x - 1.0).abs() < 1e-4);
        // Internal diffuse Fresnel reflectance of glass seen from inside is about 0.6.
        let fdr = fresnel_diffuse_reflectance(1.0 / 1.5);
        assert!((fdr - 0.596).abs() < 0.01, "{fdr}");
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
