//! Materials of a scene file: `[materials.NAME]` tables (and their textures, thin films and
//! images) turned into render-ready [`Material`]s, blends resolved; part of the loader.

use super::description::*;
use super::error::SpanError;
use super::ior_desc::RGB_IOR_WAVELENGTH;
use crate::image::Image;
use crate::material::{
    conductor_preset, fresnel_diffuse_reflectance, BaseMaterial, BlendWeight, Dispersion, Distribution, FilmMaterial,
    LobeMaterial, Material, MetalIndex, RoughnessMap, Texture, Thickness,
};
use crate::spectrum::{RgbSpectrum, Spectrum};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Spanned;

/// Images read so far, by path, and the folder relative paths start from.
pub(super) struct ImageCache<'a> {
    /// The scene file's folder.
    pub dir: &'a Path,
    /// Images by path.
    pub images: HashMap<PathBuf, Arc<Image>>,
    /// The scene's limits and memory, checked before each image is read.
    pub budget: &'a std::cell::RefCell<super::limits::Budget>,
}

impl ImageCache<'_> {
    /// The image `file` (relative to the scene), read once.
    pub fn get(&mut self, file: &str, span: std::ops::Range<usize>) -> Result<Arc<Image>, SpanError> {
        let path = self.dir.join(file);
        if let Some(img) = self.images.get(&path) {
            return Ok(img.clone());
        }
        let budget = self.budget;
        let check = |w: u64, h: u64| budget.borrow().check_image(w, h);
        let img = Image::load_checked(&path, &check)
            .map_err(|e| SpanError::new(span, format!("cannot load the image: {e}")))?;
        budget.borrow_mut().add_image(img.width as u64, img.height as u64);
        let img = Arc::new(img);
        self.images.insert(path, img.clone());
        Ok(img)
    }
}

fn texture(t: &TextureDesc, images: &mut ImageCache, span: &std::ops::Range<usize>) -> Result<Texture, SpanError> {
    Ok(match t {
        TextureDesc::Constant(c) => Texture::constant(c.spectrum()),
        TextureDesc::Procedural(ProceduralTexture::Checkerboard {
            color0,
            color1,
            scale,
            to_uv,
        }) => mapped(
            Texture::Checkerboard {
                color0: RgbSpectrum::reflectance(color0.spectrum()),
                color1: RgbSpectrum::reflectance(color1.spectrum()),
                scale: scale.0,
            },
            to_uv,
        ),
        TextureDesc::Procedural(ProceduralTexture::Bitmap { file, to_uv }) => {
            mapped(Texture::Image(images.get(file, span.clone())?), to_uv)
        }
        TextureDesc::Procedural(ProceduralTexture::Scale { texture: t, scale }) => Texture::Scaled {
            texture: Box::new(texture(t, images, span)?),
            scale: scale.spectrum(),
        },
        TextureDesc::Procedural(ProceduralTexture::Mix { color0, color1, amount }) => Texture::Mix {
            texture0: Box::new(texture(color0, images, span)?),
            texture1: Box::new(texture(color1, images, span)?),
            amount: Box::new(texture(amount, images, span)?),
        },
    })
}

/// A roughness: a constant α (√ of the value with `remap`), or a texture map of it.
fn roughness(
    a: &AlphaDesc,
    remap: bool,
    texture: &mut impl FnMut(&TextureDesc) -> Result<Texture, SpanError>,
) -> Result<(f32, Option<Box<RoughnessMap>>), SpanError> {
    Ok(match a {
        AlphaDesc::Number(n) => (if remap { n.0.sqrt() } else { n.0 }, None),
        AlphaDesc::Texture(t) => (
            0.0,
            Some(Box::new(RoughnessMap {
                texture: texture(&TextureDesc::Procedural(t.clone()))?,
                remap,
            })),
        ),
    })
}

/// `t` looked up at `to_uv` of the surface's uv, when one is given.
fn mapped(t: Texture, to_uv: &Option<crate::scene::values::UvAffine>) -> Texture {
    match to_uv {
        Some(m) => Texture::Mapped {
            texture: Box::new(t),
            to_uv: crate::material::UvTransform(m.0),
        },
        None => t,
    }
}

