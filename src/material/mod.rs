//! Materials and their BSDFs, written in the local shading frame.
//!
//! Conventions (kept by every BSDF here and by the integrators):
//! - Directions are in the local frame where +z is the surface's geometric normal as the
//!   shape defines it (outwards for spheres), and both `wo` and `wi` point *away* from the
//!   surface. A direction with z < 0 is on the back side.
//! - [`Material::eval`] returns the BSDF value f(wo, wi) **without** the cosine factor; the
//!   integrator multiplies by |cos θi|.
//! - Delta (perfectly specular) lobes have no `eval`; [`Material::specular`] lists their
//!   outgoing directions with the weight f·|cos θi|/pdf each carries.
//! - Diffuse and Phong surfaces reflect on both sides; dielectrics know inside from outside
//!   by the sign of `wo.z`.
//! - [`TransportMode`] says whether radiance (from the camera) or importance (from lights,
//!   for photon mapping) is carried: refraction scales radiance by 1/η² but not importance.

mod dielectric;
mod diffuse;
mod fresnel;
mod mirror;
mod phong;

pub use dielectric::Dielectric;
pub use diffuse::Diffuse;
pub use fresnel::{fresnel_dielectric, reflect, refract};
pub use mirror::Mirror;
pub use phong::Phong;

use crate::math::Vec3A;
use crate::spectrum::Spectrum;

/// What a path carries: radiance (camera paths) or importance (light paths, photons).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransportMode {
    /// Paths traced from the camera.
    Radiance,
    /// Paths traced from the lights.
    Importance,
}

/// One perfectly specular outgoing direction and its weight f·|cos θi|/pdf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularLobe {
    /// Direction in the local frame, away from the surface.
    pub wi: Vec3A,
    /// Throughput weight of the lobe.
    pub weight: Spectrum,
}

/// The specular lobes of a material at one `wo`: at most a reflection and a transmission.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpecularLobes {
    /// Mirror reflection, if any.
    pub reflection: Option<SpecularLobe>,
    /// Refraction, if any (absent under total internal reflection).
    pub transmission: Option<SpecularLobe>,
}

/// The closed set of materials.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Lambertian diffuse.
    Diffuse(Diffuse),
    /// Energy-normalised Phong (diffuse + glossy lobe).
    Phong(Phong),
    /// Perfect mirror.
    Mirror(Mirror),
    /// Smooth dielectric (glass, water) with exact Fresnel.
    Dielectric(Dielectric),
}

impl Material {
    /// f(wo, wi) of the non-delta part (zero for purely specular materials).
    #[inline]
    pub fn eval(&self, wo: Vec3A, wi: Vec3A) -> Spectrum {
        match self {
            Material::Diffuse(m) => m.eval(wo, wi),
            Material::Phong(m) => m.eval(wo, wi),
            Material::Mirror(_) | Material::Dielectric(_) => Spectrum::ZERO,
        }
    }

    /// True when the material has a non-delta part that light sampling can reach.
    #[inline]
    pub fn has_smooth_part(&self) -> bool {
        matches!(self, Material::Diffuse(_) | Material::Phong(_))
    }

    /// The delta lobes at `wo` (empty for diffuse and Phong).
    #[inline]
    pub fn specular(&self, wo: Vec3A, mode: TransportMode) -> SpecularLobes {
        match self {
            Material::Mirror(m) => m.specular(wo),
            Material::Dielectric(m) => m.specular(wo, mode),
            Material::Diffuse(_) | Material::Phong(_) => SpecularLobes::default(),
        }
    }

    /// A short lowercase name for `lancer info`.
    pub fn kind(&self) -> &'static str {
        match self {
            Material::Diffuse(_) => "diffuse",
            Material::Phong(_) => "phong",
            Material::Mirror(_) => "mirror",
            Material::Dielectric(_) => "dielectric",
        }
    }
}

/// cos θ of a local direction.
#[inline]
pub fn cos_theta(w: Vec3A) -> f32 {
    w.z
}

/// True when both local directions lie on the same side of the surface.
#[inline]
pub fn same_hemisphere(a: Vec3A, b: Vec3A) -> bool {
    a.z * b.z > 0.0
}
