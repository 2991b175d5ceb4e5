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

/// Unit direction, distance and squared distance from `p` to the point `position` of a delta
/// light; `None` when they coincide or the distance is not finite.
#[inline]
pub(super) fn toward(position: Vec3A, p: Vec3A) -> Option<(Vec3A, f32, f32)> {
    let d = position - p;
    let r2 = d.length_squared();
    if r2 == 0.0 || !r2.is_finite() {
        return None;
    }
    let dist = r2.sqrt();
    Some((d / dist, dist, r2))
}

impl PointLight {
    /// Direction to the light and the incident I/r² (the inverse-square law).
    #[inline]
    pub fn sample_li(&self, p: Vec3A) -> Option<LightSample> {
        let (wi, dist, r2) = toward(self.position, p)?;
        Some(LightSample {
            wi,
            dist,
            li: self.intensity / r2,
            pdf: 1.0,
            is_delta: true,
        })
    }
}
