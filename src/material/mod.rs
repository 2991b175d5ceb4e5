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
//!   plastic, the coated layers) reflects on both sides, evaluated in the hemisphere of wo; dielectrics know
//!   inside from outside by the sign of `wo.z` (the normal points outside).
//! - [`TransportMode`] says whether radiance (from the camera) or importance (from lights,
//!   for photon mapping) is carried: refraction scales radiance by 1/η² but not importance.

mod bsdf;
mod coating;
mod conductor;
mod dielectric;
mod diffuse;
mod fresnel;
mod layered;
mod microfacet;
mod mirror;
mod phong;
mod plastic;
mod rough_dielectric;
mod texture;
mod thin_dielectric;
pub mod thin_film;

#[cfg(test)]
mod chi2;

pub use bsdf::{Bsdf, Lobe};
pub use coating::{Coating, FilmMaterial, Thickness};
pub use conductor::{conductor_preset, Conductor};
pub use dielectric::Dielectric;
pub use diffuse::Diffuse;
pub use fresnel::{fresnel_conductor, fresnel_dielectric, fresnel_diffuse_reflectance, reflect, refract};
pub use layered::{Base as LayeredBase, BaseMaterial, Interface as LayeredInterface, Layered};
pub use microfacet::{Beckmann, Distribution, Ggx, Microfacet, SMOOTH_ALPHA};
pub use mirror::Mirror;
pub use phong::Phong;
pub use plastic::Plastic;
pub use rough_dielectric::RoughDielectric;
pub use texture::{Texture, UvTransform};
pub use thin_dielectric::ThinDielectric;

use crate::math::{Vec2, Vec3A};
use crate::spectrum::{RgbSpectrum, Spectrum, Wavelengths};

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
        /// Relative index η (interior over exterior); for a dispersive glass, at 550 nm (what
        /// RGB renders use).
        eta: f32,
        /// Roughness (0 = smooth).
        alpha: f32,
        /// A texture of α, in place of `alpha`.
        alpha_map: Option<Box<RoughnessMap>>,
        /// The microfacet distribution of a rough interface.
        distribution: Distribution,
        /// The index as a function of the wavelength, for spectral renders.
        dispersion: Option<Dispersion>,
        /// A thin film on the interface.
        film: Option<FilmMaterial>,
    },
    /// Smooth or rough conductor.
    Conductor {
        /// Real index per channel.
        eta: Spectrum,
        /// Absorption per channel.
        k: Spectrum,
        /// The complex index in spectral renders.
        spectral: MetalIndex,
        /// A thin film on the metal.
        film: Option<FilmMaterial>,
        /// Roughness.
        alpha: f32,
        /// A texture of α, in place of `alpha`.
        alpha_map: Option<Box<RoughnessMap>>,
        /// The microfacet distribution.
        distribution: Distribution,
    },
    /// A sheet that reflects and transmits without bending rays.
    ThinDielectric {
        /// Index of the sheet.
        ior: f32,
        /// Thickness (nm) for interference, `None` for an incoherent sheet.
        thickness: Option<Thickness>,
    },
    /// Diffuse under a dielectric coating.
    Plastic {
        /// Base reflectance.
        diffuse: Texture,
        /// Coating index.
        eta: f32,
        /// Coating roughness.
        alpha: f32,
        /// A texture of α, in place of `alpha`.
        alpha_map: Option<Box<RoughnessMap>>,
        /// The coating's microfacet distribution.
        distribution: Distribution,
        /// Precomputed internal diffuse Fresnel reflectance.
        fdr_internal: f32,
        /// A thin film on the coating.
        film: Option<FilmMaterial>,
    },
    /// A dielectric coating over a diffuse or metal base with a scattering slab between, by
    /// pbrt-v4's stochastic random walk (`coated_diffuse`, `coated_conductor`).
    Layered {
        /// The coating's index over the outside's.
        eta: f32,
        /// The coating's GGX roughness (0 = smooth).
        alpha: f32,
        /// The base.
        base: BaseMaterial,
        /// The slab's thickness in mean free paths.
        thickness: f32,
        /// The slab's single-scattering albedo (0: it only absorbs).
        albedo: Texture,
        /// Henyey–Greenstein asymmetry of the slab's medium.
        g: f32,
        /// Most bounces per random walk.
        max_depth: u32,
        /// Walks per evaluation.
        samples: u32,
    },
}

