//! Directional light: parallel light from infinitely far away, like the sun.

use super::LightSample;
use crate::math::Vec3A;
use crate::spectrum::{EmissionSpectrum, Spectrum, Wavelengths};

/// Light travelling along `direction` with irradiance `irradiance` (W/m²) on a surface
/// facing it.
#[derive(Clone, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction the light travels in.
    pub direction: Vec3A,
    /// Irradiance perpendicular to the direction.
    pub irradiance: Spectrum,
    /// Its spectrum, for spectral renders.
    pub spectrum: EmissionSpectrum,
}

impl DirectionalLight {
    /// The direction towards the light (−direction), at infinite distance.
    #[inline]
    pub fn sample_li(&self, wl: &Wavelengths) -> Option<LightSample> {
        Some(LightSample {
            wi: -self.direction,
            dist: f32::INFINITY,
            li: wl.emission(self.irradiance, &self.spectrum),
            pdf: 1.0,
            is_delta: true,
            n: Vec3A::ZERO,
        })
    }
}
