//! Emission given as a spectrum (a blackbody, a CIE illuminant, a table), normalised to
//! luminance one times a scale, as pbrt-v4 normalises light spectra; in RGB mode the same
//! emission is its linear sRGB colour.

use super::illuminant::{blackbody_normalized, NamedIlluminant, Tabulated};
use super::{cie, RgbSpectrum, Spectrum};
use std::sync::Arc;

/// A standard illuminant by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StandardIlluminant {
    /// CIE D65 (daylight, 6504 K): sRGB's white.
    D65,
    /// CIE A (incandescent, 2856 K).
    A,
    /// CIE F11 (narrow-band fluorescent).
    F11,
}

impl StandardIlluminant {
    /// The relative spectral power at `lambda` (nm), in the table's own units.
    pub fn value(&self, lambda: f32) -> f32 {
        match self {
            StandardIlluminant::D65 => cie::d65(lambda),
            StandardIlluminant::A => NamedIlluminant::A.value(lambda),
            StandardIlluminant::F11 => NamedIlluminant::F11.value(lambda),
        }
    }
}

/// Where a light's spectrum comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum EmissionSpectrum {
    /// The light's RGB colour, upsampled in spectral mode (times D65).
    Rgb(RgbSpectrum),
    /// Planck's law at `temperature` kelvin, scaled by `scale` (normalisation included).
    Blackbody {
        /// Temperature (K), > 0.
        temperature: f32,
        /// Factor on the peak-normalised Planck curve.
        scale: f32,
    },
    /// A CIE illuminant, scaled.
    Standard {
        /// Which.
        illuminant: StandardIlluminant,
        /// Factor on the table.
        scale: f32,
    },
    /// A piecewise-linear table, scaled.
    Tabulated {
        /// The table.
        table: Arc<Tabulated>,
        /// Factor on the table.
        scale: f32,
    },
}

impl EmissionSpectrum {
    /// The spectrum of an RGB emission.
    pub fn from_rgb(rgb: Spectrum) -> Self {
        EmissionSpectrum::Rgb(RgbSpectrum::unbounded(rgb))
    }

    /// The spectral value at `lambda` (nm); zero for [`EmissionSpectrum::Rgb`], which has none.
    #[inline]
    pub fn value(&self, lambda: f32) -> f32 {
        match self {
            EmissionSpectrum::Rgb(_) => 0.0,
            EmissionSpectrum::Blackbody { temperature, scale } => scale * blackbody_normalized(lambda, *temperature),
            EmissionSpectrum::Standard { illuminant, scale } => scale * illuminant.value(lambda),
            EmissionSpectrum::Tabulated { table, scale } => scale * table.value(lambda),
        }
    }

    /// The same spectrum scaled so that its luminance (CIE Y) is `luminance`.
    pub fn with_luminance(self, luminance: f32) -> Self {
        let y = cie::spectrum_to_xyz(|l| self.value(l))[1];
        let k = if y > 0.0 { luminance / y } else { 0.0 };
        match self {
            EmissionSpectrum::Rgb(u) => EmissionSpectrum::Rgb(u),
            EmissionSpectrum::Blackbody { temperature, scale } => EmissionSpectrum::Blackbody {
                temperature,
                scale: scale * k,
            },
            EmissionSpectrum::Standard { illuminant, scale } => EmissionSpectrum::Standard {
                illuminant,
                scale: scale * k,
            },
            EmissionSpectrum::Tabulated { table, scale } => EmissionSpectrum::Tabulated {
                table,
                scale: scale * k,
            },
        }
    }

    /// Its linear sRGB colour (CIE 1931 XYZ → sRGB), what RGB renders use; negative channels
    /// (colours outside sRGB's gamut) are clamped to zero.
    pub fn rgb(&self) -> Spectrum {
        let xyz = cie::spectrum_to_xyz(|l| self.value(l));
        Spectrum::from_array(cie::xyz_to_linear_srgb(xyz).map(|c| c.max(0.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d65_at_unit_luminance_is_white() {
        let e = EmissionSpectrum::Standard {
            illuminant: StandardIlluminant::D65,
            scale: 1.0,
        }
        .with_luminance(1.0);
        let rgb = e.rgb().to_array();
        for c in rgb {
            assert!((c - 1.0).abs() < 3e-3, "{rgb:?}");
        }
    }

    #[test]
    fn blackbodies_redden_as_they_cool() {
        let rgb = |t: f32| {
            EmissionSpectrum::Blackbody {
                temperature: t,
                scale: 1.0,
            }
            .with_luminance(1.0)
            .rgb()
            .to_array()
        };
        let (warm, cold) = (rgb(2000.0), rgb(10000.0));
        assert!(warm[0] > warm[2] * 3.0, "{warm:?}");
        assert!(cold[2] > cold[0], "{cold:?}");
    }
}
