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
    /// A texture times a colour, clamped to \[0, 1\] (pbrt-v4's `scale` texture).
    Scaled {
        /// The texture scaled.
        texture: Box<Texture>,
        /// The factor per channel, ≥ 0.
        scale: Spectrum,
    },
    /// A texture looked up at an affine map of the surface's uv (pbrt's uscale/udelta,
    /// Mitsuba's `to_uv`).
    Mapped {
        /// The texture looked up.
        texture: Box<Texture>,
        /// uv → the texture's uv.
        to_uv: UvTransform,
    },
    /// (1 − a)·t₀ + a·t₁ per channel, with a = `amount` at the same uv (pbrt-v4's `mix`).
    Mix {
        /// Where the amount is 0.
        texture0: Box<Texture>,
        /// Where the amount is 1.
        texture1: Box<Texture>,
        /// The weight of `texture1`, in \[0, 1\].
        amount: Box<Texture>,
    },
}

/// An affine map of surface coordinates: (u, v) ↦ (a·u + b·v + c, d·u + e·v + f), the rows
/// `[a, b, c]` and `[d, e, f]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform(pub [[f32; 3]; 2]);

impl UvTransform {
    /// The image of `uv`.
    #[inline]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [r0, r1] = self.0;
        Vec2::new(r0[0] * uv.x + r0[1] * uv.y + r0[2], r1[0] * uv.x + r1[1] * uv.y + r1[2])
    }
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
            Texture::Scaled { texture, scale } => (texture.eval(uv) * *scale).map(|c| c.clamp(0.0, 1.0)),
            Texture::Mapped { texture, to_uv } => texture.eval(to_uv.apply(uv)),
            Texture::Mix {
                texture0,
                texture1,
                amount,
            } => {
                let a = amount.eval(uv);
                texture0.eval(uv) * (Spectrum::ONE - a) + texture1.eval(uv) * a
            }
        }
    }

    /// The reflectance at `uv` as a value at the sample's wavelengths.
    #[inline]
    pub fn eval_at(&self, uv: Vec2, wl: &Wavelengths) -> Spectrum {
        match self {
            Texture::Constant(c) => c.at(wl),
            Texture::Checkerboard { .. } => self.checker(uv).at(wl),
            Texture::Mapped { texture, to_uv } => texture.eval_at(to_uv.apply(uv), wl),
            // Products and blends of colours are taken in RGB, then upsampled as images are.
            Texture::Image(_) | Texture::Scaled { .. } | Texture::Mix { .. } => wl.reflectance(self.eval(uv)),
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
            Texture::Scaled { texture, scale } => (texture.max_value() * scale.max_component()).min(1.0),
            Texture::Mapped { texture, .. } => texture.max_value(),
            Texture::Mix { texture0, texture1, .. } => texture0.max_value().max(texture1.max_value()),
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

    #[test]
    fn scale_and_mix_combine_their_textures() {
        let grey = |g: f32| Box::new(Texture::constant(Spectrum::splat(g)));
        let checker = Box::new(Texture::Checkerboard {
            color0: RgbSpectrum::reflectance(Spectrum::ZERO),
            color1: RgbSpectrum::reflectance(Spectrum::ONE),
            scale: 1.0,
        });
        let scaled = Texture::Scaled {
            texture: grey(0.4),
            scale: Spectrum::from_array([0.5, 2.0, 4.0]),
        };
        assert_eq!(scaled.eval(Vec2::ZERO), Spectrum::from_array([0.2, 0.8, 1.0]));
        assert_eq!(scaled.max_value(), 1.0);
        let mix = Texture::Mix {
            texture0: grey(0.2),
            texture1: grey(0.6),
            amount: checker,
        };
        assert_eq!(mix.eval(Vec2::new(0.5, 0.5)), Spectrum::splat(0.2));
        assert_eq!(mix.eval(Vec2::new(1.5, 0.5)), Spectrum::splat(0.6));
        let half = Texture::Mix {
            texture0: grey(0.2),
            texture1: grey(0.6),
            amount: grey(0.25),
        };
        assert!(
            (half.eval(Vec2::ZERO) - Spectrum::splat(0.3))
                .map(f32::abs)
                .max_component()
                < 1e-6
        );
        assert!((mix.max_value() - 0.6).abs() < 1e-6);
    }

    #[test]
    fn a_mapped_texture_is_looked_up_at_the_mapped_uv() {
        let checker = Texture::Checkerboard {
            color0: RgbSpectrum::reflectance(Spectrum::ZERO),
            color1: RgbSpectrum::reflectance(Spectrum::ONE),
            scale: 1.0,
        };
        // v ↦ 1 − v moves (0.5, 0.25) to (0.5, 0.75); u ↦ u + 1 to the next square.
        let flip = UvTransform([[1.0, 0.0, 0.0], [0.0, -1.0, 1.0]]);
        assert_eq!(flip.apply(Vec2::new(0.5, 0.25)), Vec2::new(0.5, 0.75));
        let shifted = Texture::Mapped {
            texture: Box::new(checker.clone()),
            to_uv: UvTransform([[1.0, 0.0, 1.0], [0.0, 1.0, 0.0]]),
        };
        assert_eq!(checker.eval(Vec2::new(0.5, 0.5)), Spectrum::ZERO);
        assert_eq!(shifted.eval(Vec2::new(0.5, 0.5)), Spectrum::ONE);
    }
}
