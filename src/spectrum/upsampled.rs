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
            let c = rgb.to_array();
            RgbSpectrum {
                rgb,
                coeffs: rgb2spec::refine(c, rgb2spec::srgb().lookup(c)),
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
        let c = (rgb / scale).to_array();
        RgbSpectrum {
            rgb,
            coeffs: rgb2spec::refine(c, rgb2spec::srgb().lookup(c)),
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
    fn precomputed_upsampling_is_close_to_the_per_lookup_one() {
        let s = SampledWavelengths::sample_visible(0.37);
        for rgb in [
            Spectrum::rgb(0.2, 0.5, 0.9),
            Spectrum::rgb(2.0, 0.5, 0.1),
            Spectrum::ZERO,
        ] {
            let wl = Wavelengths::Sampled(s);
            let r = RgbSpectrum::reflectance(rgb);
            let close = |a: Spectrum, b: Spectrum| (a.0 - b.0).abs().max_element() <= 0.02 * b.max_component().max(0.1);
            assert!(close(r.at(&wl), wl.reflectance(rgb)));
            assert!(close(RgbSpectrum::unbounded(rgb).at(&wl), wl.unbounded(rgb)));
            assert!(close(RgbSpectrum::unbounded(rgb).illuminant(&s), wl.illuminant(rgb)));
            assert_eq!(r.at(&Wavelengths::Rgb), rgb);
        }
    }

    /// The round trip sRGB → spectrum → XYZ → sRGB of colours known at load time (refined
    /// coefficients) is within 1e-3 over the gamut, bright near-white colours included (the
    /// table alone reaches 3.3e-3 there).
    #[test]
    fn constant_colours_round_trip_within_1e_3() {
        let mut state = 7u32;
        let mut next = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        let mut colours: Vec<[f32; 3]> = (0..300)
            .map(|_| [next(), next(), next()].map(|c| 0.001 + 0.998 * c))
            .collect();
        colours.extend([
            [0.99, 0.999, 0.9],
            [0.95, 0.99, 0.999],
            [0.999, 0.9, 0.99],
            [0.8, 0.05, 0.02],
        ]);
        let (mut worst, mut worst_table) = (0.0f32, 0.0f32);
        for c in colours {
            let err = |coeffs: [f32; 3]| {
                let back = rgb2spec::reflectance_to_srgb(coeffs);
                (0..3).map(|n| (back[n] - c[n]).abs()).fold(0.0f32, f32::max)
            };
            worst = worst.max(err(RgbSpectrum::reflectance(Spectrum::from_array(c)).coeffs));
            worst_table = worst_table.max(err(rgb2spec::srgb().lookup(c)));
        }
        eprintln!("worst round-trip error: refined {worst:e}, table alone {worst_table:e}");
        assert!(worst < 1e-3, "{worst}");
    }
}
