//! Perfect specular reflection: wi = reflect(wo), weight R.

use super::{BsdfSample, SpecularLobe, SpecularLobes};
use crate::math::Vec3A;
use crate::spectrum::Spectrum;

/// A perfect mirror with reflectance R (a delta BRDF: f = R·δ(wi − reflect(wo)) / |cos θi|).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mirror {
    /// Reflectance R.
    pub reflectance: Spectrum,
}

impl Mirror {
    /// The single reflected lobe, on either side of the surface.
    pub fn specular(&self, wo: Vec3A) -> SpecularLobes {
        SpecularLobes {
            reflection: Some(SpecularLobe {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: self.reflectance,
            }),
            transmission: None,
        }
    }

    /// The mirror direction, weight R (a delta lobe: pdf is the discrete probability 1).
    pub fn sample(&self, wo: Vec3A) -> Option<BsdfSample> {
        Some(BsdfSample {
            wi: Vec3A::new(-wo.x, -wo.y, wo.z),
            weight: self.reflectance,
            pdf: 1.0,
            delta: true,
        })
    }
}
