//! Light sources. Area lights reference their emissive primitive by index, so that an
//! integrator that hits an emitter can find its light (DESIGN.md).

mod area;
mod point;

pub use area::AreaLight;
pub use point::PointLight;

use crate::math::{Vec2, Vec3A};
use crate::shape::Shape;
use crate::spectrum::Spectrum;

/// Incident light sampled at a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the reference point towards the light.
    pub wi: Vec3A,
    /// Distance to the sampled point on the light.
    pub dist: f32,
    /// Incident radiance (or, for delta lights, I/r²) arriving along `wi`, unoccluded.
    pub li: Spectrum,
    /// Density of `wi` per unit solid angle; 1 for delta lights.
    pub pdf: f32,
    /// True for lights that cannot be hit by rays (point lights).
    pub is_delta: bool,
}

/// The closed set of lights.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// An isotropic point light.
    Point(PointLight),
    /// An emissive primitive.
    Area(AreaLight),
}

impl Light {
    /// Samples the light as seen from `p` with the uniform numbers `u`; `None` when it
    /// contributes nothing (e.g. `p` is behind a one-sided emitter).
    #[inline]
    pub fn sample_li(&self, shapes: &[Shape], p: Vec3A, u: Vec2) -> Option<LightSample> {
        match self {
            Light::Point(l) => l.sample_li(p),
            Light::Area(l) => l.sample_li(&shapes[l.prim as usize], p, u),
        }
    }

    /// Total emitted power (W), for statistics and light selection.
    pub fn power(&self, shapes: &[Shape]) -> Spectrum {
        match self {
            Light::Point(l) => l.intensity * (4.0 * crate::math::PI),
            Light::Area(l) => {
                let sides = if l.two_sided { 2.0 } else { 1.0 };
                l.emission * (crate::math::PI * shapes[l.prim as usize].area() * sides)
            }
        }
    }
}
