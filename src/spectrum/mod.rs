//! Colour on the hot path: radiance, reflectance and throughput, in linear RGB or at four
//! sampled wavelengths.
//!
//! [`Spectrum`] is four `f32` lanes, one SIMD register (the width of glam's `Vec3A`). In RGB
//! mode the lanes are (r, g, b, g): the fourth repeats green, so that every lane-wise
//! operation keeps it equal to green and the reductions ([`Spectrum::max_component`],
//! [`Spectrum::is_black`], [`Spectrum::is_finite`]) give exactly the three-channel answers —
//! RGB renders are bit-identical to a three-channel type. In spectral mode the lanes are the
//! values at the four wavelengths of a [`SampledWavelengths`] (hero wavelength sampling,
//! Wilkie et al. 2014). Which one a value holds is told by the [`Wavelengths`] that travel
//! with each camera sample; scene colours (RGB or spectra) become sample values through it.

pub mod cie;
mod emission;
pub mod illuminant;
pub mod ior;
pub mod metals;
pub mod rgb2spec;
mod sampled;
mod upsampled;

pub use emission::{EmissionSpectrum, StandardIlluminant};
pub use sampled::{sample_visible_wavelength, visible_wavelength_pdf, SampledWavelengths, Wavelengths};
pub use upsampled::RgbSpectrum;

use crate::math::{Vec3A, Vec4};
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Sub};

/// A colour sample: linear RGB (Rec. 709 primaries) as (r, g, b, g), or the values at four
/// sampled wavelengths; in radiometric units where it is radiance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spectrum(pub Vec4);

impl Spectrum {
    /// Black (zero).
    pub const ZERO: Spectrum = Spectrum(Vec4::ZERO);
    /// White (one).
    pub const ONE: Spectrum = Spectrum(Vec4::ONE);

    /// From three channels (the fourth lane repeats green).
    pub const fn rgb(r: f32, g: f32, b: f32) -> Self {
        Spectrum(Vec4::new(r, g, b, g))
    }

    /// The same value in every channel.
    pub const fn splat(v: f32) -> Self {
        Spectrum(Vec4::splat(v))
    }

    /// From an `[r, g, b]` array.
    pub fn from_array(a: [f32; 3]) -> Self {
        Self::rgb(a[0], a[1], a[2])
    }

    /// From a vector's x, y, z as r, g, b (the normals view).
    pub fn from_vec3a(v: Vec3A) -> Self {
        Self::rgb(v.x, v.y, v.z)
    }

    /// From four lanes (the values at four sampled wavelengths).
    pub const fn lanes(v: [f32; 4]) -> Self {
        Spectrum(Vec4::from_array(v))
    }

    /// The first three lanes as an `[r, g, b]` array.
    pub fn to_array(self) -> [f32; 3] {
        [self.0.x, self.0.y, self.0.z]
    }

    /// All four lanes.
    pub fn to_lanes(self) -> [f32; 4] {
        self.0.to_array()
    }

    /// Lane-wise exponential (Beer–Lambert attenuation, thin-film phases).
    #[inline]
    pub fn exp(self) -> Spectrum {
        Spectrum(Vec4::from_array(self.0.to_array().map(f32::exp)))
    }

    /// Lane-wise function.
    #[inline]
    pub fn map(self, f: impl Fn(f32) -> f32) -> Spectrum {
        Spectrum(Vec4::from_array(self.0.to_array().map(f)))
    }

    /// True when every channel is zero.
    pub fn is_black(&self) -> bool {
        self.0 == Vec4::ZERO
    }

    /// True when every channel is finite.
    pub fn is_finite(&self) -> bool {
        self.0.is_finite()
    }

    /// Largest channel.
    pub fn max_component(&self) -> f32 {
        self.0.max_element()
    }

    /// Mean of the first three lanes: of the channels in RGB mode; in spectral mode a
    /// positive measure used only to choose between lobes (any such choice is unbiased).
    pub fn average(&self) -> f32 {
        (self.0.x + self.0.y + self.0.z) / 3.0
    }

    /// Relative luminance Y (Rec. 709 weights) of an RGB value; for spectral values a positive
    /// weight of the first three lanes, used only for sampling decisions.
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