/// A roughness that varies over the surface: α is the luminance of a texture at the hit's uv,
/// or its square root (pbrt-v4's `remaproughness`).
#[derive(Clone, Debug, PartialEq)]
pub struct RoughnessMap {
    /// The texture.
    pub texture: Texture,
    /// α = √(luminance) rather than the luminance.
    pub remap: bool,
}

impl RoughnessMap {
    /// α at surface coordinates `uv`.
    #[inline]
    pub fn at(&self, uv: Vec2) -> f32 {
        let v = self.texture.eval(uv).luminance().max(0.0);
        if self.remap {
            v.sqrt()
        } else {
            v
        }
    }
}

/// α at `uv`: the map's, else the constant.
#[inline]
fn alpha_at(alpha: f32, map: &Option<Box<RoughnessMap>>, uv: Vec2) -> f32 {
    match map {
        Some(m) => m.at(uv),
        None => alpha,
    }
}

impl LobeMaterial {
    /// The lobe with its textures looked up at `uv`, its colours as values at the sample's
    /// wavelengths `wl` (a dispersive interface keeps only the hero wavelength in `wl`).
    #[inline]
    pub fn lobe(&self, uv: Vec2, wl: &mut Wavelengths) -> Lobe {
        match self {
            LobeMaterial::Diffuse { reflectance } => Lobe::Diffuse(Diffuse {
                reflectance: reflectance.eval_at(uv, wl),
            }),
            LobeMaterial::Phong {
                diffuse,
                specular,
                exponent,
            } => Lobe::Phong(Phong {
                diffuse: diffuse.eval_at(uv, wl),
                specular: specular.eval_at(uv, wl),
                exponent: *exponent,
            }),
            LobeMaterial::Mirror { reflectance } => Lobe::Mirror(Mirror {
                reflectance: reflectance.eval_at(uv, wl),
            }),
            LobeMaterial::Dielectric {
                eta,
                alpha,
                alpha_map,
                distribution,
                dispersion,
                film,
            } => {
                let alpha = &alpha_at(*alpha, alpha_map, uv);
                // A dispersive glass bends each wavelength its own way: the path follows the
                // hero wavelength only from here on (pbrt-v4 terminates the others too).
                let eta = match (dispersion, wl.hero()) {
                    (Some(d), Some(hero)) => {
                        wl.terminate_secondary();
                        d.eta(hero)
                    }
                    _ => *eta,
                };
                let film = film.as_ref().map(|f| f.coating(uv, wl));
                if *alpha < SMOOTH_ALPHA {
                    Lobe::Dielectric(Dielectric { eta, film })
                } else {
                    Lobe::RoughDielectric(RoughDielectric {
                        eta,
                        alpha: *alpha,
                        distribution: *distribution,
                        film,
                    })
                }
            }
            LobeMaterial::ThinDielectric { ior, thickness } => Lobe::ThinDielectric(ThinDielectric {
                ior: *ior,
                thickness: thickness.as_ref().map(|t| t.at(uv)),
                lambda: match wl {
                    Wavelengths::Rgb => None,
                    Wavelengths::Sampled(s) => Some(s.lambda),
                },
            }),
            LobeMaterial::Conductor {
                eta,
                k,
                spectral,
                alpha,
                alpha_map,
                distribution,
                film,
            } => {
                let alpha = &alpha_at(*alpha, alpha_map, uv);
                let (eta, k) = match wl {
                    Wavelengths::Rgb => (*eta, *k),
                    Wavelengths::Sampled(s) => spectral.at(s),
                };
                Lobe::Conductor(Conductor {
                    eta,
                    k,
                    alpha: *alpha,
                    distribution: *distribution,
                    film: film.as_ref().map(|f| f.coating(uv, wl)),
                })
            }
            LobeMaterial::Plastic {
                diffuse,
                eta,
                alpha,
                alpha_map,
                distribution,
                fdr_internal,
                film,
            } => Lobe::Plastic(Plastic {
                diffuse: diffuse.eval_at(uv, wl),
                eta: *eta,
                alpha: alpha_at(*alpha, alpha_map, uv),
                distribution: *distribution,
                fdr_internal: *fdr_internal,
                film: film.as_ref().map(|f| f.coating(uv, wl)),
            }),
            LobeMaterial::Layered {
                eta,
                alpha,
                base,
                thickness,
                albedo,
                g,
                max_depth,
                samples,
            } => Lobe::Layered(Layered {
                interface: LayeredInterface {
                    eta: *eta,
                    alpha: *alpha,
                },
                base: base.at(uv, wl),
                thickness: thickness.max(f32::MIN_POSITIVE),
                albedo: albedo.eval_at(uv, wl),
                g: *g,
                max_depth: *max_depth,
                samples: *samples,
            }),
        }
    }

