//! Thin-film coatings in scene files: `thin_film = { thickness = 300.0, ior = 1.5 }` on a
//! `conductor`, `dielectric`, `rough_dielectric` or `plastic`, the thickness in nanometres or a
//! texture `{ type = "bitmap", file = "swirl.png", min = 200.0, max = 800.0 }` (its luminance
//! mapped linearly from [0, 1] to [min, max]); part of [`super::description`].

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;

/// `thin_film = { thickness, ior }`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThinFilmDesc {
    /// Thickness in nm, or a bitmap mapped to a range of thicknesses.
    pub thickness: ThicknessDesc,
    /// Index of the film (default 1.5).
    #[serde(default = "film_ior")]
    pub ior: f32,
}

fn film_ior() -> f32 {
    1.5
}

/// A film's thickness.
#[derive(Clone, Debug, PartialEq)]
pub enum ThicknessDesc {
    /// The same thickness everywhere (nm, ≥ 0).
    Constant(f32),
    /// An image's luminance mapped from \[0, 1\] to \[min, max\] nm.
    Bitmap(BitmapThickness),
}

/// `{ type = "bitmap", file, min, max }`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BitmapThickness {
    /// Must be "bitmap".
    #[serde(rename = "type")]
    pub kind: String,
    /// The image, relative to the scene file.
    pub file: String,
    /// Thickness where the image is black (nm).
    pub min: f32,
    /// Thickness where the image is white (nm).
    pub max: f32,
}

impl<'de> Deserialize<'de> for ThicknessDesc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ThicknessDesc;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a thickness in nanometres or { type = \"bitmap\", file, min, max }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ThicknessDesc, E> {
                let v = v as f32;
                if v.is_finite() && v >= 0.0 {
                    Ok(ThicknessDesc::Constant(v))
                } else {
                    Err(E::custom(format!(
                        "expected a film thickness in nm that is finite and ≥ 0, found {v}"
                    )))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ThicknessDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ThicknessDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<ThicknessDesc, A::Error> {
                let b = BitmapThickness::deserialize(de::value::MapAccessDeserializer::new(m))?;
                if b.kind != "bitmap" {
                    return Err(de::Error::custom(format!(
                        "a film thickness texture has type `bitmap`, found `{}`",
                        b.kind
                    )));
                }
                let ok = |v: f32| v.is_finite() && v >= 0.0;
                if !(ok(b.min) && ok(b.max) && b.min <= b.max) {
                    return Err(de::Error::custom(format!(
                        "a film thickness texture needs 0 ≤ min ≤ max (nm), found min {} and max {}",
                        b.min, b.max
                    )));
                }
                Ok(ThicknessDesc::Bitmap(b))
            }
        }
        d.deserialize_any(V)
    }
}
