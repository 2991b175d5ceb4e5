//! The wavelengths a spectral sample carries, and how scene colours become sample values.
//!
//! A spectral camera sample carries four wavelengths: the hero wavelength, drawn from the
//! visible range with pbrt-v4's density ∝ 1/cosh²(0.0072 (λ − 538 nm)) (`SampleVisible
//! Wavelengths`, which follows the CIE Y curve's broad shape), and three more rotated from it
//! by a quarter of the sampling domain each (hero wavelength sampling, Wilkie et al. 2014).
//! Each lane is then an unbiased estimate at its own wavelength, and the film receives their
//! average turned into XYZ by the CIE 1931 curves, then into linear sRGB.

use super::{cie, rgb2spec, Spectrum};
use crate::math::Vec4;

/// The four wavelengths of a spectral sample (nm) and their densities (1/nm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledWavelengths {
    /// Wavelengths in nanometres; the first is the hero.
    pub lambda: Vec4,
    /// Density of each wavelength; zero for a lane whose wavelength was terminated.
    pub pdf: Vec4,
    /// D65 (normalised to luminance 1) at each wavelength, looked up once per sample for the
    /// upsampling of RGB emission.
    pub d65: Vec4,
}

/// pbrt-v4's visible-wavelength density 0.0039398042 / cosh²(0.0072 (λ − 538)) on [360, 830] nm.
#[inline]
pub fn visible_wavelength_pdf(lambda: f32) -> f32 {
    if !(cie::LAMBDA_MIN..=cie::LAMBDA_MAX).contains(&lambda) {
        return 0.0;
    }
    let c = (0.0072 * (lambda - 538.0)).cosh();
    0.003_939_804 / (c * c)
}

/// Inverts the cumulative of [`visible_wavelength_pdf`]: λ = 538 − 138.888889 · atanh(0.85691062 −
/// 1.82750197 u).
#[inline]
pub fn sample_visible_wavelength(u: f32) -> f32 {
    (538.0 - 138.888_89 * (0.856_910_6 - 1.827_502 * u).atanh()).clamp(cie::LAMBDA_MIN, cie::LAMBDA_MAX)
}

impl SampledWavelengths {
    /// Four wavelengths from one uniform number: the hero from `u`, the others from u + i/4
    /// (mod 1), each with the visible density. With y = 0.85691062 − 1.82750197 u the
    /// wavelength is 538 − 138.888889 · atanh(y), and since 0.0072 · 138.888889 = 1 its density
    /// is 0.0039398042 (1 − y²) (cosh²(atanh y) = 1/(1 − y²)): one logarithm a lane.
    pub fn sample_visible(u: f32) -> Self {
        let mut lambda = [0.0; 4];
        let mut pdf = [0.0; 4];
        for i in 0..4 {
            let mut up = u + i as f32 * 0.25;
            if up > 1.0 {
                up -= 1.0;
            }
            let y = 0.856_910_6 - 1.827_502 * up;
            let l = 538.0 - 138.888_89 * 0.5 * ((1.0 + y) / (1.0 - y)).ln();
            if (cie::LAMBDA_MIN..=cie::LAMBDA_MAX).contains(&l) {
                lambda[i] = l;
                pdf[i] = 0.003_939_804 * (1.0 - y * y);
            } else {
                lambda[i] = l.clamp(cie::LAMBDA_MIN, cie::LAMBDA_MAX);
                pdf[i] = visible_wavelength_pdf(lambda[i]);
            }
        }
        SampledWavelengths {
            lambda: Vec4::from_array(lambda),
            pdf: Vec4::from_array(pdf),
            d65: Vec4::from_array(lambda.map(cie::d65)),
        }
    }

    /// The hero wavelength.
    #[inline]
    pub fn hero(&self) -> f32 {
        self.lambda.x
    }

    /// Keeps only the hero wavelength from here on (after a wavelength-dependent refraction):
    /// the others' densities become zero, and the hero's is divided by four so that the film's
    /// average of four lanes still counts it once (pbrt-v4 `TerminateSecondary`).
    #[inline]
    pub fn terminate_secondary(&mut self) {
        if self.secondary_terminated() {
            return;
        }
        self.pdf = Vec4::new(self.pdf.x / 4.0, 0.0, 0.0, 0.0);
    }

