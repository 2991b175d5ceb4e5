//! Smooth dielectric interface: Fresnel-weighted mirror reflection and Snell refraction.

use super::{fresnel_dielectric, refract, BsdfSample, SpecularLobe, SpecularLobes, TransportMode};
use crate::math::Vec3A;
use crate::spectrum::Spectrum;

/// A smooth interface between an exterior medium of index `ext_ior` (on the side the
/// normal points to) and an interior of index `ior`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric {
    /// Relative index η = ior / ext_ior.
    pub eta: f32,
    /// A thin film on the interface, if any.
    pub film: Option<super::Coating>,
}

impl Dielectric {
    /// Reflection with weight F and, unless totally reflected, refraction with weight
    /// (1 − F), divided by η_rel² for radiance (radiance is compressed into the smaller solid
    /// angle inside the denser medium; pbrt-v4 §9.5.2), with F the exact Fresnel term.
    pub fn specular(&self, wo: Vec3A, mode: TransportMode) -> SpecularLobes {
        if let Some(c) = &self.film {
            return self.specular_coated(c, wo, mode);
        }
        let f = fresnel_dielectric(wo.z, self.eta);
        let reflection = Some(SpecularLobe {
            wi: Vec3A::new(-wo.x, -wo.y, wo.z),
            weight: Spectrum::splat(f),
        });
        // Relative index seen from the side of wo, and the normal on that side.
        let (eta_rel, n) = if wo.z > 0.0 {
            (self.eta, Vec3A::Z)
        } else {
            (1.0 / self.eta, -Vec3A::Z)
        };
        let transmission = if f < 1.0 {
            refract(wo, n, eta_rel).map(|wi| {
                let mut t = 1.0 - f;
                if mode == TransportMode::Radiance {
                    t /= eta_rel * eta_rel;
                }
                SpecularLobe {
                    wi,
                    weight: Spectrum::splat(t),
                }
            })
        } else {
            None
        };
        SpecularLobes {
            reflection,
            transmission,
        }
    }

    /// Reflection with probability F, else refraction (pbrt-v4 §9.5): weights 1 and, for
    /// radiance, 1/η_rel²; the pdf is the discrete probability of the chosen event.
    pub fn sample(&self, wo: Vec3A, uc: f32, mode: TransportMode) -> Option<BsdfSample> {
        if let Some(c) = &self.film {
            return self.sample_coated(c, wo, uc, mode);
        }
        let f = fresnel_dielectric(wo.z, self.eta);
        if uc < f {
            return Some(BsdfSample {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: Spectrum::ONE,
                pdf: f,
                delta: true,
            });
        }
        let (wi, scale) = self.refracted(wo, mode)?;
        Some(BsdfSample {
            wi,
            weight: Spectrum::splat(scale),
            pdf: 1.0 - f,
            delta: true,
        })
    }
}

impl Dielectric {
    /// The refracted direction from `wo` and its radiance scale 1/η_rel² (1 for importance).
    fn refracted(&self, wo: Vec3A, mode: TransportMode) -> Option<(Vec3A, f32)> {
        let (eta_rel, n) = if wo.z > 0.0 {
            (self.eta, Vec3A::Z)
        } else {
            (1.0 / self.eta, -Vec3A::Z)
        };
        let wi = refract(wo, n, eta_rel)?;
        let scale = if mode == TransportMode::Radiance {
            1.0 / (eta_rel * eta_rel)
        } else {
            1.0
        };
        Some((wi, scale))
    }

    /// [`Self::specular`] under a thin film: reflection R (per lane), transmission 1 − R.
    fn specular_coated(&self, c: &super::Coating, wo: Vec3A, mode: TransportMode) -> SpecularLobes {
        let r = c.dielectric(wo.z, self.eta);
        SpecularLobes {
            reflection: Some(SpecularLobe {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: r,
            }),
            transmission: self.refracted(wo, mode).map(|(wi, scale)| SpecularLobe {
                wi,
                weight: (Spectrum::ONE - r) * scale,
            }),
        }
    }

    /// [`Self::sample`] under a thin film: reflection with probability p = mean(R), weight
    /// R/p; else refraction with weight (1 − R)/(1 − p) (times 1/η² for radiance).
    fn sample_coated(&self, c: &super::Coating, wo: Vec3A, uc: f32, mode: TransportMode) -> Option<BsdfSample> {
        let r = c.dielectric(wo.z, self.eta);
        let refracted = self.refracted(wo, mode);
        let p = if refracted.is_some() {
            r.average().clamp(0.0, 1.0)
        } else {
            1.0
        };
        if uc < p {
            return Some(BsdfSample {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: r / p,
                pdf: p,
                delta: true,
            });
        }
        let (wi, scale) = refracted?;
        Some(BsdfSample {
            wi,
            weight: (Spectrum::ONE - r) * (scale / (1.0 - p)),
            pdf: 1.0 - p,
            delta: true,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_splits_between_lobes() {
        let d = Dielectric { eta: 1.5, film: None };
        let wo = Vec3A::new(0.3, 0.1, 0.9).normalize();
        let l = d.specular(wo, TransportMode::Importance);
        let r = l.reflection.unwrap().weight.0.x;
        let t = l.transmission.unwrap();
        assert!((r + t.weight.0.x - 1.0).abs() < 1e-6);
        assert!(t.wi.z < 0.0, "refracted into the interior");
        // Radiance entering glass is scaled by 1/η².
        let lr = d.specular(wo, TransportMode::Radiance);
        assert!((lr.transmission.unwrap().weight.0.x * 2.25 - t.weight.0.x).abs() < 1e-6);
        // From inside at a steep angle: total internal reflection, no transmission.
        let inside = Vec3A::new(0.8, 0.0, -0.6);
        let l = d.specular(inside, TransportMode::Radiance);
        assert!(l.transmission.is_none());
        assert_eq!(l.reflection.unwrap().weight, Spectrum::ONE);
    }
}
