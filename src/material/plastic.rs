//! Plastic: a diffuse base under a dielectric coating (smooth or GGX-rough), after Mitsuba's
//! `plastic`/`roughplastic`: light is either reflected by the coating with the Fresnel factor,
//! or refracted in, scattered diffusely (with internal reflections at the coating summed in
//! closed form through the internal diffuse Fresnel reflectance F_dr), and refracted out:
//! f_d = ρ·(1 − F(cos θo))·(1 − F(cos θi)) / (π·η²·(1 − ρ·F_dr)).

use super::microfacet::{Distribution, Microfacet, SMOOTH_ALPHA};
use super::{fresnel_dielectric, same_hemisphere, BsdfSample};
use crate::math::{Vec2, Vec3A, INV_PI};
use crate::sampling::square_to_cosine_hemisphere;
use crate::spectrum::Spectrum;

/// Coated diffuse, two-sided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plastic {
    /// Diffuse reflectance ρ of the base.
    pub diffuse: Spectrum,
    /// Relative index of the coating η.
    pub eta: f32,
    /// Roughness of the coating (0 = smooth, a delta reflection).
    pub alpha: f32,
    /// The coating's microfacet distribution (GGX or Beckmann).
    pub distribution: Distribution,
    /// Internal diffuse Fresnel reflectance F_dr of the coating (precomputed from η).
    pub fdr_internal: f32,
    /// A thin film on the coating, if any.
    pub film: Option<super::Coating>,
}

impl Plastic {
    /// A plastic with its F_dr computed.
    pub fn new(diffuse: Spectrum, eta: f32, alpha: f32) -> Self {
        Self {
            diffuse,
            eta,
            alpha,
            distribution: Distribution::Ggx,
            fdr_internal: super::fresnel_diffuse_reflectance(1.0 / eta),
            film: None,
        }
    }

    /// The coating's reflectance at cos θ (from outside): Fresnel's, or the film's per lane.
    #[inline]
    pub fn fresnel(&self, cos: f32) -> Spectrum {
        match &self.film {
            None => Spectrum::splat(fresnel_dielectric(cos, self.eta)),
            Some(c) => c.dielectric(cos, self.eta),
        }
    }

    fn smooth(&self) -> bool {
        self.alpha < SMOOTH_ALPHA
    }

    fn diffuse_term(&self, wo: Vec3A, wi: Vec3A) -> Spectrum {
        let (fo, fi) = (
            fresnel_dielectric(wo.z.abs(), self.eta),
            fresnel_dielectric(wi.z.abs(), self.eta),
        );
        let denom = Spectrum::ONE - self.diffuse * self.fdr_internal;
        if self.film.is_some() {
            let (fo, fi) = (self.fresnel(wo.z.abs()), self.fresnel(wi.z.abs()));
            let k = INV_PI / (self.eta * self.eta);
            return Spectrum(self.diffuse.0 / denom.0) * (Spectrum::ONE - fo) * (Spectrum::ONE - fi) * k;
        }
        let k = (1.0 - fo) * (1.0 - fi) * INV_PI / (self.eta * self.eta);
        Spectrum(self.diffuse.0 / denom.0) * k
    }

    /// Probability of sampling the coating's reflection rather than the base.
    fn specular_probability(&self, wo: Vec3A) -> f32 {
        let f = match &self.film {
            None => fresnel_dielectric(wo.z.abs(), self.eta),
            Some(_) => self.fresnel(wo.z.abs()).average().clamp(0.0, 1.0),
        };
        let d = (1.0 - f) * self.diffuse.average();
        if f + d > 0.0 {
            f / (f + d)
        } else {
            1.0
        }
    }

    fn glossy(&self, wo: Vec3A, wi: Vec3A) -> (Spectrum, f32) {
        // (f, pdf) of the rough coating reflection, both directions on the +z side.
        let Some(h) = (wo + wi).try_normalize() else {
            return (Spectrum::ZERO, 0.0);
        };
        let g = Microfacet::new(self.distribution, self.alpha);
        let f = match &self.film {
            None => {
                Spectrum::splat(fresnel_dielectric(wo.dot(h), self.eta) * g.d(h) * g.g(wo, wi) / (4.0 * wo.z * wi.z))
            }
            Some(_) => self.fresnel(wo.dot(h)) * (g.d(h) * g.g(wo, wi) / (4.0 * wo.z * wi.z)),
        };
        (f, g.d_visible(wo, h) / (4.0 * wo.dot(h).abs()))
    }

    /// Coating reflection (rough only; the smooth one is a delta) plus the diffuse base.
    pub fn eval(&self, wo: Vec3A, wi: Vec3A) -> Spectrum {
        if !same_hemisphere(wo, wi) {
            return Spectrum::ZERO;
        }
        let s = wo.z.signum();
        let (wo, wi) = (wo * s, wi * s);
        let spec = if self.smooth() {
            Spectrum::ZERO
        } else {
            self.glossy(wo, wi).0
        };
        self.diffuse_term(wo, wi) + spec
    }

    /// Mixture pdf of the non-delta parts.
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        if !same_hemisphere(wo, wi) {
            return 0.0;
        }
        let s = wo.z.signum();
        let (wo, wi) = (wo * s, wi * s);
        let ps = self.specular_probability(wo);
        let diffuse = (1.0 - ps) * wi.z * INV_PI;
        if self.smooth() {
            diffuse
        } else {
            diffuse + ps * self.glossy(wo, wi).1
        }
    }

    /// The coating's reflection with probability p_s, else a cosine-distributed diffuse
    /// direction. Smooth coatings return a delta sample for the reflection.
    pub fn sample(&self, wo: Vec3A, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let s = wo.z.signum();
        let wo_up = wo * s;
        let ps = self.specular_probability(wo_up);
        if uc < ps && self.smooth() {
            let wi = Vec3A::new(-wo.x, -wo.y, wo.z);
            return Some(BsdfSample {
                wi,
                weight: match &self.film {
                    None => Spectrum::splat(fresnel_dielectric(wo_up.z, self.eta) / ps),
                    Some(_) => self.fresnel(wo_up.z) / ps,
                },
                pdf: ps,
                delta: true,
            });
        }
        let wi_up = if uc < ps {
            let h = Microfacet::new(self.distribution, self.alpha).sample_visible(wo_up, u);
            2.0 * wo_up.dot(h) * h - wo_up
        } else {
            square_to_cosine_hemisphere(u)
        };
        if wi_up.z <= 0.0 {
            return None;
        }
        let wi = wi_up * s;
        BsdfSample::smooth(wi, self.eval(wo, wi), self.pdf(wo, wi))
    }
}
