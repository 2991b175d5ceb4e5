//! Tone mapping for 8-bit output: exposure in stops, clamping, sRGB encoding.

use crate::spectrum::Spectrum;

/// The sRGB opto-electronic transfer function (IEC 61966-2-1) on a value in [0, 1].
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// How linear radiance is compressed into [0, 1] before sRGB encoding.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ToneMap {
    /// Clip at 1 (the default: physically faithful below 1).
    #[default]
    Clamp,
    /// Reinhard's x / (1 + x) per channel (Reinhard et al. 2002).
    Reinhard,
    /// The ACES filmic curve fitted by Narkowicz (2015): x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14).
    Aces,
}

impl ToneMap {
    /// The curve applied to one exposed linear value.
    #[inline]
    pub fn apply(&self, x: f32) -> f32 {
        let x = x.max(0.0);
        match self {
            ToneMap::Clamp => x.min(1.0),
            ToneMap::Reinhard => x / (1.0 + x),
            ToneMap::Aces => ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0),
        }
    }
}

/// Scales by 2^exposure, clamps to [0, 1], encodes as sRGB and rounds to 8 bits.
pub fn tonemap_8bit(l: Spectrum, exposure: f32) -> [u8; 3] {
    tonemap_8bit_with(l, exposure, ToneMap::Clamp)
}

/// Scales by 2^exposure, applies `op`, encodes as sRGB and rounds to 8 bits; non-finite values
/// become black.
pub fn tonemap_8bit_with(l: Spectrum, exposure: f32, op: ToneMap) -> [u8; 3] {
    let scale = exposure.exp2();
    let c = |v: f32| {
        let v = if v.is_finite() { op.apply(v * scale) } else { 0.0 };
        (linear_to_srgb(v) * 255.0 + 0.5) as u8
    };
    [c(l.0.x), c(l.0.y), c(l.0.z)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_endpoints_and_exposure() {
        assert_eq!(tonemap_8bit(Spectrum::ZERO, 0.0), [0, 0, 0]);
        assert_eq!(tonemap_8bit(Spectrum::ONE, 0.0), [255, 255, 255]);
        assert_eq!(tonemap_8bit(Spectrum::splat(5.0), 0.0), [255, 255, 255]);
        // 0.2159 linear encodes to sRGB 128/255; one stop up from half of it gives the same.
        assert_eq!(tonemap_8bit(Spectrum::splat(0.2159), 0.0)[0], 128);
        assert_eq!(tonemap_8bit(Spectrum::splat(0.10795), 1.0)[0], 128);
        assert_eq!(tonemap_8bit(Spectrum::splat(f32::NAN), 0.0), [0, 0, 0]);
        // Reinhard maps 1 to ½ and keeps highlights below white; ACES is monotone into [0, 1].
        assert!((ToneMap::Reinhard.apply(1.0) - 0.5).abs() < 1e-6);
        assert!(tonemap_8bit_with(Spectrum::splat(50.0), 0.0, ToneMap::Reinhard)[0] < 255);
        let mut last = 0.0;
        for i in 0..100 {
            let v = ToneMap::Aces.apply(i as f32 * 0.2);
            assert!(v >= last && v <= 1.0);
            last = v;
        }
    }
}
