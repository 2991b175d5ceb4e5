//! Isotropic point light: E = I·cos θ / r².

use super::LightSample;
use crate::math::Vec3A;
use crate::spectrum::Spectrum;

/// A point light of radiant intensity `intensity` (W/sr) at `position`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3A,
    /// Radiant intensity I (W/sr).
    pub intensity: Spectrum,
}

impl PointLight {
    /// Direction to the light and the incident I/r² (the inverse-square law).
    #[inline]
    pub fn sample_li(&self, p: Vec3A) -> Option<LightSample> {
        let d = self.position - p;
        let r2 = d.length_squared();
        if r2 == 0.0 || !r2.is_finite() {
            return None;
        }
        let dist = r2.sqrt();
        Some(LightSample {
            wi: d / dist,
            dist,
            li: self.intensity / r2,
            pdf: 1.0,
            is_delta: true,
        })
    }
}