    /// A short lowercase name.
    pub fn kind(&self) -> &'static str {
        match self {
            LobeMaterial::Diffuse { .. } => "diffuse",
            LobeMaterial::Phong { .. } => "phong",
            LobeMaterial::Mirror { .. } => "mirror",
            LobeMaterial::Dielectric { alpha, alpha_map, .. } if *alpha >= SMOOTH_ALPHA || alpha_map.is_some() => {
                "rough dielectric"
            }
            LobeMaterial::Dielectric { .. } => "dielectric",
            LobeMaterial::Conductor { .. } => "conductor",
            LobeMaterial::ThinDielectric { thickness: None, .. } => "thin dielectric",
            LobeMaterial::ThinDielectric { .. } => "thin dielectric film",
            LobeMaterial::Plastic { .. } => "plastic",
            LobeMaterial::Layered {
                base: BaseMaterial::Diffuse { .. },
                ..
            } => "coated diffuse",
            LobeMaterial::Layered { .. } => "coated conductor",
        }
    }

    /// The kind with what spectral rendering changes about it, for `lancer info`: dispersion
    /// (and the 550 nm index RGB renders use), thin films, measured metal spectra.
    pub fn describe(&self) -> String {
        let film_note = |f: &Option<FilmMaterial>| {
            f.as_ref().map(|f| {
                let t = match &f.thickness {
                    Thickness::Constant(t) => format!("{t} nm"),
                    Thickness::Texture { min, max, .. } => format!("{min}-{max} nm from a texture"),
                };
                format!("under a thin film of index {} and {t}", f.ior)
            })
        };
        let mut notes = Vec::new();
        match self {
            LobeMaterial::Dielectric {
                eta, dispersion, film, ..
            } => {
                if dispersion.is_some() {
                    notes.push(format!(
                        "dispersive: spectral renders refract each wavelength by its own index, RGB renders use the 550 nm index (relative η {eta:.4})"
                    ));
                }
                notes.extend(film_note(film));
            }
            LobeMaterial::Conductor { spectral, film, .. } => {
                notes.extend(spectral.note());
                notes.extend(film_note(film));
            }
            LobeMaterial::Plastic { film, .. } => notes.extend(film_note(film)),
            LobeMaterial::Layered {
                base,
                max_depth,
                samples,
                ..
            } => {
                notes.push(format!(
                    "stochastic layered BSDF: {samples} walk(s) of at most {max_depth} bounces per evaluation"
                ));
                if let BaseMaterial::Conductor { spectral, .. } = base {
                    notes.extend(spectral.note());
                }
            }
            LobeMaterial::ThinDielectric {
                thickness: Some(Thickness::Texture { min, max, .. }),
                ..
            } => notes.push(format!("{min}-{max} nm from a texture")),
            LobeMaterial::ThinDielectric {
                thickness: Some(Thickness::Constant(t)),
                ..
            } => notes.push(format!("{t} nm")),
            _ => {}
        }
        if notes.is_empty() {
            self.kind().to_string()
        } else {
            format!("{} ({})", self.kind(), notes.join("; "))
        }
    }
}

/// A dielectric's index as a function of the wavelength: interior over exterior.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dispersion {
    /// The interior index.
    pub ior: crate::scene::ior_desc::IorDesc,
    /// The exterior index (constant).
    pub ext_ior: f32,
}

impl Dispersion {
    /// The dispersion of `ior` against `ext_ior`, `None` when the index is constant.
    pub fn of(ior: crate::scene::ior_desc::IorDesc, ext_ior: f32) -> Option<Self> {
        ior.is_dispersive().then_some(Dispersion { ior, ext_ior })
    }

    /// The relative index at `lambda` nm.
    #[inline]
    pub fn eta(&self, lambda: f32) -> f32 {
        self.ior.at(lambda) / self.ext_ior
    }
}

/// A conductor's complex index η + i·k in spectral renders.
#[derive(Clone, Debug, PartialEq)]
pub enum MetalIndex {
    /// Upsampled from RGB values.
    Rgb {
        /// η.
        eta: RgbSpectrum,
        /// k.
        k: RgbSpectrum,
    },
    /// Measured spectra of a preset metal.
    Measured(crate::spectrum::metals::MetalSpectrum),
    /// η and k given by the scene, at least one of them as a table.
    Tabulated {
        /// η.
        eta: IndexSpectrum,
        /// k.
        k: IndexSpectrum,
    },
}

