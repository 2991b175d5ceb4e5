//! Indices of refraction in scene files: a number, a named glass (`"BK7"`, `"BAF10"`, `"SF11"`,
//! `"fused_silica"`, `"water"`, `"diamond"`, `"sapphire"`), `{ cauchy = [A, B] }` (B in µm²) or
//! `{ sellmeier = { B = [b1, b2, b3], C = [c1, c2, c3] } }` (C in µm²); part of
//! [`super::description`].

use crate::spectrum::ior::{named_glass, Cauchy, Sellmeier, GLASS_NAMES};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;

/// An index of refraction, constant or a function of the wavelength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IorDesc {
    /// The same index at every wavelength.
    Constant(f32),
    /// Sellmeier's formula (named glasses too).
    Sellmeier(Sellmeier),
    /// Cauchy's formula.
    Cauchy(Cauchy),
}

/// The wavelength at which RGB renders evaluate a dispersive index (nm).
pub const RGB_IOR_WAVELENGTH: f32 = 550.0;

impl IorDesc {
    /// The index at `lambda` nm.
    pub fn at(&self, lambda: f32) -> f32 {
        match self {
            IorDesc::Constant(n) => *n,
            IorDesc::Sellmeier(s) => s.ior(lambda),
            IorDesc::Cauchy(c) => c.ior(lambda),
        }
    }

    /// True when the index depends on the wavelength.
    pub fn is_dispersive(&self) -> bool {
        !matches!(self, IorDesc::Constant(_))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IorTable {
    cauchy: Option<[f32; 2]>,
    sellmeier: Option<SellmeierTable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct SellmeierTable {
    B: [f32; 3],
    C: [f32; 3],
}

impl<'de> Deserialize<'de> for IorDesc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = IorDesc;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(
                    f,
                    "an index of refraction: a positive number, a glass name ({}), {{ cauchy = [A, B] }} or {{ sellmeier = {{ B = [..], C = [..] }} }}",
                    GLASS_NAMES.join(", ")
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<IorDesc, E> {
                let v = v as f32;
                if v.is_finite() && v > 0.0 {
                    Ok(IorDesc::Constant(v))
                } else {
                    Err(E::custom(format!("expected a positive index of refraction, found {v}")))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<IorDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<IorDesc, E> {
                self.visit_f64(v as f64)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<IorDesc, E> {
                named_glass(v).map(IorDesc::Sellmeier).ok_or_else(|| {
                    E::custom(format!(
                        "unknown glass `{v}`, expected one of {}",
                        GLASS_NAMES
                            .iter()
                            .map(|n| format!("`{n}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                })
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<IorDesc, A::Error> {
                let t = IorTable::deserialize(de::value::MapAccessDeserializer::new(m))?;
                let ior = match (t.cauchy, t.sellmeier) {
                    (Some([a, b]), None) => IorDesc::Cauchy(Cauchy { a, b }),
                    (None, Some(s)) => IorDesc::Sellmeier(Sellmeier { b: s.B, c: s.C }),
                    _ => return Err(de::Error::custom("give the index either `cauchy` or `sellmeier`")),
                };
                // No Sellmeier pole (λ² = Cᵢ) may lie in the visible range, and the formula must
                // give a finite index above zero at every nanometre of it.
                if let IorDesc::Sellmeier(s) = &ior {
                    for (b, c) in s.b.iter().zip(&s.c) {
                        let pole = c.max(0.0).sqrt() * 1000.0;
                        if *b != 0.0 && (355.0..=835.0).contains(&pole) {
                            return Err(de::Error::custom(format!(
                                "this Sellmeier formula has a pole at {pole:.1} nm (C = {c} µm²), inside the visible range 360-830 nm"
                            )));
                        }
                    }
                }
                let bad = (360..=830)
                    .map(|l| ior.at(l as f32))
                    .find(|n| !(n.is_finite() && *n > 0.0));
                if let Some(n) = bad {
                    return Err(de::Error::custom(format!(
                        "this dispersion formula gives an index of {n} within 360-830 nm; expected a positive finite index"
                    )));
                }
                Ok(ior)
            }
        }
        d.deserialize_any(V)
    }
}