    /// True once [`Self::terminate_secondary`] was called.
    #[inline]
    pub fn secondary_terminated(&self) -> bool {
        self.pdf.y == 0.0 && self.pdf.z == 0.0 && self.pdf.w == 0.0
    }

    /// CIE XYZ of a sample's values: (1/4) Σ L(λᵢ) x̄ȳz̄(λᵢ) / p(λᵢ) / ∫ȳ, skipping lanes of zero
    /// density (terminated ones).
    pub fn to_xyz(&self, l: Spectrum) -> [f32; 3] {
        let (lam, pdf, v) = (self.lambda.to_array(), self.pdf.to_array(), l.0.to_array());
        let mut xyz = [0.0f32; 3];
        for i in 0..4 {
            if pdf[i] > 0.0 {
                let w = v[i] / pdf[i];
                let c = cie::cie_xyz(lam[i]);
                for k in 0..3 {
                    xyz[k] += w * c[k];
                }
            }
        }
        xyz.map(|c| c / (4.0 * cie::CIE_Y_INTEGRAL))
    }

    /// The same wavelengths, their densities taken as they are (for tests).
    #[cfg(test)]
    pub fn with_pdf(mut self, pdf: Vec4) -> Self {
        self.pdf = pdf;
        self
    }

    /// Linear sRGB of a sample's values.
    pub fn to_rgb(&self, l: Spectrum) -> Spectrum {
        Spectrum::from_array(cie::xyz_to_linear_srgb(self.to_xyz(l)))
    }

    /// A function of the wavelength at the four lanes.
    #[inline]
    pub fn eval(&self, f: impl Fn(f32) -> f32) -> Spectrum {
        Spectrum(Vec4::from_array(self.lambda.to_array().map(f)))
    }

    /// scale · sigmoid(c₀λ² + c₁λ + c₂) at the four wavelengths (Jakob & Hanika 2019), in four
    /// lanes at once: the polynomial clamped to ±1e18 (beyond which the sigmoid is 0 or 1 in
    /// f32) so that x² cannot overflow, then ½ + x / (2√(1 + x²)).
    #[inline]
    pub fn sigmoid(&self, c: [f32; 3], scale: f32) -> Spectrum {
        let l = self.lambda;
        let x = ((Vec4::splat(c[0]) * l + Vec4::splat(c[1])) * l + Vec4::splat(c[2]))
            .clamp(Vec4::splat(-1e18), Vec4::splat(1e18));
        let q = Vec4::ONE + x * x;
        let root = Vec4::new(q.x.sqrt(), q.y.sqrt(), q.z.sqrt(), q.w.sqrt());
        Spectrum((Vec4::splat(0.5) + x / (Vec4::splat(2.0) * root)) * scale)
    }

    /// The reflectance spectrum of an sRGB colour in \[0, 1\]³ at the four wavelengths (Jakob &
    /// Hanika 2019: a sigmoid of a quadratic in λ).
    #[inline]
    pub fn albedo(&self, rgb: Spectrum) -> Spectrum {
        self.sigmoid(rgb2spec::srgb().lookup(rgb.to_array()), 1.0)
    }

    /// The spectrum of an unbounded RGB value (indices of refraction, reflectances above one):
    /// 2m times the reflectance spectrum of rgb/(2m), m the largest channel (pbrt-v4
    /// `RGBUnboundedSpectrum`).
    #[inline]
    pub fn unbounded(&self, rgb: Spectrum) -> Spectrum {
        let m = rgb.max_component();
        if m.is_nan() || m <= 0.0 {
            return Spectrum::ZERO;
        }
        let scale = 2.0 * m;
        self.sigmoid(rgb2spec::srgb().lookup((rgb / scale).to_array()), scale)
    }

    /// The emission spectrum of an RGB radiance: its unbounded spectrum times the colour
    /// space's illuminant, D65 normalised to luminance 1 (pbrt-v4 `RGBIlluminantSpectrum`), so
    /// that (1, 1, 1) is white.
    #[inline]
    pub fn illuminant(&self, rgb: Spectrum) -> Spectrum {
        self.unbounded(rgb) * Spectrum(self.d65)
    }
}

