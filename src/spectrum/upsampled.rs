//! RGB colours of the scene with their spectral upsampling computed once, at load: a spectral
//! sample then evaluates a sigmoid per wavelength instead of looking the table up per hit.

use super::{rgb2spec, SampledWavelengths, Spectrum, Wavelengths};

/// A linear RGB colour and its spectrum scale · sigmoid(c₀λ² + c₁λ + c₂) (Jakob & Hanika 2019):
/// the reflectance spectrum for colours in \[0, 1\]³, else (and for [`RgbSpectrum::unbounded`])
/// 2m times the reflectance spectrum of rgb/(2m), m the largest channel (pbrt-v4
/// `RGBUnboundedSpectrum`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RgbSpectrum {
    /// The colour (what RGB renders use).
    pub rgb: Spectrum,
    coeffs: [f32; 3],
    scale: f32,
}

impl RgbSpectrum {
    /// A reflectance: its own reflectance spectrum when every channel is in \[0, 1\].
    pub fn reflectance(rgb: Spectrum) -> Self {
        if rgb.max_component() <= 1.0 {
            RgbSpectrum {
                rgb,
                coeffs: rgb2spec::srgb().lookup(rgb.to_array()),
                scale: 1.0,
            }
        } else {
            Self::unbounded(rgb)
        }
    }

    /// An unbounded value (an emission, an index): 2m times the spectrum of rgb/(2m).
    pub fn unbounded(rgb: Spectrum) -> Self {
        let m = rgb.max_component();
        if m.is_nan() || m <= 0.0 {
            return RgbSpectrum {
                rgb,
                coeffs: [0.0, 0.0, f32::NEG_INFINITY],
                scale: 0.0,
            };
        }
        let scale = 2.0 * m;
        RgbSpectrum {
            rgb,
            coeffs: rgb2spec::srgb().lookup((rgb / scale).to_array()),
            scale,
        }
    }

    /// The value at a sample's wavelengths (the colour itself in RGB mode).
    #[inline]
    pub fn at(&self, wl: &Wavelengths) -> Spectrum {
        match wl {
            Wavelengths::Rgb => self.rgb,
            Wavelengths::Sampled(s) => s.sigmoid(self.coeffs, self.scale),
        }
    }

    /// As an emission at spectral wavelengths: the spectrum times D65 (pbrt-v4
    /// `RGBIlluminantSpectrum`), so that (1, 1, 1) is white.
    #[inline]
    pub fn illuminant(&self, s: &SampledWavelengths) -> Spectrum {
        s.sigmoid(self.coeffs, self.scale) * Spectrum(s.d65)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precomputed_equals_per_lookup_upsampling() {
        let s = SampledWavelengths::sample_visible(0.37);
        for rgb in [
            Spectrum::rgb(0.2, 0.5, 0.9),
            Spectrum::rgb(2.0, 0.5, 0.1),
            Spectrum::ZERO,
        ] {
            let wl = Wavelengths::Sampled(s);
            let r = RgbSpectrum::reflectance(rgb);
            assert_eq!(r.at(&wl), wl.reflectance(rgb));
            assert_eq!(RgbSpectrum::unbounded(rgb).at(&wl), wl.unbounded(rgb));
            assert_eq!(RgbSpectrum::unbounded(rgb).illuminant(&s), wl.illuminant(rgb));
            assert_eq!(r.at(&Wavelengths::Rgb), rgb);
        }
    }
}
