//! A thin film coating an interface (an oil slick, an anodised or coated metal, a lens
//! coating): the interface's Fresnel reflectance is replaced by the Airy reflectance of
//! outside | film | base ([`super::thin_film`]): per wavelength in spectral renders, by Belcour
//! & Barla's spectrally integrated form in RGB renders. Directions are those of the bare
//! interface (a film with parallel faces does not change where light goes, only how much).

use super::thin_film::{airy_reflectance, airy_reflectance_rgb};
use crate::math::Vec4;
use crate::spectrum::Spectrum;

/// A film of index `ior` (relative to the exterior medium) and `thickness` nm on a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coating {
    /// Index of the film over the exterior's.
    pub ior: f32,
    /// Thickness in nanometres (≥ 0).
    pub thickness: f32,
    /// The sample's wavelengths in spectral renders (`None`: RGB).
    pub lambda: Option<Vec4>,
}

impl Coating {
    /// Reflectance at |cos θ| = `cos` from a medium of index `n_outside` onto the film over a
    /// base of complex index η + i·k (per lane).
    pub fn reflectance(&self, cos: f32, n_outside: f32, eta: Spectrum, k: Spectrum) -> Spectrum {
        let cos = cos.abs().clamp(1e-6, 1.0);
        match self.lambda {
            Some(l) => {
                let (l, e, k) = (l.to_array(), eta.to_lanes(), k.to_lanes());
                Spectrum::lanes(std::array::from_fn(|i| {
                    airy_reflectance(cos, l[i], n_outside, self.ior, self.thickness, e[i], k[i])
                }))
            }
            None => Spectrum::from_array(airy_reflectance_rgb(
                cos,
                n_outside,
                self.ior,
                self.thickness,
                eta.to_array(),
                k.to_array(),
            )),
        }
    }

    /// Over a conductor of index η + i·k, lit from outside.
    #[inline]
    pub fn conductor(&self, cos: f32, eta: Spectrum, k: Spectrum) -> Spectrum {
        self.reflectance(cos, 1.0, eta, k)
    }

    /// Over a dielectric of relative index `eta`, with `cos_i` signed as for
    /// [`super::fresnel_dielectric`]: positive from outside (film then glass), negative from
    /// inside (glass, film, then the exterior).
    #[inline]
    pub fn dielectric(&self, cos_i: f32, eta: f32) -> Spectrum {
        if cos_i >= 0.0 {
            self.reflectance(cos_i, 1.0, Spectrum::splat(eta), Spectrum::ZERO)
        } else {
            self.reflectance(-cos_i, eta, Spectrum::ONE, Spectrum::ZERO)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{fresnel_conductor, fresnel_dielectric};

    #[test]
    fn a_film_of_no_thickness_is_the_bare_interface() {
        for lambda in [None, Some(Vec4::new(450.0, 520.0, 610.0, 700.0))] {
            let c = Coating {
                ior: 1.4,
                thickness: 0.0,
                lambda,
            };
            for cos in [1.0f32, 0.6, 0.2] {
                let (eta, k) = (Spectrum::rgb(0.2, 0.9, 1.1), Spectrum::rgb(3.9, 2.4, 2.1));
                let (bare, film) = (fresnel_conductor(cos, eta, k), c.conductor(cos, eta, k));
                assert!((bare.0 - film.0).abs().max_element() < 2e-3, "{bare:?} {film:?}");
                for s in [1.0f32, -1.0] {
                    let bare = fresnel_dielectric(s * cos, 1.5);
                    let film = c.dielectric(s * cos, 1.5);
                    assert!(
                        (film.0 - Vec4::splat(bare)).abs().max_element() < 2e-3,
                        "{bare} {film:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn an_oil_film_colours_a_dielectric_and_stays_in_range() {
        let c = Coating {
            ior: 1.45,
            thickness: 350.0,
            lambda: Some(Vec4::new(450.0, 520.0, 610.0, 700.0)),
        };
        let r = c.dielectric(1.0, 1.33).0;
        assert!(r.max_element() - r.min_element() > 0.01, "{r:?}");
        for cos in [-1.0f32, -0.5, -0.2, 0.1, 0.5, 1.0] {
            let r = c.dielectric(cos, 1.5).0;
            assert!(r.min_element() >= 0.0 && r.max_element() <= 1.0, "{cos}: {r:?}");
        }
    }
}

/// A film's thickness over the surface.
#[derive(Clone, Debug, PartialEq)]
pub enum Thickness {
    /// The same everywhere (nm).
    Constant(f32),
    /// A texture's luminance, clamped to \[0, 1\], mapped linearly to \[min, max\] nm.
    Texture {
        /// The texture.
        texture: super::Texture,
        /// Thickness at luminance 0.
        min: f32,
        /// Thickness at luminance 1.
        max: f32,
    },
}

impl Thickness {
    /// The thickness at `uv` (nm).
    #[inline]
    pub fn at(&self, uv: crate::math::Vec2) -> f32 {
        match self {
            Thickness::Constant(t) => *t,
            Thickness::Texture { texture, min, max } => {
                min + (max - min) * texture.eval(uv).luminance().clamp(0.0, 1.0)
            }
        }
    }
}

/// The thin film of a material, possibly textured.
#[derive(Clone, Debug, PartialEq)]
pub struct FilmMaterial {
    /// Index of the film over the exterior's.
    pub ior: f32,
    /// Its thickness.
    pub thickness: Thickness,
}

impl FilmMaterial {
    /// The coating at `uv` for a sample at wavelengths `wl`.
    #[inline]
    pub fn coating(&self, uv: crate::math::Vec2, wl: &crate::spectrum::Wavelengths) -> Coating {
        Coating {
            ior: self.ior,
            thickness: self.thickness.at(uv),
            lambda: match wl {
                crate::spectrum::Wavelengths::Rgb => None,
                crate::spectrum::Wavelengths::Sampled(s) => Some(s.lambda),
            },
        }
    }
}
