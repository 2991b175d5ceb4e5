//! Lambertian diffuse reflection: f = ρ/π on both sides.

use super::{same_hemisphere, BsdfSample};
use crate::math::{Vec2, Vec3A, INV_PI};
use crate::sampling::square_to_cosine_hemisphere;
use crate::spectrum::Spectrum;

/// Lambertian BRDF with reflectance (albedo) ρ ∈ [0, 1]: f = ρ/π, so that
/// ∫ f cos θ dω = ρ. Reflects on both sides of the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diffuse {
    /// Reflectance ρ.
    pub reflectance: Spectrum,
}

impl Diffuse {
    /// ρ/π when wo and wi are on the same side, zero otherwise.
    #[inline]
    pub fn eval(&self, wo: Vec3A, wi: Vec3A) -> Spectrum {
        if same_hemisphere(wo, wi) {
            self.reflectance * INV_PI
        } else {
            Spectrum::ZERO
        }
    }

    /// |cos θi| / π on the side of wo.
    #[inline]
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        if same_hemisphere(wo, wi) {
            wi.z.abs() * INV_PI
        } else {
            0.0
        }
    }

    /// Cosine-weighted direction on the side of wo; weight ρ.
    #[inline]
    pub fn sample(&self, wo: Vec3A, u: Vec2) -> Option<BsdfSample> {
        let mut wi = square_to_cosine_hemisphere(u);
        if wo.z < 0.0 {
            wi.z = -wi.z;
        }
        let pdf = wi.z.abs() * INV_PI;
        (pdf > 0.0).then_some(BsdfSample {
            wi,
            weight: self.reflectance,
            pdf,
            delta: false,
        })
    }
}