/// The thin film of a material, its index taken relative to the exterior's `ext_ior`.
fn film(
    f: &Option<super::film_desc::ThinFilmDesc>,
    ext_ior: f32,
    images: &mut ImageCache,
    span: &std::ops::Range<usize>,
) -> Result<Option<FilmMaterial>, SpanError> {
    let Some(f) = f else { return Ok(None) };
    if !(f.ior.is_finite() && f.ior > 0.0) {
        return Err(SpanError::new(
            span.clone(),
            format!("a thin film's `ior` must be a positive number, found {}", f.ior),
        ));
    }
    Ok(Some(FilmMaterial {
        ior: f.ior / ext_ior,
        thickness: thickness(&f.thickness, images, span)?,
    }))
}

/// A film's thickness, its bitmap read.
fn thickness(
    t: &super::film_desc::ThicknessDesc,
    images: &mut ImageCache,
    span: &std::ops::Range<usize>,
) -> Result<Thickness, SpanError> {
    use super::film_desc::ThicknessDesc;
    Ok(match t {
        ThicknessDesc::Constant(t) => Thickness::Constant(*t),
        ThicknessDesc::Bitmap(b) => Thickness::Texture {
            texture: Texture::Image(images.get(&b.file, span.clone())?),
            min: b.min,
            max: b.max,
        },
    })
}

