//! Emission given as a spectrum in scene files: `emission = [r, g, b]`, or a table
//! `{ type = "blackbody", temperature = 3200.0, scale = 10.0 }`, `{ type = "D65" }` ("A",
//! "F11"), or `{ wavelengths = [...], values = [...] }`; part of [`super::description`].

use super::error::SpanError;
use super::values::Rgb;
use crate::spectrum::illuminant::Tabulated;
use crate::spectrum::{EmissionSpectrum, Spectrum, StandardIlluminant};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::ops::Range;
use std::sync::Arc;

/// An emitted radiance (or intensity): linear RGB, or a spectrum.
#[derive(Clone, Debug, PartialEq)]
pub enum EmissionDesc {
    /// `[r, g, b]` (or one number for grey).
    Rgb([f32; 3]),
    /// A table describing a spectrum.
    Spectrum(SpectrumDesc),
}

/// The table form of an emission spectrum. Blackbodies and standard illuminants are
/// normalised to luminance (CIE Y) 1, as pbrt-v4 normalises light spectra, then multiplied by
/// `scale`; tabulated values are taken as given (a flat table of value v has luminance v),
/// times `scale`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpectrumDesc {
    /// "blackbody", "D65", "A" or "F11"; absent for a table.
    #[serde(rename = "type")]
    pub kind: Option<String>,
    /// Blackbody temperature in kelvin (> 0).
    pub temperature: Option<f32>,
    /// Factor on the spectrum (default 1).
    pub scale: Option<f32>,
    /// Tabulated: wavelengths in nm, strictly increasing.
    pub wavelengths: Option<Vec<f32>>,
    /// Tabulated: values at those wavelengths (≥ 0), linear in between, zero outside.
    pub values: Option<Vec<f32>>,
}

impl<'de> Deserialize<'de> for EmissionDesc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = EmissionDesc;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a colour [r, g, b] or a spectrum table such as { type = \"blackbody\", temperature = 3200.0 }",
                )
            }
            // Colours are read (and checked) as every other colour of the format.
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<EmissionDesc, E> {
                Rgb::deserialize(de::value::F64Deserializer::new(v)).map(|c| EmissionDesc::Rgb(c.0))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<EmissionDesc, E> {
                Rgb::deserialize(de::value::I64Deserializer::new(v)).map(|c| EmissionDesc::Rgb(c.0))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<EmissionDesc, E> {
                Rgb::deserialize(de::value::U64Deserializer::new(v)).map(|c| EmissionDesc::Rgb(c.0))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, s: A) -> Result<EmissionDesc, A::Error> {
                Rgb::deserialize(de::value::SeqAccessDeserializer::new(s)).map(|c| EmissionDesc::Rgb(c.0))
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<EmissionDesc, A::Error> {
                SpectrumDesc::deserialize(de::value::MapAccessDeserializer::new(m)).map(EmissionDesc::Spectrum)
            }
        }
        d.deserialize_any(V)
    }
}

impl EmissionDesc {
    /// The linear RGB colour and the spectrum of the emission; `span` locates errors.
    pub fn build(&self, span: Range<usize>) -> Result<(Spectrum, EmissionSpectrum), SpanError> {
        let d = match self {
            EmissionDesc::Rgb(c) => {
                let rgb = Spectrum::from_array(*c);
                return Ok((rgb, EmissionSpectrum::from_rgb(rgb)));
            }
            EmissionDesc::Spectrum(d) => d,
        };
        let err = |m: String| SpanError::new(span.clone(), m);
        let scale = d.scale.unwrap_or(1.0);
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(err(format!(
                "the spectrum's `scale` must be finite and ≥ 0, found {scale}"
            )));
        }
        let table_keys = d.wavelengths.is_some() || d.values.is_some();
        let spectrum = match (d.kind.as_deref(), table_keys) {
            (Some(_), true) => {
                return Err(err(
                    "a spectrum has either a `type` or `wavelengths` and `values`, not both".into(),
                ))
            }
            (Some("blackbody"), false) => {
                let t = d
                    .temperature
                    .ok_or_else(|| err("a blackbody needs `temperature` (kelvin)".into()))?;
                if !(t.is_finite() && t > 0.0) {
                    return Err(err(format!(
                        "a blackbody's `temperature` must be a finite number of kelvin > 0, found {t}"
                    )));
                }
                EmissionSpectrum::Blackbody {
                    temperature: t,
                    scale: 1.0,
                }
                .with_luminance(scale)
            }
            (Some(name), false) => {
                if d.temperature.is_some() {
                    return Err(err(format!("`temperature` belongs to a blackbody, not to `{name}`")));
                }
                let illuminant = match name {
                    "D65" => StandardIlluminant::D65,
                    "A" => StandardIlluminant::A,
                    "F11" => StandardIlluminant::F11,
                    _ => {
                        return Err(err(format!(
                            "unknown spectrum type `{name}`, expected `blackbody`, `D65`, `A` or `F11`"
                        )))
                    }
                };
                EmissionSpectrum::Standard { illuminant, scale: 1.0 }.with_luminance(scale)
            }
            (None, _) => {
                let (Some(w), Some(v)) = (&d.wavelengths, &d.values) else {
                    return Err(err(
                        "a spectrum needs a `type` (`blackbody`, `D65`, `A`, `F11`) or both `wavelengths` and `values`"
                            .into(),
                    ));
                };
                if d.temperature.is_some() {
                    return Err(err("`temperature` belongs to a blackbody".into()));
                }
                let table =
                    Tabulated::new(w.clone(), v.clone()).map_err(|e| err(format!("tabulated spectrum: {e}")))?;
                EmissionSpectrum::Tabulated {
                    table: Arc::new(table),
                    scale,
                }
            }
        };
        Ok((spectrum.rgb(), spectrum))
    }
}