/// One of a conductor's η and k in spectral renders: a table, or upsampled from RGB.
#[derive(Clone, Debug, PartialEq)]
pub enum IndexSpectrum {
    /// Piecewise linear, the end values held outside the table.
    Table(std::sync::Arc<crate::spectrum::metals::IndexTable>),
    /// Upsampled from an RGB value (an unbounded spectrum).
    Rgb(RgbSpectrum),
}

impl IndexSpectrum {
    /// The values at the four wavelengths.
    #[inline]
    pub fn at(&self, s: &crate::spectrum::SampledWavelengths) -> Spectrum {
        match self {
            IndexSpectrum::Table(t) => Spectrum::lanes(s.lambda.to_array().map(|l| t.value(l))),
            IndexSpectrum::Rgb(u) => u.at(&Wavelengths::Sampled(*s)),
        }
    }
}

impl MetalIndex {
    /// Upsampled from RGB η and k (unbounded spectra).
    pub fn rgb(eta: Spectrum, k: Spectrum) -> Self {
        MetalIndex::Rgb {
            eta: RgbSpectrum::unbounded(eta),
            k: RgbSpectrum::unbounded(k),
        }
    }

    /// What `lancer info` says of the index, when it is not upsampled RGB.
    fn note(&self) -> Option<String> {
        match self {
            MetalIndex::Rgb { .. } => None,
            MetalIndex::Measured(_) => Some("measured η and k spectra in spectral renders".into()),
            MetalIndex::Tabulated { .. } => Some("tabulated η and k spectra in spectral renders".into()),
        }
    }

    /// (η, k) at the four wavelengths.
    #[inline]
    pub fn at(&self, s: &crate::spectrum::SampledWavelengths) -> (Spectrum, Spectrum) {
        match self {
            MetalIndex::Rgb { eta, k } => {
                let wl = Wavelengths::Sampled(*s);
                (eta.at(&wl), k.at(&wl))
            }
            MetalIndex::Measured(m) => {
                let ek = s.lambda.to_array().map(|l| m.eta_k(l));
                (Spectrum::lanes(ek.map(|e| e.0)), Spectrum::lanes(ek.map(|e| e.1)))
            }
            MetalIndex::Tabulated { eta, k } => (eta.at(s), k.at(s)),
        }
    }
}

/// A material: one lobe, or a blend (1 − w)·a + w·b of two.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The (first) lobe.
    pub a: LobeMaterial,
    /// The second lobe and its weight w, for blends.
    pub b: Option<(LobeMaterial, BlendWeight)>,
}

/// The weight w ∈ \[0, 1\] of a blend's second lobe: one number, or a texture's luminance at
/// the hit's uv (Mitsuba's `blendbsdf` reads a texture for a float so).
#[derive(Clone, Debug, PartialEq)]
pub enum BlendWeight {
    /// The same weight everywhere.
    Constant(f32),
    /// The luminance of a texture, clamped to \[0, 1\].
    Texture(Texture),
}

impl BlendWeight {
    /// w at surface coordinates `uv`.
    #[inline]
    pub fn at(&self, uv: Vec2) -> f32 {
        match self {
            BlendWeight::Constant(w) => *w,
            BlendWeight::Texture(t) => t.eval(uv).luminance().clamp(0.0, 1.0),
        }
    }
}

impl std::fmt::Display for BlendWeight {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            BlendWeight::Constant(w) => write!(f, "{w}"),
            BlendWeight::Texture(_) => f.write_str("textured"),
        }
    }
}

impl Material {
    /// A single-lobe material.
    pub fn single(a: LobeMaterial) -> Self {
        Self { a, b: None }
    }

    /// A Lambertian material of constant reflectance.
    pub fn diffuse(reflectance: Spectrum) -> Self {
        Self::single(LobeMaterial::Diffuse {
            reflectance: Texture::constant(reflectance),
        })
    }

    /// The BSDF at surface coordinates `uv`, at the sample's wavelengths `wl`.
    #[inline]
    pub fn bsdf(&self, uv: Vec2, wl: &mut Wavelengths) -> Bsdf {
        Bsdf {
            a: self.a.lobe(uv, wl),
            b: self.b.as_ref().map(|(m, w)| (m.lobe(uv, wl), w.at(uv))),
        }
    }

    /// A short lowercase name for `lancer info`.
    pub fn kind(&self) -> String {
        match &self.b {
            None => self.a.describe(),
            Some((b, w)) => format!("blend of {} and {} (weight {w})", self.a.describe(), b.describe()),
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
