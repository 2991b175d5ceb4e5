//! Spot light: a point light restricted to a cone, with a smooth falloff at its edge
//! (pbrt-v4 §12.2.1).

use super::LightSample;
use crate::math::{Frame, Vec3A};
use crate::spectrum::{EmissionSpectrum, Spectrum, Wavelengths};

/// A spot light at `position` shining along `frame.n`, full intensity inside
/// `cos_falloff_start` and none outside `cos_cutoff`, smoothstep in between.
#[derive(Clone, Debug, PartialEq)]
pub struct SpotLight {
    /// Position.
    pub position: Vec3A,
    /// Frame whose normal is the spot's axis.
    pub frame: Frame,
    /// Radiant intensity on the axis (W/sr).
    pub intensity: Spectrum,
    /// Its spectrum, for spectral renders.
    pub spectrum: EmissionSpectrum,
    /// cos of the cone's half-angle.
    pub cos_cutoff: f32,
    /// cos of the angle where the falloff starts.
    pub cos_falloff_start: f32,
}

impl SpotLight {
    /// Intensity scale towards the local direction w: smoothstep(cos_cutoff, cos_start, cos θ).
    #[inline]
    pub fn falloff(&self, w: Vec3A) -> f32 {
        let c = w.dot(self.frame.n);
        if c <= self.cos_cutoff {
            return 0.0;
        }
        if c >= self.cos_falloff_start {
            return 1.0;
        }
        let t = (c - self.cos_cutoff) / (self.cos_falloff_start - self.cos_cutoff);
        t * t * (3.0 - 2.0 * t)
    }

    /// Direction to the light and I·falloff/r².
    #[inline]
    pub fn sample_li(&self, p: Vec3A, wl: &Wavelengths) -> Option<LightSample> {
        let (wi, dist, r2) = super::point::toward(self.position, p)?;
        let s = self.falloff(-wi);
        if s == 0.0 {
            return None;
        }
        Some(LightSample {
            wi,
            dist,
            li: wl.emission(self.intensity, &self.spectrum) * (s / r2),
            pdf: 1.0,
            is_delta: true,
            n: Vec3A::ZERO,
        })
    }

    /// Emitted power: I·2π·(1 − (cos_start + cos_cutoff)/2) (the smoothstep's average).
    pub fn power(&self) -> Spectrum {
        self.intensity * (2.0 * crate::math::PI * (1.0 - 0.5 * (self.cos_falloff_start + self.cos_cutoff)))
    }
}
