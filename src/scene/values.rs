//! Validated scalar and vector types of the scene format. Each checks its value while it is
//! deserialised, so a bad value is reported at its own line and column by the TOML parser.

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;

fn check<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
    ok: impl Fn(&T) -> Result<(), String>,
) -> Result<T, D::Error> {
    let v = T::deserialize(d)?;
    ok(&v).map_err(de::Error::custom)?;
    Ok(v)
}

macro_rules! validated_f32 {
    ($(#[$doc:meta])* $name:ident, $pred:expr, $expect:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name(pub f32);
        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let pred: fn(f32) -> bool = $pred;
                check(d, |v: &f32| if pred(*v) { Ok(()) } else { Err(format!(concat!("expected ", $expect, ", found {}"), v)) })
                    .map($name)
            }
        }
    };
}

validated_f32!(
    /// A finite number.
    Finite, |v| v.is_finite(), "a finite number");
validated_f32!(
    /// A finite number > 0.
    Positive, |v| v.is_finite() && v > 0.0, "a positive number");
validated_f32!(
    /// A probability: a number from 0 to 1.
    Probability, |v| (0.0..=1.0).contains(&v), "a probability from 0 to 1");
validated_f32!(
    /// A finite number ≥ 0.
    NonNegative, |v| v.is_finite() && v >= 0.0, "a number ≥ 0");
validated_f32!(
    /// An angle swept around an axis, in degrees: 0 < φ ≤ 360 (a disk's or cylinder's
    /// `phi_max`, pbrt's `phimax`).
    SweepAngle, |v| v.is_finite() && v > 0.0 && v <= 360.0, "an angle in degrees greater than 0 and at most 360");
validated_f32!(
    /// A field of view in degrees, strictly between 0 and 180.
    Fov, |v| v.is_finite() && v > 0.0 && v < 180.0, "a field of view in degrees between 0 and 180 (exclusive)");

/// An integer in an inclusive range, given as const parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bounded<const MIN: u32, const MAX: u32>(pub u32);

impl<'de, const MIN: u32, const MAX: u32> Deserialize<'de> for Bounded<MIN, MAX> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = i64::deserialize(d)?;
        if v < MIN as i64 || v > MAX as i64 {
            return Err(de::Error::custom(format!(
                "expected an integer from {MIN} to {MAX}, found {v}"
            )));
        }
        Ok(Bounded(v as u32))
    }
}

/// A finite 3-vector (a point or an offset).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point3(pub [f32; 3]);

impl<'de> Deserialize<'de> for Point3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        check(d, |v: &[f32; 3]| {
            if v.iter().all(|c| c.is_finite()) {
                Ok(())
            } else {
                Err(format!("expected three finite numbers, found {v:?}"))
            }
        })
        .map(Point3)
    }
}

/// A finite, non-zero 3-vector (a direction or a normal; not necessarily unit length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Direction(pub [f32; 3]);

impl<'de> Deserialize<'de> for Direction {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        check(d, |v: &[f32; 3]| {
            let len2: f32 = v.iter().map(|c| c * c).sum();
            if v.iter().all(|c| c.is_finite()) && len2 > 0.0 && len2.is_finite() {
                Ok(())
            } else {
                Err(format!("expected a non-zero finite direction, found {v:?}"))
            }
        })
        .map(Direction)
    }
}

/// A colour: one number for grey or `[r, g, b]`, every channel finite and ≥ 0 (at most 1
/// when `MAX_ONE`, for reflectances, which cannot reflect more light than they receive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Color<const MAX_ONE: bool>(pub [f32; 3]);

/// Radiance, intensity: any colour ≥ 0.
pub type Rgb = Color<false>;
/// Reflectance: every channel in [0, 1].
pub type Reflectance = Color<true>;

impl<'de, const MAX_ONE: bool> Deserialize<'de> for Color<MAX_ONE> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = [f32; 3];
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a colour: a number or an array [r, g, b]")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<[f32; 3], E> {
                Ok([v as f32; 3])
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<[f32; 3], E> {
                Ok([v as f32; 3])
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<[f32; 3], E> {
                Ok([v as f32; 3])
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<[f32; 3], A::Error> {
                let mut out = [0.0; 3];
                for (i, c) in out.iter_mut().enumerate() {
                    *c = s
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(i, &"three channels [r, g, b]"))?;
                }
                if s.next_element::<f32>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &"three channels [r, g, b]"));
                }
                Ok(out)
            }
        }
        let c = d.deserialize_any(V)?;
        if !c.iter().all(|v| v.is_finite() && *v >= 0.0) {
            return Err(de::Error::custom(format!(
                "expected colour channels that are finite and ≥ 0, found {c:?}"
            )));
        }
        if MAX_ONE && c.iter().any(|v| *v > 1.0) {
            return Err(de::Error::custom(format!(
                "expected a reflectance with every channel in [0, 1], found {c:?}"
            )));
        }
        Ok(Color(c))
    }
}

impl<const M: bool> Color<M> {
    /// As a [`crate::spectrum::Spectrum`].
    pub fn spectrum(&self) -> crate::spectrum::Spectrum {
        crate::spectrum::Spectrum::from_array(self.0)
    }
}

/// An affine map of uv, `[[a, b, c], [d, e, f]]`: (u, v) ↦ (a·u + b·v + c, d·u + e·v + f),
/// every entry finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvAffine(pub [[f32; 3]; 2]);

impl<'de> Deserialize<'de> for UvAffine {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let m = <[[f32; 3]; 2]>::deserialize(d)
            .map_err(|e| de::Error::custom(format!("expected to_uv = [[a, b, c], [d, e, f]]: {e}")))?;
        if !m.iter().flatten().all(|x| x.is_finite()) {
            return Err(de::Error::custom(format!("expected finite to_uv entries, found {m:?}")));
        }
        Ok(UvAffine(m))
    }
}
