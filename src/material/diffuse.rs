//! Lambertian diffuse reflection: f = ρ/π on both sides.

use super::same_hemisphere;
use crate::math::{Vec3A, INV_PI};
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
}
