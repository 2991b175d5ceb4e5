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

/// Scales by 2^exposure, clamps to [0, 1], encodes as sRGB and rounds to 8 bits.
pub fn tonemap_8bit(l: Spectrum, exposure: f32) -> [u8; 3] {
    let scale = exposure.exp2();
    let c = |v: f32| {
        let v = if v.is_finite() {
            (v * scale).clamp(0.0, 1.0)
        } else {
            0.0
        };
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
    }
}
