//! Material and texture tables of the scene format (`[materials.NAME]`), part of
//! [`super::description`].

use super::description::unit;
use super::values::{Bounded, Finite, NonNegative, Positive, Reflectance, Rgb};
use serde::Deserialize;
use toml::Spanned;

/// `type` of a material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaterialKind {
    /// Lambertian.
    Diffuse,
    /// Perfect mirror.
    Mirror,
    /// Smooth glass.
    Dielectric,
    /// Modified Phong.
    Phong,
    /// Metal (smooth or GGX-rough).
    Conductor,
    /// Rough glass (GGX).
    RoughDielectric,
    /// Diffuse under a dielectric coating.
    Plastic,
    /// Weighted mix of two named materials.
    Blend,
    /// A sheet that reflects and transmits without bending rays (soap film, window pane).
    ThinDielectric,
    /// A diffuse base under a dielectric coating, by pbrt-v4's stochastic layered BSDF.
    CoatedDiffuse,
    /// A metal under a dielectric coating, by pbrt-v4's stochastic layered BSDF.
    CoatedConductor,
}

/// `[materials.NAME]`.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialDesc {
    /// `type = "diffuse"`.
    Diffuse(DiffuseDesc),
    /// `type = "mirror"`.
    Mirror(MirrorDesc),
    /// `type = "dielectric"`.
    Dielectric(DielectricDesc),
    /// `type = "phong"`.
    Phong(PhongDesc),
    /// `type = "conductor"`.
    Conductor(ConductorDesc),
    /// `type = "rough_dielectric"`.
    RoughDielectric(RoughDielectricDesc),
    /// `type = "plastic"`.
    Plastic(PlasticDesc),
    /// `type = "blend"`.
    Blend(BlendDesc),
    /// `type = "thin_dielectric"`.
    ThinDielectric(ThinDielectricDesc),
    /// `type = "coated_diffuse"`.
    CoatedDiffuse(CoatedDiffuseDesc),
    /// `type = "coated_conductor"`.
    CoatedConductor(CoatedConductorDesc),
}

/// Coated diffuse (pbrt-v4's `coateddiffuse`): `reflectance` (0.5) under a coating of `ior`
/// (1.5) and roughness `alpha` (0), with a slab of `thickness` (0.01), `albedo` (0) and `g` (0)
/// between, evaluated by random walks of `max_depth` (10) bounces, `samples` (1) per query.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoatedDiffuseDesc {
    /// The base's reflectance.
    #[serde(default = "half_texture")]
    pub reflectance: TextureDesc,
    /// The coating's GGX roughness.
    #[serde(default = "zero")]
    pub alpha: NonNegative,
    /// The coating's index.
    #[serde(default = "glass_ior")]
    pub ior: Positive,
    /// The slab's thickness in mean free paths.
    #[serde(default = "layer_thickness")]
    pub thickness: NonNegative,
    /// The slab's single-scattering albedo.
    #[serde(default = "zero_texture")]
    pub albedo: TextureDesc,
    /// Henyey–Greenstein asymmetry, in (−1, 1).
    #[serde(default = "zero_finite")]
    pub g: Spanned<Finite>,
    /// Most bounces per walk.
    #[serde(default = "layer_depth")]
    pub max_depth: Bounded<1, 1000>,
    /// Walks per evaluation.
    #[serde(default = "layer_samples")]
    pub samples: Bounded<1, 256>,
}

/// Coated conductor (pbrt-v4's `coatedconductor`): a metal (`conductor_preset`, default "Cu",
/// or `conductor_eta` and `conductor_k`; `conductor_alpha` 0) under a coating of `ior` (1.5)
/// and roughness `alpha` (0), with the slab keys of [`CoatedDiffuseDesc`].
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoatedConductorDesc {
    /// The coating's GGX roughness.
    #[serde(default = "zero")]
    pub alpha: NonNegative,
    /// The coating's index.
    #[serde(default = "glass_ior")]
    pub ior: Positive,
    /// Named metal of the base.
    pub conductor_preset: Option<Spanned<String>>,
    /// Real part of the base's index: per channel, or a table.
    pub conductor_eta: Option<Spanned<IndexDesc>>,
    /// Absorption of the base: per channel, or a table.
    pub conductor_k: Option<Spanned<IndexDesc>>,
    /// The base's GGX roughness.
    #[serde(default = "zero")]
    pub conductor_alpha: NonNegative,
    /// The slab's thickness in mean free paths.
    #[serde(default = "layer_thickness")]
    pub thickness: NonNegative,
    /// The slab's single-scattering albedo.
    #[serde(default = "zero_texture")]
    pub albedo: TextureDesc,
    /// Henyey–Greenstein asymmetry, in (−1, 1).
    #[serde(default = "zero_finite")]
    pub g: Spanned<Finite>,
    /// Most bounces per walk.
    #[serde(default = "layer_depth")]
    pub max_depth: Bounded<1, 1000>,
    /// Walks per evaluation.
    #[serde(default = "layer_samples")]
    pub samples: Bounded<1, 256>,
}

