//! Materials and their BSDFs, written in the local shading frame.
//!
//! A [`Material`] holds parameters that may be textures; at a hit it becomes a [`Bsdf`] with
//! plain values (`Material::bsdf(uv)`), made of one lobe or a blend of two. Conventions, kept
//! by every BSDF here and by the integrators:
//! - Directions are in the local frame where +z is the shading normal, and both `wo` and
//!   `wi` point *away* from the surface. A direction with z < 0 is on the back side.
//! - `eval` returns the BSDF value f(wo, wi) **without** the cosine factor; the integrator
//!   multiplies by |cos θi|. `pdf` is per unit solid angle of wi.
//! - `sample(wo, uc, u, mode)` takes its random numbers as arguments and returns the weight
//!   f·|cos θi|/pdf. Delta (perfectly specular) lobes have no `eval` or `pdf`: their samples
//!   say `delta` and their pdf is the discrete probability of choosing them. Whitted ray
//!   tracing uses [`Bsdf::specular`] instead, which lists every delta direction.
//! - Two-sided handling: every reflection-only BSDF (diffuse, Phong, mirror, conductor,
//!   plastic) reflects on both sides, evaluated in the hemisphere of wo; dielectrics know
//!   inside from outside by the sign of `wo.z` (the normal points outside).
//! - [`TransportMode`] says whether radiance (from the camera) or importance (from lights,
//!   for photon mapping) is carried: refraction scales radiance by 1/η² but not importance.

mod bsdf;
mod conductor;
mod dielectric;
mod diffuse;
mod fresnel;
mod microfacet;
mod mirror;
mod phong;
mod plastic;
mod rough_dielectric;
mod texture;

#[cfg(test)]
mod chi2;

pub use bsdf::{Bsdf, Lobe};
pub use conductor::{conductor_preset, Conductor};
pub use dielectric::Dielectric;
pub use diffuse::Diffuse;
pub use fresnel::{fresnel_conductor, fresnel_dielectric, fresnel_diffuse_reflectance, reflect, refract};
pub use microfacet::{Ggx, SMOOTH_ALPHA};
pub use mirror::Mirror;
pub use phong::Phong;
pub use plastic::Plastic;
pub use rough_dielectric::RoughDielectric;
pub use texture::Texture;

use crate::math::{Vec2, Vec3A};
use crate::spectrum::{Spectrum, Wavelengths};

/// What a path carries: radiance (camera paths) or importance (light paths, photons).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransportMode {
    /// Paths traced from the camera.
    Radiance,
    /// Paths traced from the lights.
    Importance,
}

/// A sampled direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Direction in the local frame, away from the surface.
    pub wi: Vec3A,
    /// f·|cos θi| / pdf.
    pub weight: Spectrum,
    /// Solid-angle density of `wi`, or the probability of the chosen delta lobe.
    pub pdf: f32,
    /// True when `wi` came from a delta lobe.
    pub delta: bool,
}

impl BsdfSample {
    /// The sample of a non-delta lobe at `wi` with value `f` and density `pdf`: weight
    /// f·|cos θi|/pdf; `None` when the density is zero (or not a number).
    #[inline]
    pub fn smooth(wi: Vec3A, f: Spectrum, pdf: f32) -> Option<BsdfSample> {
        (pdf > 0.0).then(|| BsdfSample {
            wi,
            weight: f * (wi.z.abs() / pdf),
            pdf,
            delta: false,
        })
    }
}

/// One perfectly specular outgoing direction and its weight f·|cos θi|/pdf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularLobe {
    /// Direction in the local frame, away from the surface.
    pub wi: Vec3A,
    /// Throughput weight of the lobe.
    pub weight: Spectrum,
}

/// The specular lobes of a BSDF at one `wo`: at most a reflection and a transmission.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpecularLobes {
    /// Mirror reflection, if any.
    pub reflection: Option<SpecularLobe>,
    /// Refraction, if any (absent under total internal reflection).
    pub transmission: Option<SpecularLobe>,
}

