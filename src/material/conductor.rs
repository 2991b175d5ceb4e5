//! Metals: a rough conductor with the GGX microfacet BRDF (Walter et al. 2007) and complex
//! Fresnel reflectance, sampled by visible normals; smooth (α ≈ 0) it is a Fresnel mirror.

use super::microfacet::{Distribution, Microfacet, SMOOTH_ALPHA};
use super::{fresnel_conductor, same_hemisphere, BsdfSample};
use crate::math::{Vec2, Vec3A};
use crate::spectrum::Spectrum;

/// A conductor of complex index η + i·k and GGX roughness α, two-sided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    /// Real part of the index, per channel.
    pub eta: Spectrum,
    /// Absorption coefficient, per channel.
    pub k: Spectrum,
    /// Roughness α.
    pub alpha: f32,
    /// The microfacet distribution (GGX or Beckmann).
    pub distribution: Distribution,
    /// A thin film on the metal, if any.
    pub film: Option<super::Coating>,
}

/// Mitsuba's RGB (η, k) of common metals: gold, silver, copper, aluminium.
pub fn conductor_preset(name: &str) -> Option<(Spectrum, Spectrum)> {
    Some(match name {
        "Au" => (
            Spectrum::rgb(0.143119, 0.374957, 1.44248),
            Spectrum::rgb(3.98316, 2.38572, 1.60322),
        ),
        "Ag" => (
            Spectrum::rgb(0.155265, 0.116723, 0.138342),
            Spectrum::rgb(4.82835, 3.12225, 2.14696),
        ),
        "Cu" => (
            Spectrum::rgb(0.200438, 0.924033, 1.10221),
            Spectrum::rgb(3.91295, 2.45285, 2.14219),
        ),
        "Al" => (
            Spectrum::rgb(1.65746, 0.880369, 0.521229),
            Spectrum::rgb(9.22387, 6.26952, 4.837),
        ),
        _ => return None,
    })
}

impl Conductor {
    /// Fresnel reflectance at cos θ: of the bare metal, or of the film over it.
    #[inline]
    pub fn fresnel(&self, cos: f32) -> Spectrum {
        match &self.film {
            None => fresnel_conductor(cos, self.eta, self.k),
            Some(f) => f.conductor(cos, self.eta, self.k),
        }
    }

    /// True when the surface is a perfect (delta) mirror.
    #[inline]
    pub fn is_smooth(&self) -> bool {
        self.alpha < SMOOTH_ALPHA
    }

    /// f = D(h)·F(wo·h)·G(wo, wi) / (4 |cos θo| |cos θi|), h = normalise(wo + wi), on the side
    /// of wo (the surface is two-sided).
    #[inline]
    pub fn eval(&self, wo: Vec3A, wi: Vec3A) -> Spectrum {
        if self.is_smooth() || !same_hemisphere(wo, wi) {
            return Spectrum::ZERO;
        }
        let s = wo.z.signum();
        let (wo, wi) = (wo * s, wi * s);
        let Some(h) = (wo + wi).try_normalize() else {
            return Spectrum::ZERO;
        };
        let g = Microfacet::new(self.distribution, self.alpha);
        let f = self.fresnel(wo.dot(h));
        f * (g.d(h) * g.g(wo, wi) / (4.0 * wo.z * wi.z))
    }

    /// D_wo(h) / (4 |wo·h|).
    #[inline]
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        if self.is_smooth() || !same_hemisphere(wo, wi) {
            return 0.0;
        }
        let s = wo.z.signum();
        let (wo, wi) = (wo * s, wi * s);
        let Some(h) = (wo + wi).try_normalize() else { return 0.0 };
        Microfacet::new(self.distribution, self.alpha).d_visible(wo, h) / (4.0 * wo.dot(h).abs())
    }

    /// A visible normal, reflected; smooth conductors reflect in the mirror direction with
    /// weight F(cos θo).
    pub fn sample(&self, wo: Vec3A, u: Vec2) -> Option<BsdfSample> {
        if self.is_smooth() {
            let wi = Vec3A::new(-wo.x, -wo.y, wo.z);
            return Some(BsdfSample {
                wi,
                weight: self.fresnel(wo.z),
                pdf: 1.0,
                delta: true,
            });
        }
        let s = wo.z.signum();
        let wo_up = wo * s;
        let g = Microfacet::new(self.distribution, self.alpha);
        let h = g.sample_visible(wo_up, u);
        let wi_up = 2.0 * wo_up.dot(h) * h - wo_up;
        if wi_up.z <= 0.0 {
            return None;
        }
        let wi = wi_up * s;
        BsdfSample::smooth(wi, self.eval(wo, wi), self.pdf(wo, wi))
    }
}
