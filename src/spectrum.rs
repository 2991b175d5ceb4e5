//! Colour on the hot path: linear RGB radiance, reflectance and throughput.
//!
//! `Spectrum` is a thin newtype over three `f32` so that a sampled-wavelength variant (for
//! dispersion and thin-film interference) can later replace it behind the same operators.

use crate::math::Vec3A;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Sub};

/// Linear-RGB colour (Rec. 709 primaries), in radiometric units where it is radiance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spectrum(pub Vec3A);

impl Spectrum {
    /// Black (zero).
    pub const ZERO: Spectrum = Spectrum(Vec3A::ZERO);
    /// White (one).
    pub const ONE: Spectrum = Spectrum(Vec3A::ONE);

    /// From three channels.
    pub const fn rgb(r: f32, g: f32, b: f32) -> Self {
        Spectrum(Vec3A::new(r, g, b))
    }

    /// The same value in every channel.
    pub const fn splat(v: f32) -> Self {
        Spectrum(Vec3A::splat(v))
    }

    /// From an `[r, g, b]` array.
    pub fn from_array(a: [f32; 3]) -> Self {
        Spectrum(Vec3A::from_array(a))
    }

    /// As an `[r, g, b]` array.
    pub fn to_array(self) -> [f32; 3] {
        self.0.to_array()
    }

    /// True when every channel is zero.
    pub fn is_black(&self) -> bool {
        self.0 == Vec3A::ZERO
    }

    /// True when every channel is finite.
    pub fn is_finite(&self) -> bool {
        self.0.is_finite()
    }

    /// Largest channel.
    pub fn max_component(&self) -> f32 {
        self.0.max_element()
    }

    /// Mean of the channels.
    pub fn average(&self) -> f32 {
        (self.0.x + self.0.y + self.0.z) / 3.0
    }

    /// Relative luminance Y (Rec. 709 weights).
    pub fn luminance(&self) -> f32 {
        0.2126 * self.0.x + 0.7152 * self.0.y + 0.0722 * self.0.z
    }
}

impl Add for Spectrum {
    type Output = Spectrum;
    #[inline]
    fn add(self, o: Spectrum) -> Spectrum {
        Spectrum(self.0 + o.0)
    }
}

impl AddAssign for Spectrum {
    #[inline]
    fn add_assign(&mut self, o: Spectrum) {
        self.0 += o.0;
    }
}

impl Sub for Spectrum {
    type Output = Spectrum;
    #[inline]
    fn sub(self, o: Spectrum) -> Spectrum {
        Spectrum(self.0 - o.0)
    }
}

impl Mul for Spectrum {
    type Output = Spectrum;
    #[inline]
    fn mul(self, o: Spectrum) -> Spectrum {
        Spectrum(self.0 * o.0)
    }
}

impl MulAssign for Spectrum {
    #[inline]
    fn mul_assign(&mut self, o: Spectrum) {
        self.0 *= o.0;
    }
}

impl Mul<f32> for Spectrum {
    type Output = Spectrum;
    #[inline]
    fn mul(self, s: f32) -> Spectrum {
        Spectrum(self.0 * s)
    }
}

impl Mul<Spectrum> for f32 {
    type Output = Spectrum;
    #[inline]
    fn mul(self, s: Spectrum) -> Spectrum {
        Spectrum(s.0 * self)
    }
}

impl Div<f32> for Spectrum {
    type Output = Spectrum;
    #[inline]
    fn div(self, s: f32) -> Spectrum {
        Spectrum(self.0 / s)
    }
}