impl SampledWavelengths {
    /// The emission spectrum of an RGB value that may have negative channels (the linear sRGB
    /// of a narrow-band photon lies outside the gamut): the spectra of its positive and
    /// negative parts, subtracted, so that nothing is clamped and sums of such values keep
    /// their colour (XYZ of the result = the value's, up to the fit error).
    #[inline]
    pub fn illuminant_signed(&self, rgb: Spectrum) -> Spectrum {
        let neg = Spectrum(-rgb.0.min(Vec4::ZERO));
        if neg.is_black() {
            return self.illuminant(rgb);
        }
        self.illuminant(Spectrum(rgb.0.max(Vec4::ZERO))) - self.illuminant(neg)
    }
}

/// What a camera sample's colour values mean: RGB channels, or four sampled wavelengths. It
/// travels with the sample down the call chain; every scene colour becomes a sample value
/// through it (identity in RGB mode, so RGB renders are unchanged).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Wavelengths {
    /// Linear RGB rendering.
    Rgb,
    /// Spectral rendering at these wavelengths.
    Sampled(SampledWavelengths),
}

impl Wavelengths {
    /// The wavelengths of a spectral sample from one uniform number.
    pub fn sample(u: f32) -> Self {
        Wavelengths::Sampled(SampledWavelengths::sample_visible(u))
    }

    /// True in spectral mode.
    #[inline]
    pub fn is_spectral(&self) -> bool {
        matches!(self, Wavelengths::Sampled(_))
    }

    /// The hero wavelength in spectral mode.
    #[inline]
    pub fn hero(&self) -> Option<f32> {
        match self {
            Wavelengths::Rgb => None,
            Wavelengths::Sampled(s) => Some(s.hero()),
        }
    }

    /// A reflectance given in RGB (values above one are upsampled as unbounded).
    #[inline]
    pub fn reflectance(&self, rgb: Spectrum) -> Spectrum {
        match self {
            Wavelengths::Rgb => rgb,
            Wavelengths::Sampled(s) if rgb.max_component() <= 1.0 => s.albedo(rgb),
            Wavelengths::Sampled(s) => s.unbounded(rgb),
        }
    }

    /// An unbounded quantity given in RGB (a conductor's η and k).
    #[inline]
    pub fn unbounded(&self, rgb: Spectrum) -> Spectrum {
        match self {
            Wavelengths::Rgb => rgb,
            Wavelengths::Sampled(s) => s.unbounded(rgb),
        }
    }

    /// An emitted radiance (or intensity, irradiance) given in RGB.
    #[inline]
    pub fn illuminant(&self, rgb: Spectrum) -> Spectrum {
        match self {
            Wavelengths::Rgb => rgb,
            Wavelengths::Sampled(s) => s.illuminant(rgb),
        }
    }

    /// A light's emission: `rgb` in RGB mode; in spectral mode its spectrum, or the RGB value
    /// upsampled when it has none.
    #[inline]
    pub fn emission(&self, rgb: Spectrum, spectrum: &super::EmissionSpectrum) -> Spectrum {
        match self {
            Wavelengths::Rgb => rgb,
            Wavelengths::Sampled(s) => match spectrum {
                super::EmissionSpectrum::Rgb(u) => u.illuminant(s),
                sp => s.eval(|l| sp.value(l)),
            },
        }
    }

    /// [`SampledWavelengths::illuminant_signed`] in spectral mode, `rgb` itself in RGB mode (the
    /// photon maps' flux).
    #[inline]
    pub fn illuminant_signed(&self, rgb: Spectrum) -> Spectrum {
        match self {
            Wavelengths::Rgb => rgb,
            Wavelengths::Sampled(s) => s.illuminant_signed(rgb),
        }
    }

    /// Keeps only the hero wavelength (a dispersive interface); nothing in RGB mode.
    #[inline]
    pub fn terminate_secondary(&mut self) {
        if let Wavelengths::Sampled(s) = self {
            s.terminate_secondary();
        }
    }