fn layer_thickness() -> NonNegative {
    NonNegative(0.01)
}
fn zero_texture() -> TextureDesc {
    TextureDesc::Constant(Reflectance::from_grey(0.0))
}
fn zero_finite() -> Spanned<Finite> {
    Spanned::new(0..0, Finite(0.0))
}
fn layer_depth() -> Bounded<1, 1000> {
    Bounded(10)
}
fn layer_samples() -> Bounded<1, 256> {
    Bounded(1)
}

/// Thin dielectric: `ior` (1.5) and, for interference, `thickness` in nanometres (or a bitmap
/// mapped to a range of thicknesses, as for `thin_film`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThinDielectricDesc {
    /// Index of the sheet (in air).
    #[serde(default = "glass_ior")]
    pub ior: Positive,
    /// Thickness in nm: the sheet interferes with itself; without it, an incoherent sheet.
    pub thickness: Option<super::film_desc::ThicknessDesc>,
}

/// Conductor: `preset` ("Au", "Ag", "Cu", "Al") or `eta` and `k`; `alpha` (0 = smooth).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConductorDesc {
    /// Named metal.
    pub preset: Option<Spanned<String>>,
    /// Real part of the index: per channel, or a table.
    pub eta: Option<Spanned<IndexDesc>>,
    /// Absorption: per channel, or a table.
    pub k: Option<Spanned<IndexDesc>>,
    /// Roughness α (default 0: a smooth metal): a number or a texture.
    #[serde(default = "zero_alpha")]
    pub alpha: AlphaDesc,
    /// α = √(the given alpha) (pbrt-v4's `remaproughness`).
    #[serde(default)]
    pub remap_roughness: bool,
    /// The microfacet distribution: `"ggx"` (default) or `"beckmann"`.
    #[serde(default)]
    pub distribution: DistributionDesc,
    /// A thin film on the surface (`{ thickness, ior }`).
    #[serde(default)]
    pub thin_film: Option<super::film_desc::ThinFilmDesc>,
}

