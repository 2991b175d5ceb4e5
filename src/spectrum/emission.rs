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

    /// Its CIE XYZ, by the trapezoid rule at 0.1 nm over 360–830 nm (CIE curves interpolated), so
    /// that a table narrower than the curves' 1 nm spacing still counts what spectral renders,
    /// which evaluate it at continuous wavelengths, will see.
    pub fn xyz(&self) -> [f32; 3] {
        let n = ((cie::LAMBDA_MAX - cie::LAMBDA_MIN) * 10.0) as usize;
        let mut acc = [0.0f64; 3];
        for i in 0..=n {
            let l = cie::LAMBDA_MIN + i as f32 * 0.1;
            let w = if i == 0 || i == n { 0.05 } else { 0.1 };
            let v = self.value(l) as f64 * w;
            let c = cie::cie_xyz(l);
            for k in 0..3 {
                acc[k] += v * c[k] as f64;
            }
        }
        acc.map(|a| (a / cie::CIE_Y_INTEGRAL as f64) as f32)
    }

    /// The same spectrum scaled so that its luminance (CIE Y) is `luminance`.
    pub fn with_luminance(self, luminance: f32) -> Self {
        let y = self.xyz()[1];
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
        let xyz = self.xyz();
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
    fn a_table_narrower_than_a_nanometre_still_emits() {
        let t = crate::spectrum::illuminant::Tabulated::new(vec![500.2, 500.5, 500.8], vec![0.0, 1.0, 0.0]).unwrap();
        let e = EmissionSpectrum::Tabulated {
            table: Arc::new(t),
            scale: 1.0,
        };
        // ∫ = 0.6 nm × 1 / 2 = 0.3, times ȳ(500.5) ≈ 0.33, over ∫ȳ.
        let y = e.xyz()[1] as f64;
        let expect = 0.3 * cie::cie_xyz(500.5)[1] as f64 / cie::CIE_Y_INTEGRAL as f64;
        assert!((y - expect).abs() < 0.02 * expect, "{y} vs {expect}");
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
