//! Textures: spatially varying reflectances, looked up by surface uv.

use crate::math::Vec2;
use crate::spectrum::Spectrum;

/// A colour that may vary over the surface.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// The same colour everywhere.
    Constant(Spectrum),
    /// Alternating squares: `color0` where ⌊u·scale⌋ + ⌊v·scale⌋ is even, `color1` where odd.
    Checkerboard {
        /// Colour of the even squares.
        color0: Spectrum,
        /// Colour of the odd squares.
        color1: Spectrum,
        /// Squares per unit of uv.
        scale: f32,
    },
    /// An image over uv ∈ \[0,1\]², (0, 0) at the bottom left, repeated, bilinearly filtered.
    Image(std::sync::Arc<crate::image::Image>),
}

impl Texture {
    /// The colour at `uv`.
    #[inline]
    pub fn eval(&self, uv: Vec2) -> Spectrum {
        match self {
            Texture::Constant(c) => *c,
            Texture::Checkerboard { color0, color1, scale } => {
                let (i, j) = ((uv.x * scale).floor() as i64, (uv.y * scale).floor() as i64);
                if (i + j).rem_euclid(2) == 0 {
                    *color0
                } else {
                    *color1
                }
            }
            Texture::Image(img) => {
                let (u, v) = (uv.x.rem_euclid(1.0), 1.0 - uv.y.rem_euclid(1.0));
                let p = img.bilinear(u * img.width as f32, v * img.height as f32, true);
                Spectrum::from_array(p.map(|c| c.clamp(0.0, 1.0)))
            }
        }
    }

    /// The largest channel anywhere (for validation and sampling weights).
    pub fn max_value(&self) -> f32 {
        match self {
            Texture::Constant(c) => c.max_component(),
            Texture::Checkerboard { color0, color1, .. } => color0.max_component().max(color1.max_component()),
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
            color0: Spectrum::ZERO,
            color1: Spectrum::ONE,
            scale: 4.0,
        };
        assert_eq!(t.eval(Vec2::new(0.1, 0.1)), Spectrum::ZERO);
        assert_eq!(t.eval(Vec2::new(0.3, 0.1)), Spectrum::ONE);
        assert_eq!(t.eval(Vec2::new(0.3, 0.3)), Spectrum::ZERO);
        assert_eq!(t.eval(Vec2::new(-0.1, 0.1)), Spectrum::ONE);
    }
}