/// A conductor's η or k: a colour (one number or `[r, g, b]`, ≥ 0), or a table
/// `{ wavelengths = [..], values = [..] }` (nm, strictly increasing; values ≥ 0), linear in
/// between and held at the end values outside, which spectral renders evaluate at their
/// wavelengths and RGB renders reduce to its sRGB colour under D65.
#[derive(Clone, Debug, PartialEq)]
pub enum IndexDesc {
    /// Per channel.
    Rgb(Rgb),
    /// A table (checked).
    Table(std::sync::Arc<crate::spectrum::metals::IndexTable>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IndexTableKeys {
    wavelengths: Vec<f32>,
    values: Vec<f32>,
}

impl<'de> Deserialize<'de> for IndexDesc {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{self, MapAccess, SeqAccess, Visitor};
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = IndexDesc;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, [r, g, b] or a table { wavelengths = [..], values = [..] }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<IndexDesc, E> {
                Rgb::deserialize(de::value::F64Deserializer::new(v)).map(IndexDesc::Rgb)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<IndexDesc, E> {
                Rgb::deserialize(de::value::I64Deserializer::new(v)).map(IndexDesc::Rgb)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<IndexDesc, E> {
                Rgb::deserialize(de::value::U64Deserializer::new(v)).map(IndexDesc::Rgb)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, s: A) -> Result<IndexDesc, A::Error> {
                Rgb::deserialize(de::value::SeqAccessDeserializer::new(s)).map(IndexDesc::Rgb)
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<IndexDesc, A::Error> {
                let t = IndexTableKeys::deserialize(de::value::MapAccessDeserializer::new(m))?;
                crate::spectrum::metals::IndexTable::new(t.wavelengths, t.values)
                    .map(|t| IndexDesc::Table(std::sync::Arc::new(t)))
                    .map_err(|e| de::Error::custom(format!("tabulated index: {e}")))
            }
        }
        d.deserialize_any(V)
    }
}

/// Rough dielectric: `ior` (1.5), `ext_ior` (1), `alpha` (0.1).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughDielectricDesc {
    /// Interior index: a number, a glass name or a dispersion formula.
    #[serde(default = "glass_ior_desc")]
    pub ior: super::ior_desc::IorDesc,
    /// Exterior index.
    #[serde(default = "vacuum_ior")]
    pub ext_ior: Positive,
    /// Roughness α (default 0.1): a number or a texture.
    #[serde(default = "tenth_alpha")]
    pub alpha: AlphaDesc,
    /// α = √(the given alpha) (pbrt-v4's `remaproughness`).
    #[serde(default)]
    pub remap_roughness: bool,
    /// The microfacet distribution: `"ggx"` (default) or `"beckmann"`.
    #[serde(default)]
    pub distribution: DistributionDesc,
    /// A thin film on the surface (`{ thickness, ior }`).
    #[serde(default)]
    pub thin_film: Option<super::film_desc::ThinFilmDesc>,
}

/// Plastic: `diffuse` (0.5), `ior` (1.5), `alpha` (0 = smooth coating).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlasticDesc {
    /// Base reflectance.
    #[serde(default = "half_texture")]
    pub diffuse: TextureDesc,
    /// Coating index.
    #[serde(default = "glass_ior")]
    pub ior: Positive,
    /// Coating roughness (default 0): a number or a texture.
    #[serde(default = "zero_alpha")]
    pub alpha: AlphaDesc,
    /// α = √(the given alpha) (pbrt-v4's `remaproughness`).
    #[serde(default)]
    pub remap_roughness: bool,
    /// The microfacet distribution: `"ggx"` (default) or `"beckmann"`.
    #[serde(default)]
    pub distribution: DistributionDesc,
    /// A thin film on the surface (`{ thickness, ior }`).
    #[serde(default)]
    pub thin_film: Option<super::film_desc::ThinFilmDesc>,
}

/// A roughness α: a number ≥ 0, or a texture whose luminance at the hit's uv is α.
#[derive(Clone, Debug, PartialEq)]
pub enum AlphaDesc {
    /// The same α everywhere.
    Number(NonNegative),
    /// α from a texture.
    Texture(ProceduralTexture),
}

fn zero_alpha() -> AlphaDesc {
    AlphaDesc::Number(NonNegative(0.0))
}
fn tenth_alpha() -> AlphaDesc {
    AlphaDesc::Number(NonNegative(0.1))
}

impl<'de> Deserialize<'de> for AlphaDesc {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = AlphaDesc;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a roughness: a number ≥ 0 or a texture table such as { type = \"bitmap\", … }")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<AlphaDesc, E> {
                NonNegative::deserialize(serde::de::value::F64Deserializer::new(v)).map(AlphaDesc::Number)
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<AlphaDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<AlphaDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, m: A) -> Result<AlphaDesc, A::Error> {
                ProceduralTexture::deserialize(serde::de::value::MapAccessDeserializer::new(m)).map(AlphaDesc::Texture)
            }
        }
        d.deserialize_any(V)
    }
}

/// `distribution` of a rough material.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DistributionDesc {
    /// GGX / Trowbridge–Reitz.
    #[default]
    Ggx,
    /// Beckmann.
    Beckmann,
}

impl From<DistributionDesc> for crate::material::Distribution {
    fn from(d: DistributionDesc) -> Self {
        match d {
            DistributionDesc::Ggx => crate::material::Distribution::Ggx,
            DistributionDesc::Beckmann => crate::material::Distribution::Beckmann,
        }
    }
}

/// Blend: `materials = ["a", "b"]` mixed as (1 − weight)·a + weight·b.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlendDesc {
    /// The two named materials (neither may be a blend).
    pub materials: [Spanned<String>; 2],
    /// Weight of the second, in [0, 1] (default 0.5): a number, or a texture whose
    /// luminance is the weight.
    #[serde(default = "half_weight")]
    pub weight: Spanned<TextureDesc>,
}

fn zero() -> NonNegative {
    NonNegative(0.0)
}
fn half_weight() -> Spanned<TextureDesc> {
    Spanned::new(0..0, half_texture())
}
fn half_texture() -> TextureDesc {
    TextureDesc::Constant(half())
}

/// A reflectance: a colour, or a texture table (`checkerboard`, `bitmap`, `scale`, `mix`).
#[derive(Clone, Debug, PartialEq)]
pub enum TextureDesc {
    /// One colour.
    Constant(Reflectance),
    /// A procedural texture.
    Procedural(ProceduralTexture),
}

