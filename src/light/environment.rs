//! Constant environment light: radiance arriving from every direction at infinity.

use super::LightSample;
use crate::math::{Vec2, PI};
use crate::sampling::square_to_uniform_sphere;
use crate::spectrum::Spectrum;

/// Uniform radiance `radiance` from the whole sphere of directions (a white furnace when the
/// scene is open).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantEnvironment {
    /// Radiance L (W/(m²·sr)).
    pub radiance: Spectrum,
}

impl ConstantEnvironment {
    /// A uniform direction on the sphere; pdf 1/(4π).
    #[inline]
    pub fn sample_li(&self, u: Vec2) -> Option<LightSample> {
        let wi = square_to_uniform_sphere(u);
        Some(LightSample {
            wi,
            dist: f32::INFINITY,
            li: self.radiance,
            pdf: 1.0 / (4.0 * PI),
            is_delta: false,
        })
    }

    /// pdf of any direction: 1/(4π).
    #[inline]
    pub fn pdf_li(&self) -> f32 {
        1.0 / (4.0 * PI)
    }
}
