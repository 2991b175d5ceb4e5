//! Directional light: parallel light from infinitely far away, like the sun.

use super::LightSample;
use crate::math::Vec3A;
use crate::spectrum::Spectrum;

/// Light travelling along `direction` with irradiance `irradiance` (W/m²) on a surface
/// facing it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Unit direction the light travels in.
    pub direction: Vec3A,
    /// Irradiance perpendicular to the direction.
    pub irradiance: Spectrum,
}

impl DirectionalLight {
    /// The direction towards the light (−direction), at infinite distance.
    #[inline]
    pub fn sample_li(&self) -> Option<LightSample> {
        Some(LightSample {
            wi: -self.direction,
            dist: f32::INFINITY,
            li: self.irradiance,
            pdf: 1.0,
            is_delta: true,
        })
    }
}
