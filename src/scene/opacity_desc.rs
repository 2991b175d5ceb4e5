//! A shape's `opacity` key (the scene format's side of [`crate::shape::Opacity`]): a number
//! from 0 to 1, or a table `{ type = "checkerboard", value0, value1, scale }` or
//! `{ type = "bitmap", file, channel }`.

use super::values::{Positive, Probability};
use serde::Deserialize;

/// `opacity = …` of a `[[shapes]]` entry.
#[derive(Clone, Debug, PartialEq)]
pub enum OpacityDesc {
    /// One α everywhere.
    Constant(Probability),
    /// α from a table.
    Texture(OpacityTexture),
}

/// Which channel of an image gives α.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaskChannel {
    /// The alpha channel when the image has one that is not 1 everywhere, else the luminance.
    #[default]
    Auto,
    /// The alpha channel (1 where the image has none).
    Alpha,
    /// Y of the colour channels (Rec. 709 weights), as Mitsuba's `mask` reads a bitmap.
    Luminance,
    /// The first channel, as pbrt-v4's float `imagemap` reads an image.
    Red,
    /// The second channel.
    Green,
    /// The third channel.
    Blue,
}

/// Opacity given as a table.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum OpacityTexture {
    /// α = `value0` on the even squares, `value1` on the odd ones, `scale` squares per unit
    /// of uv (default 1), as the checkerboard texture.
    Checkerboard {
        /// α of the even squares.
        value0: Probability,
        /// α of the odd squares.
        value1: Probability,
        /// Squares per unit of uv.
        #[serde(default = "unit")]
        scale: Positive,
    },
    /// One channel of an image over uv ∈ \[0,1\]², as the bitmap texture (8- and 16-bit PNG
    /// colour channels are decoded from sRGB, alpha is linear).
    Bitmap {
        /// The image, relative to the scene file.
        file: String,
        /// The channel (default `auto`).
        #[serde(default)]
        channel: MaskChannel,
        /// An affine map of the surface's uv before the lookup.
        #[serde(default)]
        to_uv: Option<super::values::UvAffine>,
    },
}

fn unit() -> Positive {
    Positive(1.0)
}

impl<'de> Deserialize<'de> for OpacityDesc {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = OpacityDesc;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an opacity from 0 to 1, or a table such as { type = \"bitmap\", file = \"mask.png\" }")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<OpacityDesc, E> {
                Probability::deserialize(serde::de::value::F64Deserializer::new(v)).map(OpacityDesc::Constant)
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<OpacityDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<OpacityDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, m: A) -> Result<OpacityDesc, A::Error> {
                OpacityTexture::deserialize(serde::de::value::MapAccessDeserializer::new(m)).map(OpacityDesc::Texture)
            }
        }
        d.deserialize_any(V)
    }
}