/// The lobe of a non-blend material (`None` for blends, which `build_materials` resolves).
fn build_lobe(m: &Located<MaterialDesc>, images: &mut ImageCache) -> Result<Option<LobeMaterial>, SpanError> {
    let span = &m.span;
    let film_of =
        |f: &Option<super::film_desc::ThinFilmDesc>, ext: f32, images: &mut ImageCache| film(f, ext, images, span);
    let sheet = match &m.value {
        MaterialDesc::ThinDielectric(d) => match &d.thickness {
            Some(t) => Some(thickness(t, images, span)?),
            None => None,
        },
        _ => None,
    };
    let films = match &m.value {
        MaterialDesc::Dielectric(d) => film_of(&d.thin_film, d.ext_ior.0, images)?,
        MaterialDesc::RoughDielectric(d) => film_of(&d.thin_film, d.ext_ior.0, images)?,
        MaterialDesc::Conductor(c) => film_of(&c.thin_film, 1.0, images)?,
        MaterialDesc::Plastic(p) => film_of(&p.thin_film, 1.0, images)?,
        _ => None,
    };
    let mut texture = |t: &TextureDesc| texture(t, images, span);
    Ok(Some(match &m.value {
        MaterialDesc::Diffuse(d) => LobeMaterial::Diffuse {
            reflectance: texture(&d.reflectance)?,
        },
        MaterialDesc::Mirror(d) => LobeMaterial::Mirror {
            reflectance: texture(&d.reflectance)?,
        },
        MaterialDesc::Dielectric(d) => LobeMaterial::Dielectric {
            eta: d.ior.at(RGB_IOR_WAVELENGTH) / d.ext_ior.0,
            alpha: 0.0,
            alpha_map: None,
            distribution: Distribution::Ggx,
            dispersion: Dispersion::of(d.ior, d.ext_ior.0),
            film: films,
        },
        MaterialDesc::RoughDielectric(d) => {
            let (alpha, alpha_map) = roughness(&d.alpha, d.remap_roughness, &mut texture)?;
            LobeMaterial::Dielectric {
                eta: d.ior.at(RGB_IOR_WAVELENGTH) / d.ext_ior.0,
                alpha,
                alpha_map,
                distribution: d.distribution.into(),
                dispersion: Dispersion::of(d.ior, d.ext_ior.0),
                film: films,
            }
        }
        MaterialDesc::Phong(p) => {
            let (kd, ks) = (texture(&p.diffuse)?, texture(&p.specular)?);
            let sum = match (&kd, &ks) {
                (Texture::Constant(a), Texture::Constant(b)) => (a.rgb + b.rgb).max_component(),
                _ => kd.max_value() + ks.max_value(),
            };
            if sum > 1.0 + 1e-6 {
                return Err(SpanError::new(
                    m.span.clone(),
                    format!(
                        "phong: diffuse + specular must not exceed 1 in any channel (energy conservation), found {sum}"
                    ),
                ));
            }
            LobeMaterial::Phong {
                diffuse: kd,
                specular: ks,
                exponent: p.exponent.0,
            }
        }
        MaterialDesc::Conductor(c) => {
            let (eta, k, spectral) = metal(
                &c.preset,
                &c.eta,
                &c.k,
                span,
                "a conductor needs either `preset` or both `eta` and `k`",
            )?;
            let (alpha, alpha_map) = roughness(&c.alpha, c.remap_roughness, &mut texture)?;
            LobeMaterial::Conductor {
                eta,
                k,
                spectral,
                alpha,
                alpha_map,
                distribution: c.distribution.into(),
                film: films,
            }
        }
        MaterialDesc::ThinDielectric(d) => LobeMaterial::ThinDielectric {
            ior: d.ior.0,
            thickness: sheet,
        },
        MaterialDesc::Plastic(p) => {
            let eta = p.ior.0;
            let (alpha, alpha_map) = roughness(&p.alpha, p.remap_roughness, &mut texture)?;
            LobeMaterial::Plastic {
                diffuse: texture(&p.diffuse)?,
                eta,
                alpha,
                alpha_map,
                distribution: p.distribution.into(),
                fdr_internal: fresnel_diffuse_reflectance(1.0 / eta),
                film: films,
            }
        }
        MaterialDesc::CoatedDiffuse(d) => LobeMaterial::Layered {
            eta: d.ior.0,
            alpha: d.alpha.0,
            base: BaseMaterial::Diffuse {
                reflectance: texture(&d.reflectance)?,
            },
            thickness: d.thickness.0,
            albedo: texture(&d.albedo)?,
            g: asymmetry(&d.g)?,
            max_depth: d.max_depth.0,
            samples: d.samples.0,
        },
        MaterialDesc::CoatedConductor(d) => {
            // pbrt-v4's default base is copper.
            let copper = Spanned::new(span.clone(), "Cu".to_string());
            let preset = match (&d.conductor_preset, &d.conductor_eta, &d.conductor_k) {
                (None, None, None) => Some(copper),
                (p, _, _) => p.clone(),
            };
            let (eta, k, spectral) = metal(
                &preset,
                &d.conductor_eta,
                &d.conductor_k,
                span,
                "a coated conductor needs either `conductor_preset` or both `conductor_eta` and `conductor_k`",
            )?;
            LobeMaterial::Layered {
                eta: d.ior.0,
                alpha: d.alpha.0,
                base: BaseMaterial::Conductor {
                    eta,
                    k,
                    spectral,
                    alpha: d.conductor_alpha.0,
                },
                thickness: d.thickness.0,
                albedo: texture(&d.albedo)?,
                g: asymmetry(&d.g)?,
                max_depth: d.max_depth.0,
                samples: d.samples.0,
            }
        }
        MaterialDesc::Blend(_) => return Ok(None),
    }))
}

/// A Henyey–Greenstein asymmetry, checked to lie in (−1, 1).
fn asymmetry(g: &Spanned<crate::scene::values::Finite>) -> Result<f32, SpanError> {
    let v = g.get_ref().0;
    if v.abs() >= 1.0 {
        return Err(SpanError::new(
            g.span(),
            format!("expected a Henyey-Greenstein asymmetry g with -1 < g < 1, found {v}"),
        ));
    }
    Ok(v)
}

