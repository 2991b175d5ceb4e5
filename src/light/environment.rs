//! Constant environment light: radiance arriving from every direction at infinity.

use super::LightSample;
use crate::math::{Vec2, Vec3A, PI};
use crate::sampling::square_to_uniform_sphere;
use crate::spectrum::{EmissionSpectrum, Spectrum, Wavelengths};

/// Uniform radiance `radiance` from the whole sphere of directions (a white furnace when the
/// scene is open).
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantEnvironment {
    /// Radiance L (W/(m²·sr)).
    pub radiance: Spectrum,
    /// Its spectrum, for spectral renders.
    pub spectrum: EmissionSpectrum,
}

impl ConstantEnvironment {
    /// A uniform direction on the sphere; pdf 1/(4π).
    #[inline]
    pub fn sample_li(&self, u: Vec2, wl: &Wavelengths) -> Option<LightSample> {
        let wi = square_to_uniform_sphere(u);
        Some(LightSample {
            wi,
            dist: f32::INFINITY,
            li: self.le(wl),
            pdf: 1.0 / (4.0 * PI),
            is_delta: false,
            n: Vec3A::ZERO,
        })
    }

    /// The radiance from every direction, as a sample value.
    #[inline]
    pub fn le(&self, wl: &Wavelengths) -> Spectrum {
        wl.emission(self.radiance, &self.spectrum)
    }

    /// pdf of any direction: 1/(4π).
    #[inline]
    pub fn pdf_li(&self) -> f32 {
        1.0 / (4.0 * PI)
    }
}