/// Textures given as tables.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProceduralTexture {
    /// Squares of `color0` and `color1`, `scale` per unit of uv (default 1).
    Checkerboard {
        /// Even squares.
        color0: Reflectance,
        /// Odd squares.
        color1: Reflectance,
        /// Squares per unit of uv.
        #[serde(default = "unit")]
        scale: Positive,
        /// An affine map of the surface's uv before the lookup.
        #[serde(default)]
        to_uv: Option<super::values::UvAffine>,
    },
    /// An image (`.png` sRGB, `.exr`/`.hdr` linear, values clamped to [0, 1]) over uv ∈ \[0,1\]²,
    /// (0, 0) at the bottom left, repeated outside.
    Bitmap {
        /// The image, relative to the scene file.
        file: String,
        /// An affine map of the surface's uv before the lookup.
        #[serde(default)]
        to_uv: Option<super::values::UvAffine>,
    },
    /// `texture` (a colour or a texture) times `scale` (a colour ≥ 0), clamped to [0, 1].
    Scale {
        /// What is scaled.
        texture: Box<TextureDesc>,
        /// The factor per channel.
        scale: super::values::Rgb,
    },
    /// (1 − `amount`)·`color0` + `amount`·`color1` per channel; each a colour or a texture.
    Mix {
        /// Where the amount is 0.
        color0: Box<TextureDesc>,
        /// Where the amount is 1.
        color1: Box<TextureDesc>,
        /// The weight of `color1`, in [0, 1] (default ½).
        #[serde(default = "half_texture_box")]
        amount: Box<TextureDesc>,
    },
}

fn half_texture_box() -> Box<TextureDesc> {
    Box::new(half_texture())
}

impl<'de> Deserialize<'de> for TextureDesc {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = TextureDesc;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a colour (a number or [r, g, b]) or a texture table such as { type = \"checkerboard\", … }",
                )
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<TextureDesc, E> {
                Reflectance::deserialize(serde::de::value::F64Deserializer::new(v)).map(TextureDesc::Constant)
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<TextureDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<TextureDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, s: A) -> Result<TextureDesc, A::Error> {
                Reflectance::deserialize(serde::de::value::SeqAccessDeserializer::new(s)).map(TextureDesc::Constant)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, m: A) -> Result<TextureDesc, A::Error> {
                ProceduralTexture::deserialize(serde::de::value::MapAccessDeserializer::new(m))
                    .map(TextureDesc::Procedural)
            }
        }
        d.deserialize_any(V)
    }
}

/// Lambertian: `reflectance` (default 0.5).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffuseDesc {
    /// Albedo ρ (a colour or a texture).
    #[serde(default = "half_texture")]
    pub reflectance: TextureDesc,
}

/// Mirror: `reflectance` (default 1).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MirrorDesc {
    /// Reflectance R.
    #[serde(default = "one_texture")]
    pub reflectance: TextureDesc,
}

fn one_texture() -> TextureDesc {
    TextureDesc::Constant(one())
}

/// Dielectric: `ior` inside (default 1.5), `ext_ior` outside (default 1).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DielectricDesc {
    /// Interior index of refraction: a number, a glass name or a dispersion formula.
    #[serde(default = "glass_ior_desc")]
    pub ior: super::ior_desc::IorDesc,
    /// Exterior index of refraction.
    #[serde(default = "vacuum_ior")]
    pub ext_ior: Positive,
    /// A thin film on the surface (`{ thickness, ior }`).
    #[serde(default)]
    pub thin_film: Option<super::film_desc::ThinFilmDesc>,
}

/// Phong: `diffuse` (0.5), `specular` (0.2), `exponent` (30); diffuse + specular ≤ 1.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhongDesc {
    /// k_d.
    #[serde(default = "half_texture")]
    pub diffuse: TextureDesc,
    /// k_s.
    #[serde(default = "fifth_texture")]
    pub specular: TextureDesc,
    /// Exponent n.
    #[serde(default = "thirty")]
    pub exponent: Positive,
}

fn half() -> Reflectance {
    Reflectance::from_grey(0.5)
}
fn one() -> Reflectance {
    Reflectance::from_grey(1.0)
}
fn fifth() -> Reflectance {
    Reflectance::from_grey(0.2)
}
fn fifth_texture() -> TextureDesc {
    TextureDesc::Constant(fifth())
}
fn thirty() -> Positive {
    Positive(30.0)
}
fn glass_ior() -> Positive {
    Positive(1.5)
}
fn glass_ior_desc() -> super::ior_desc::IorDesc {
    super::ior_desc::IorDesc::Constant(1.5)
}
fn vacuum_ior() -> Positive {
    Positive(1.0)
}

impl<const M: bool> super::values::Color<M> {
    /// The same value in every channel.
    pub const fn from_grey(v: f32) -> Self {
        super::values::Color([v; 3])
    }
}
