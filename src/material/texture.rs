//! Textures: spatially varying reflectances, looked up by surface uv.

use crate::math::Vec2;
use crate::spectrum::{RgbSpectrum, Spectrum, Wavelengths};

/// A colour that may vary over the surface.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// The same colour everywhere (its spectrum precomputed).
    Constant(RgbSpectrum),
    /// Alternating squares: `color0` where ⌊u·scale⌋ + ⌊v·scale⌋ is even, `color1` where odd.
    Checkerboard {
        /// Colour of the even squares.
        color0: RgbSpectrum,
        /// Colour of the odd squares.
        color1: RgbSpectrum,
        /// Squares per unit of uv.
        scale: f32,
    },
    /// An image over uv ∈ \[0,1\]², (0, 0) at the bottom left, repeated, bilinearly filtered.
    Image(std::sync::Arc<crate::image::Image>),
}

impl Texture {
    /// A constant reflectance.
    pub fn constant(c: Spectrum) -> Self {
        Texture::Constant(RgbSpectrum::reflectance(c))
    }

    /// The colour at `uv` (linear RGB).
    #[inline]
    pub fn eval(&self, uv: Vec2) -> Spectrum {
        match self {
            Texture::Constant(c) => c.rgb,
            Texture::Checkerboard { .. } => self.checker(uv).rgb,
            Texture::Image(img) => {
                let (u, v) = (uv.x.rem_euclid(1.0), 1.0 - uv.y.rem_euclid(1.0));
                let p = img.bilinear(u * img.width as f32, v * img.height as f32, true);
                Spectrum::from_array(p.map(|c| c.clamp(0.0, 1.0)))
            }
        }
    }

    /// The reflectance at `uv` as a value at the sample's wavelengths.
    #[inline]
    pub fn eval_at(&self, uv: Vec2, wl: &Wavelengths) -> Spectrum {
        match self {
            Texture::Constant(c) => c.at(wl),
            Texture::Checkerboard { .. } => self.checker(uv).at(wl),
            Texture::Image(_) => wl.reflectance(self.eval(uv)),
        }
    }

    /// The square of a checkerboard that `uv` falls in.
    #[inline]
    fn checker(&self, uv: Vec2) -> &RgbSpectrum {
        let Texture::Checkerboard { color0, color1, scale } = self else {
            unreachable!("checker() of a texture that is not a checkerboard")
        };
        let (i, j) = ((uv.x * scale).floor() as i64, (uv.y * scale).floor() as i64);
        if (i + j).rem_euclid(2) == 0 {
            color0
        } else {
            color1
        }
    }

    /// The largest channel anywhere (for validation and sampling weights).
    pub fn max_value(&self) -> f32 {
        match self {
            Texture::Constant(c) => c.rgb.max_component(),
            Texture::Checkerboard { color0, color1, .. } => color0.rgb.max_component().max(color1.rgb.max_component()),
            Texture::Image(img) => img
                .pixels
                .iter()
                .flat_map(|p| p.iter())
                .fold(0.0f32, |a, &c| a.max(c.min(1.0))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkerboard_alternates() {
        let t = Texture::Checkerboard {
            color0: RgbSpectrum::reflectance(Spectrum::ZERO),
            color1: RgbSpectrum::reflectance(Spectrum::ONE),
            scale: 4.0,
        };
        assert_eq!(t.eval(Vec2::new(0.1, 0.1)), Spectrum::ZERO);
        assert_eq!(t.eval(Vec2::new(0.3, 0.1)), Spectrum::ONE);
        assert_eq!(t.eval(Vec2::new(0.3, 0.3)), Spectrum::ZERO);
        assert_eq!(t.eval(Vec2::new(-0.1, 0.1)), Spectrum::ONE);
    }
}
