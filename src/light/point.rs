//! Isotropic point light: E = I·cos θ / r².

use super::LightSample;
use crate::math::Vec3A;
use crate::spectrum::{EmissionSpectrum, Spectrum, Wavelengths};

/// A point light of radiant intensity `intensity` (W/sr) at `position`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3A,
    /// Radiant intensity I (W/sr).
    pub intensity: Spectrum,
    /// Its spectrum, for spectral renders.
    pub spectrum: EmissionSpectrum,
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
    pub fn sample_li(&self, p: Vec3A, wl: &Wavelengths) -> Option<LightSample> {
        let (wi, dist, r2) = toward(self.position, p)?;
        Some(LightSample {
            wi,
            dist,
            li: wl.emission(self.intensity, &self.spectrum) / r2,
            pdf: 1.0,
            is_delta: true,
            n: Vec3A::ZERO,
        })
    }
}