/// A metal's (η, k) for RGB renders and its index for spectral ones, from a preset name or
/// explicit η and k; `missing` is the error when neither (or only one of η, k) is given.
fn metal(
    preset: &Option<Spanned<String>>,
    eta: &Option<Spanned<crate::scene::material_desc::IndexDesc>>,
    k: &Option<Spanned<crate::scene::material_desc::IndexDesc>>,
    span: &std::ops::Range<usize>,
    missing: &str,
) -> Result<(Spectrum, Spectrum, MetalIndex), SpanError> {
    match (preset, eta, k) {
        (Some(p), None, None) => {
            let (eta, k) = conductor_preset(p.get_ref()).ok_or_else(|| {
                SpanError::new(
                    p.span(),
                    format!(
                        "unknown conductor preset `{}`, expected one of `Au`, `Ag`, `Cu`, `Al`",
                        p.get_ref()
                    ),
                )
            })?;
            let measured = crate::spectrum::metals::metal(p.get_ref()).map(MetalIndex::Measured);
            Ok((eta, k, measured.unwrap_or(MetalIndex::rgb(eta, k))))
        }
        (None, Some(eta), Some(k)) => {
            use crate::material::IndexSpectrum;
            use crate::scene::material_desc::IndexDesc;
            // RGB renders use a table's sRGB colour, clamped as the importers clamp RGB
            // indices (η ≥ 10⁻⁴, k ≥ 0); spectral renders the table itself.
            let rgb = |d: &IndexDesc, min: f32| match d {
                IndexDesc::Rgb(c) => c.spectrum(),
                IndexDesc::Table(t) => Spectrum::from_array(t.rgb().map(|c| c.max(min))),
            };
            let (eta_rgb, k_rgb) = (rgb(eta.get_ref(), 1e-4), rgb(k.get_ref(), 0.0));
            let spectral = match (eta.get_ref(), k.get_ref()) {
                (IndexDesc::Rgb(_), IndexDesc::Rgb(_)) => MetalIndex::rgb(eta_rgb, k_rgb),
                (e, k) => {
                    let spectrum = |d: &IndexDesc, rgb: Spectrum| match d {
                        IndexDesc::Rgb(_) => IndexSpectrum::Rgb(crate::spectrum::RgbSpectrum::unbounded(rgb)),
                        IndexDesc::Table(t) => IndexSpectrum::Table(t.clone()),
                    };
                    MetalIndex::Tabulated {
                        eta: spectrum(e, eta_rgb),
                        k: spectrum(k, k_rgb),
                    }
                }
            };
            Ok((eta_rgb, k_rgb, spectral))
        }
        _ => Err(SpanError::new(span.clone(), missing.to_string())),
    }
}

/// Materials, their names, and the index of each name.
pub(super) type MaterialTable = (Vec<Material>, Vec<String>, HashMap<String, u32>);

/// All named materials, blends resolved to the lobes they name.
pub(super) fn build_materials(descs: &[NamedMaterial], images: &mut ImageCache) -> Result<MaterialTable, SpanError> {
    let mut lobes: HashMap<&str, LobeMaterial> = HashMap::new();
    for (name, m) in descs {
        if let Some(l) = build_lobe(m, images)? {
            lobes.insert(name.get_ref().as_str(), l);
        }
    }
    let mut materials = Vec::new();
    let mut names = Vec::new();
    let mut by_name = HashMap::new();
    for (name, m) in descs {
        let material = match &m.value {
            MaterialDesc::Blend(b) => {
                let find = |n: &Spanned<String>| {
                    lobes.get(n.get_ref().as_str()).cloned().ok_or_else(|| {
                        let what = if descs.iter().any(|(d, _)| d.get_ref() == n.get_ref()) {
                            "is itself a blend (blends of blends are not supported)"
                        } else {
                            "is not defined"
                        };
                        SpanError::new(n.span(), format!("blend: material `{}` {what}", n.get_ref()))
                    })
                };
                let w = match b.weight.get_ref() {
                    TextureDesc::Constant(c) if c.0[0] == c.0[1] && c.0[1] == c.0[2] => BlendWeight::Constant(c.0[0]),
                    t => BlendWeight::Texture(texture(t, images, &b.weight.span())?),
                };
                Material {
                    a: find(&b.materials[0])?,
                    b: Some((find(&b.materials[1])?, w)),
                }
            }
            _ => Material::single(lobes[name.get_ref().as_str()].clone()),
        };
        by_name.insert(name.get_ref().clone(), materials.len() as u32);
        materials.push(material);
        names.push(name.get_ref().clone());
    }
    Ok((materials, names, by_name))
}
