//! Light sources. Area lights reference their emissive primitive by index, so that an
//! integrator that hits an emitter can find its light (DESIGN.md).

mod area;
mod bidir;
mod directional;
mod emission;
mod environment;
mod envmap;
mod point;
mod spot;

pub use area::AreaLight;
pub use directional::DirectionalLight;
pub use emission::{EmissionSample, SceneSphere};
pub use environment::ConstantEnvironment;
pub use envmap::{EnvMap, EnvMapping};
pub use point::PointLight;
pub use spot::SpotLight;

use crate::math::{Vec2, Vec3A};
use crate::shape::Shape;
use crate::spectrum::{Spectrum, Wavelengths};

/// Incident light sampled at a reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the reference point towards the light.
    pub wi: Vec3A,
    /// Distance to the sampled point on the light (infinite for lights at infinity).
    pub dist: f32,
    /// Incident radiance (or, for delta lights, I/r²) arriving along `wi`, unoccluded.
    pub li: Spectrum,
    /// Density of `wi` per unit solid angle; 1 for delta lights.
    pub pdf: f32,
    /// True for lights that cannot be hit by rays (point lights).
    pub is_delta: bool,
    /// The geometric normal at the sampled point of an area light (zero for other lights).
    pub n: Vec3A,
}

/// The closed set of lights.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// An isotropic point light.
    Point(PointLight),
    /// An emissive primitive.
    Area(AreaLight),
    /// A spot light.
    Spot(SpotLight),
    /// Parallel light from a direction.
    Directional(DirectionalLight),
    /// Constant radiance from every direction.
    Environment(ConstantEnvironment),
    /// Radiance at infinity from a lat-long image.
    EnvMap(EnvMap),
}

impl Light {
    /// Samples the light as seen from `p` with the uniform numbers `u`, its radiance as a
    /// value at the sample's wavelengths `wl`; `None` when it contributes nothing (e.g. `p` is
    /// behind a one-sided emitter).
    #[inline]
    pub fn sample_li(&self, shapes: &[Shape], p: Vec3A, u: Vec2, wl: &Wavelengths) -> Option<LightSample> {
        match self {
            Light::Point(l) => l.sample_li(p, wl),
            Light::Area(l) => l.sample_li(&shapes[l.prim as usize], p, u, wl),
            Light::Spot(l) => l.sample_li(p, wl),
            Light::Directional(l) => l.sample_li(wl),
            Light::Environment(l) => l.sample_li(u, wl),
            Light::EnvMap(l) => l.sample_li(u, wl),
        }
    }

    /// Solid-angle density with which `sample_li` from `p` would choose the direction to the
    /// point `pl` (normal `nl`) of this light (area and environment lights; 0 for delta ones).
    #[inline]
    pub fn pdf_li(&self, shapes: &[Shape], p: Vec3A, pl: Vec3A, nl: Vec3A) -> f32 {
        match self {
            Light::Area(l) => l.pdf_li(&shapes[l.prim as usize], p, pl, nl),
            Light::Environment(l) => l.pdf_li(),
            Light::EnvMap(l) => l.pdf_li((pl - p).normalize_or_zero()),
            Light::Point(_) | Light::Spot(_) | Light::Directional(_) => 0.0,
        }
    }

    /// Samples light leaving the source (for photons): `u_pos` places the origin, `u_dir`
    /// picks the direction, `uc` the side of a two-sided emitter; `wl` the photon's wavelengths. Lights at infinity shoot
    /// through a disk covering `sphere`. `None` for samples that carry nothing.
    pub fn sample_le(
        &self,
        shapes: &[Shape],
        sphere: &SceneSphere,
        u_pos: Vec2,
        u_dir: Vec2,
        uc: f32,
        wl: &Wavelengths,
    ) -> Option<EmissionSample> {
        match self {
            Light::Point(l) => l.sample_le(u_dir, wl),
            Light::Spot(l) => l.sample_le(u_dir, wl),
            Light::Area(l) => l.sample_le(&shapes[l.prim as usize], u_pos, u_dir, uc, wl),
            Light::Directional(l) => l.sample_le(sphere, u_pos, wl),
            Light::Environment(l) => l.sample_le(sphere, u_dir, u_pos, wl),
            Light::EnvMap(l) => l.sample_le(sphere, u_dir, u_pos, wl),
        }
    }

    /// True for lights no ray can hit (point, spot, directional).
    #[inline]
    pub fn is_delta(&self) -> bool {
        matches!(self, Light::Point(_) | Light::Spot(_) | Light::Directional(_))
    }

    /// Total emitted power (W), for statistics and light selection; lights at infinity count
    /// what they send into a scene of radius `scene_radius`.
    pub fn power(&self, shapes: &[Shape], scene_radius: f32) -> Spectrum {
        let disk = crate::math::PI * scene_radius * scene_radius;
        match self {
            Light::Spot(l) => l.power(),
            Light::Directional(l) => l.irradiance * disk,
            Light::Environment(l) => l.radiance * (4.0 * crate::math::PI * disk),
            Light::EnvMap(l) => l.average() * (4.0 * crate::math::PI * disk),
            Light::Point(l) => l.intensity * (4.0 * crate::math::PI),
            Light::Area(l) => {
                let sides = if l.two_sided { 2.0 } else { 1.0 };
                l.emission * (crate::math::PI * shapes[l.prim as usize].area() * sides)
            }
        }
    }
}
