//! Rough dielectric interface (Walter, Marschner, Li & Torrance 2007, "Microfacet Models for
//! Refraction through Rough Surfaces"): GGX microfacets that reflect with probability F and
//! refract otherwise, sampled through visible normals (as pbrt-v4's `DielectricBxDF`).

use super::microfacet::{Distribution, Microfacet};
use super::{fresnel_dielectric, BsdfSample, TransportMode};
use crate::math::{Vec2, Vec3A};
use crate::spectrum::Spectrum;

/// Interface of relative index η (interior over exterior; the normal points outside) and
/// GGX roughness α > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughDielectric {
    /// Relative index η.
    pub eta: f32,
    /// Roughness α.
    pub alpha: f32,
    /// The microfacet distribution (GGX or Beckmann).
    pub distribution: Distribution,
    /// A thin film on the interface, if any.
    pub film: Option<super::Coating>,
}

impl RoughDielectric {
    /// The generalised half vector of (wo, wi), on the +z side, with η' (1 for reflection),
    /// or `None` for degenerate or back-facing configurations.
    fn half_vector(&self, wo: Vec3A, wi: Vec3A) -> Option<(Vec3A, f32, bool)> {
        let (co, ci) = (wo.z, wi.z);
        if co == 0.0 || ci == 0.0 {
            return None;
        }
        let reflect = co * ci > 0.0;
        let etap = if reflect {
            1.0
        } else if co > 0.0 {
            self.eta
        } else {
            1.0 / self.eta
        };
        let wm = (wi * etap + wo).try_normalize()?;
        let wm = if wm.z < 0.0 { -wm } else { wm };
        // Discard microfacets seen from behind.
        if wm.dot(wi) * ci < 0.0 || wm.dot(wo) * co < 0.0 {
            return None;
        }
        Some((wm, etap, reflect))
    }

    /// The probability of reflection at a microfacet seen at cos θ (signed as for
    /// [`fresnel_dielectric`]): the Fresnel factor, or the film's mean reflectance.
    #[inline]
    fn reflect_probability(&self, cos: f32) -> f32 {
        match &self.film {
            None => fresnel_dielectric(cos, self.eta),
            Some(c) => c.dielectric(cos, self.eta).average().clamp(0.0, 1.0),
        }
    }

    /// f for reflection D·G·F / |4 cos θo cos θi|, for transmission
    /// D·G·(1 − F)·|wi·m · wo·m| / (|cos θi cos θo| (wi·m + wo·m/η')²), divided by η'² for
    /// radiance.
    pub fn eval(&self, wo: Vec3A, wi: Vec3A, mode: TransportMode) -> Spectrum {
        let Some((wm, etap, reflect)) = self.half_vector(wo, wi) else {
            return Spectrum::ZERO;
        };
        let g = Microfacet::new(self.distribution, self.alpha);
        if let Some(c) = &self.film {
            // Under a film: the same microfacet terms, with the film's reflectance per lane.
            let r = c.dielectric(wo.dot(wm), self.eta);
            if reflect {
                return r * (g.d(wm) * g.g(wo, wi) / (4.0 * wo.z * wi.z).abs());
            }
            let denom = (wi.dot(wm) + wo.dot(wm) / etap).powi(2) * wi.z * wo.z;
            let mut ft = g.d(wm) * g.g(wo, wi) * (wi.dot(wm) * wo.dot(wm) / denom).abs();
            if mode == TransportMode::Radiance {
                ft /= etap * etap;
            }
            return (Spectrum::ONE - r) * ft;
        }
        let f = fresnel_dielectric(wo.dot(wm), self.eta);
        if reflect {
            return Spectrum::splat(g.d(wm) * g.g(wo, wi) * f / (4.0 * wo.z * wi.z).abs());
        }
        let denom = (wi.dot(wm) + wo.dot(wm) / etap).powi(2) * wi.z * wo.z;
        let mut ft = g.d(wm) * (1.0 - f) * g.g(wo, wi) * (wi.dot(wm) * wo.dot(wm) / denom).abs();
        if mode == TransportMode::Radiance {
            ft /= etap * etap;
        }
        Spectrum::splat(ft)
    }

    /// D_wo(m)·(the Jacobian of m → wi)·(probability of the event, F or 1 − F).
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        let Some((wm, etap, reflect)) = self.half_vector(wo, wi) else {
            return 0.0;
        };
        let g = Microfacet::new(self.distribution, self.alpha);
        let f = self.reflect_probability(wo.dot(wm));
        // Visible normals are sampled as seen from wo's side of the macro surface: the density
        // of the upward normal m is G1(wo)·|wo·m|·D(m)/|cos θo|.
        let wo_up = if wo.z < 0.0 { -wo } else { wo };
        let dvis = g.d_visible(wo_up, wm);
        if reflect {
            dvis / (4.0 * wo.dot(wm).abs()) * f
        } else {
            let dwm_dwi = wi.dot(wm).abs() / (wi.dot(wm) + wo.dot(wm) / etap).powi(2);
            dvis * dwm_dwi * (1.0 - f)
        }
    }

    /// A visible microfacet normal, then reflection with probability F or refraction.
    pub fn sample(&self, wo: Vec3A, uc: f32, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let g = Microfacet::new(self.distribution, self.alpha);
        let s = wo.z.signum();
        // A visible normal on wo's side (wo·m > 0); Fresnel is evaluated against the outward
        // facing m, so an inside wo sees the relative index 1/η.
        let wm = g.sample_visible(wo * s, u) * s;
        let cos_om = wo.dot(wm);
        let f = self.reflect_probability(wo.dot(wm * s));
        let wi = if uc < f {
            let wi = 2.0 * cos_om * wm - wo;
            if wi.z * wo.z <= 0.0 {
                return None;
            }
            wi
        } else {
            let eta_rel = if wo.z > 0.0 { self.eta } else { 1.0 / self.eta };
            let wi = super::refract(wo, wm, eta_rel)?;
            if wi.z * wo.z >= 0.0 || wi.z == 0.0 {
                return None;
            }
            wi
        };
        let pdf = self.pdf(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.eval(wo, wi, mode) * (wi.z.abs() / pdf),
            pdf,
            delta: false,
        })
    }
}