/// The parameters of one lobe, possibly textured.
#[derive(Clone, Debug, PartialEq)]
pub enum LobeMaterial {
    /// Lambertian.
    Diffuse {
        /// Reflectance ρ.
        reflectance: Texture,
    },
    /// Modified Phong.
    Phong {
        /// k_d.
        diffuse: Texture,
        /// k_s.
        specular: Texture,
        /// Exponent n.
        exponent: f32,
    },
    /// Perfect mirror.
    Mirror {
        /// Reflectance R.
        reflectance: Texture,
    },
    /// Smooth or rough dielectric.
    Dielectric {
        /// Relative index η (interior over exterior).
        eta: f32,
        /// GGX roughness (0 = smooth).
        alpha: f32,
    },
    /// Smooth or rough conductor.
    Conductor {
        /// Real index per channel.
        eta: Spectrum,
        /// Absorption per channel.
        k: Spectrum,
        /// GGX roughness.
        alpha: f32,
    },
    /// Diffuse under a dielectric coating.
    Plastic {
        /// Base reflectance.
        diffuse: Texture,
        /// Coating index.
        eta: f32,
        /// Coating roughness.
        alpha: f32,
        /// Precomputed internal diffuse Fresnel reflectance.
        fdr_internal: f32,
    },
}

impl LobeMaterial {
    /// The lobe with its textures looked up at `uv`, its colours as values at the sample's
    /// wavelengths `wl` (a dispersive interface keeps only the hero wavelength in `wl`).
    #[inline]
    pub fn lobe(&self, uv: Vec2, wl: &mut Wavelengths) -> Lobe {
        match self {
            LobeMaterial::Diffuse { reflectance } => Lobe::Diffuse(Diffuse {
                reflectance: wl.reflectance(reflectance.eval(uv)),
            }),
            LobeMaterial::Phong {
                diffuse,
                specular,
                exponent,
            } => Lobe::Phong(Phong {
                diffuse: wl.reflectance(diffuse.eval(uv)),
                specular: wl.reflectance(specular.eval(uv)),
                exponent: *exponent,
            }),
            LobeMaterial::Mirror { reflectance } => Lobe::Mirror(Mirror {
                reflectance: wl.reflectance(reflectance.eval(uv)),
            }),
            LobeMaterial::Dielectric { eta, alpha } => {
                if *alpha < SMOOTH_ALPHA {
                    Lobe::Dielectric(Dielectric { eta: *eta })
                } else {
                    Lobe::RoughDielectric(RoughDielectric {
                        eta: *eta,
                        alpha: *alpha,
                    })
                }
            }
            LobeMaterial::Conductor { eta, k, alpha } => Lobe::Conductor(Conductor {
                eta: wl.unbounded(*eta),
                k: wl.unbounded(*k),
                alpha: *alpha,
            }),
            LobeMaterial::Plastic {
                diffuse,
                eta,
                alpha,
                fdr_internal,
            } => Lobe::Plastic(Plastic {
                diffuse: wl.reflectance(diffuse.eval(uv)),
                eta: *eta,
                alpha: *alpha,
                fdr_internal: *fdr_internal,
            }),
        }
    }

    /// A short lowercase name.
    pub fn kind(&self) -> &'static str {
        match self {
            LobeMaterial::Diffuse { .. } => "diffuse",
            LobeMaterial::Phong { .. } => "phong",
            LobeMaterial::Mirror { .. } => "mirror",
            LobeMaterial::Dielectric { alpha, .. } if *alpha >= SMOOTH_ALPHA => "rough dielectric",
            LobeMaterial::Dielectric { .. } => "dielectric",
            LobeMaterial::Conductor { .. } => "conductor",
            LobeMaterial::Plastic { .. } => "plastic",
        }
    }
}

/// A material: one lobe, or a blend (1 − w)·a + w·b of two.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The (first) lobe.
    pub a: LobeMaterial,
    /// The second lobe and its weight w, for blends.
    pub b: Option<(LobeMaterial, f32)>,
}

impl Material {
    /// A single-lobe material.
    pub fn single(a: LobeMaterial) -> Self {
        Self { a, b: None }
    }

    /// A Lambertian material of constant reflectance.
    pub fn diffuse(reflectance: Spectrum) -> Self {
        Self::single(LobeMaterial::Diffuse {
            reflectance: Texture::Constant(reflectance),
        })
    }

    /// The BSDF at surface coordinates `uv`, at the sample's wavelengths `wl`.
    #[inline]
    pub fn bsdf(&self, uv: Vec2, wl: &mut Wavelengths) -> Bsdf {
        Bsdf {
            a: self.a.lobe(uv, wl),
            b: self.b.as_ref().map(|(m, w)| (m.lobe(uv, wl), *w)),
        }
    }

    /// A short lowercase name for `lancer info`.
    pub fn kind(&self) -> String {
        match &self.b {
            None => self.a.kind().to_string(),
            Some((b, w)) => format!("blend of {} and {} (weight {w})", self.a.kind(), b.kind()),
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