    /// The linear RGB value of a sample's result.
    #[inline]
    pub fn to_rgb(&self, l: Spectrum) -> Spectrum {
        match self {
            Wavelengths::Rgb => l,
            Wavelengths::Sampled(s) => s.to_rgb(l),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visible_pdf_integrates_to_one_and_matches_the_sampling() {
        let n = 47_000;
        let h = (cie::LAMBDA_MAX - cie::LAMBDA_MIN) as f64 / n as f64;
        let total: f64 = (0..n)
            .map(|i| visible_wavelength_pdf(cie::LAMBDA_MIN + (i as f64 + 0.5) as f32 * h as f32) as f64 * h)
            .sum();
        assert!((total - 1.0).abs() < 2e-3, "{total}");
        // The sampled wavelengths follow the pdf: the fraction below 538 nm.
        let below = (0..10_000)
            .filter(|&i| sample_visible_wavelength((i as f32 + 0.5) / 10_000.0) < 538.0)
            .count() as f64
            / 10_000.0;
        let expect: f64 = (0..n)
            .map(|i| cie::LAMBDA_MIN as f64 + (i as f64 + 0.5) * h)
            .filter(|&l| l < 538.0)
            .map(|l| visible_wavelength_pdf(l as f32) as f64 * h)
            .sum();
        assert!((below - expect).abs() < 2e-3, "{below} vs {expect}");
    }

    #[test]
    fn termination_keeps_the_hero_counted_once() {
        let mut s = SampledWavelengths::sample_visible(0.3);
        let l = Spectrum::splat(1.0);
        let hero_only = { s.with_pdf(Vec4::new(s.pdf.x, 0.0, 0.0, 0.0)).to_xyz(l) };
        s.terminate_secondary();
        assert!(s.secondary_terminated());
        let xyz = s.to_xyz(l);
        for k in 0..3 {
            assert!((xyz[k] - 4.0 * hero_only[k]).abs() <= 1e-6 * xyz[k].abs().max(1.0));
        }
        let again = {
            let mut t = s;
            t.terminate_secondary();
            t
        };
        assert_eq!(again, s);
    }

    #[test]
    fn the_fast_forms_match_the_definitions() {
        for i in 0..200 {
            let u = (i as f32 + 0.5) / 200.0;
            let s = SampledWavelengths::sample_visible(u);
            let (l, p) = (s.lambda.to_array(), s.pdf.to_array());
            for k in 0..4 {
                let mut up = u + k as f32 * 0.25;
                if up > 1.0 {
                    up -= 1.0;
                }
                assert!((l[k] - sample_visible_wavelength(up)).abs() < 1e-2, "{u}: {l:?}");
                let pd = visible_wavelength_pdf(l[k]);
                assert!((p[k] - pd).abs() <= 1e-4 * pd, "{u}: {p:?} vs {pd}");
            }
            for c in [
                [0.0, 0.0, 0.3],
                [1e-4, -0.1, 12.0],
                [-3e-5, 0.03, -5.0],
                [0.0, 0.0, f32::INFINITY],
            ] {
                let v = s.sigmoid(c, 2.0).to_lanes();
                for k in 0..4 {
                    let e = 2.0 * rgb2spec::eval(c, l[k]);
                    assert!((v[k] - e).abs() <= 1e-6, "{c:?}: {} vs {e}", v[k]);
                }
            }
        }
    }

    /// Out-of-gamut RGB (a narrow-band photon's) comes back as itself on average over the
    /// wavelengths: nothing is clamped.
    #[test]
    fn signed_upsampling_keeps_negative_channels() {
        for rgb in [
            Spectrum::rgb(-0.3, 1.0, 0.1),
            Spectrum::rgb(0.5, -0.05, 0.9),
            Spectrum::rgb(0.2, 0.4, 0.6),
        ] {
            let n = 4096;
            let mut acc = [0.0f64; 3];
            for i in 0..n {
                let s = SampledWavelengths::sample_visible((i as f32 + 0.5) / n as f32);
                let back = s.to_rgb(s.illuminant_signed(rgb)).to_array();
                for k in 0..3 {
                    acc[k] += back[k] as f64 / n as f64;
                }
            }
            for k in 0..3 {
                assert!((acc[k] - rgb.to_array()[k] as f64).abs() < 1e-2, "{rgb:?}: {acc:?}");
            }
        }
    }

    #[test]
    fn rgb_mode_is_the_identity() {
        let c = Spectrum::rgb(0.2, 0.5, 0.9);
        let w = Wavelengths::Rgb;
        assert_eq!(w.reflectance(c), c);
        assert_eq!(w.unbounded(c), c);
        assert_eq!(w.illuminant(c), c);
        assert_eq!(w.to_rgb(c), c);
    }
}
