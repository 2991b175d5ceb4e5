//! CIE colorimetry data and helpers: the CIE 1931 2° standard observer, the CIE standard illuminant D65 and the
//! linear sRGB (Rec. 709 primaries, D65 white) ↔ CIE XYZ matrices.
//!
//! Data sources (standard physical data, reproduced unchanged apart from f32 rounding):
//! - CIE 1931 2° colour matching functions x̄, ȳ, z̄, 1 nm, 360–830 nm: the dataset
//!   "CIE 1931 2 Degree Standard Observer" of the Python package colour-science 0.4.7
//!   (`colour/colorimetry/datasets/cmfs.py`, BSD-3-Clause; the package takes it from the CVRL database, which
//!   reproduces CIE 015:2004 / CIE 018:2019).
//! - CIE standard illuminant D65 relative spectral power distribution, 5 nm, 300–830 nm: 300–780 nm from
//!   colour-science 0.4.7 (`colour/colorimetry/datasets/illuminants/sds.py`, BSD-3-Clause, after CIE 15:2004),
//!   785–830 nm from the CIE's file `CIE_std_illum_D65.csv` (CIE 2019, DOI 10.25039/CIE.DS.hjfjmt59,
//!   CC BY-SA 4.0), whose 300–780 nm rows agree with colour-science.
//! - sRGB matrices: derived from the IEC 61966-2-1 primaries (0.64, 0.33), (0.30, 0.60), (0.15, 0.06) and the D65
//!   white point (0.3127, 0.3290); they round to the standard's four-decimal matrices.
//!
//! The arrays, in `tables.rs`, were produced by `extract.py` beside it from the colour-science sources.

mod tables;
use tables::{CIE_X, CIE_Y, CIE_Z, D65_RAW};

/// Shortest wavelength of the CIE tables, in nanometres.
pub const LAMBDA_MIN: f32 = 360.0;
/// Longest wavelength of the CIE tables, in nanometres.
pub const LAMBDA_MAX: f32 = 830.0;
/// Number of 1 nm samples in the colour matching function tables (360..=830 nm).
pub const CIE_SAMPLES: usize = 471;

/// ∫ ȳ(λ) dλ over 360–830 nm as the 1 nm sum Σ ȳ(λᵢ)·1 nm of the table (f64 sum of the f32 values).
pub const CIE_Y_INTEGRAL: f32 = 106.856_92;

/// Luminance of the raw D65 table, Σ S(λᵢ) ȳ(λᵢ) / CIE_Y_INTEGRAL at 1 nm; `d65` divides by it.
const D65_RAW_LUMINANCE: f32 = 98.889_97;

/// CIE 1931 2° colour matching functions (x̄, ȳ, z̄) at `lambda_nm`, linearly interpolated in the 1 nm table;
/// zero outside [LAMBDA_MIN, LAMBDA_MAX].
#[inline]
pub fn cie_xyz(lambda_nm: f32) -> [f32; 3] {
    let t = lambda_nm - LAMBDA_MIN;
    // `contains` is false for NaN, so NaN also gives zero.
    if !(0.0..=LAMBDA_MAX - LAMBDA_MIN).contains(&t) {
        return [0.0; 3];
    }
    let i = (t as usize).min(CIE_SAMPLES - 2);
    let f = t - i as f32;
    let lerp = |a: &[f32; CIE_SAMPLES]| a[i] + f * (a[i + 1] - a[i]);
    [lerp(&CIE_X), lerp(&CIE_Y), lerp(&CIE_Z)]
}

/// CIE standard illuminant D65 relative SPD at `lambda_nm` (linear interpolation in the 5 nm, 300–830 nm table,
/// zero outside), normalised to unit luminance: ∫ S ȳ dλ / CIE_Y_INTEGRAL = 1 (as pbrt-v4 normalises named
/// illuminants).
#[inline]
pub fn d65(lambda_nm: f32) -> f32 {
    let t = (lambda_nm - 300.0) * 0.2;
    if !(0.0..=(D65_RAW.len() - 1) as f32).contains(&t) {
        return 0.0;
    }
    let i = (t as usize).min(D65_RAW.len() - 2);
    let f = t - i as f32;
    (D65_RAW[i] + f * (D65_RAW[i + 1] - D65_RAW[i])) * (1.0 / D65_RAW_LUMINANCE)
}

/// XYZ → linear sRGB matrix (rows r, g, b), IEC 61966-2-1 with the D65 white point.
pub const XYZ_TO_SRGB: [[f64; 3]; 3] = [
    [
        3.240_969_941_904_522_6,
        -1.537_383_177_570_094,
        -0.498_610_760_293_003_4,
    ],
    [
        -0.969_243_636_280_879_6,
        1.875_967_501_507_720_4,
        0.041_555_057_407_175_6,
    ],
    [
        0.055_630_079_696_993_63,
        -0.203_976_958_888_976_5,
        1.056_971_514_242_878_4,
    ],
];

/// Linear sRGB → XYZ matrix (rows X, Y, Z), IEC 61966-2-1 with the D65 white point; the inverse of XYZ_TO_SRGB.
pub const SRGB_TO_XYZ: [[f64; 3]; 3] = [
    [0.412_390_799_265_959_3, 0.357_584_339_383_878, 0.180_480_788_401_834_3],
    [
        0.212_639_005_871_510_24,
        0.715_168_678_767_756,
        0.072_192_315_360_733_71,
    ],
    [
        0.019_330_818_715_591_82,
        0.119_194_779_794_625_98,
        0.950_532_152_249_660_7,
    ],
];

#[inline]
fn mul3(m: &[[f64; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    let row = |r: &[f64; 3]| (r[0] as f32) * v[0] + (r[1] as f32) * v[1] + (r[2] as f32) * v[2];
    [row(&m[0]), row(&m[1]), row(&m[2])]
}

/// CIE XYZ → linear sRGB: rgb = XYZ_TO_SRGB · xyz (no clamping).
#[inline]
pub fn xyz_to_linear_srgb(xyz: [f32; 3]) -> [f32; 3] {
    mul3(&XYZ_TO_SRGB, xyz)
}

/// Linear sRGB → CIE XYZ: xyz = SRGB_TO_XYZ · rgb.
#[inline]
pub fn linear_srgb_to_xyz(rgb: [f32; 3]) -> [f32; 3] {
    mul3(&SRGB_TO_XYZ, rgb)
}

/// Tristimulus values of a spectrum: XYZ = Σ s(λᵢ) (x̄, ȳ, z̄)(λᵢ) / CIE_Y_INTEGRAL over λᵢ = 360, 361, …, 830 nm
/// (1 nm rectangle rule, f64 accumulation). For a reflectance under D65 pass `|l| r(l) * d65(l)`.
pub fn spectrum_to_xyz(s: impl Fn(f32) -> f32) -> [f32; 3] {
    let mut acc = [0.0f64; 3];
    for i in 0..CIE_SAMPLES {
        let v = s(LAMBDA_MIN + i as f32) as f64;
        acc[0] += v * CIE_X[i] as f64;
        acc[1] += v * CIE_Y[i] as f64;
        acc[2] += v * CIE_Z[i] as f64;
    }
    let n = CIE_Y_INTEGRAL as f64;
    [(acc[0] / n) as f32, (acc[1] / n) as f32, (acc[2] / n) as f32]
}

/// The 1 nm table values (x̄, ȳ, z̄)(360 nm + i), i < CIE_SAMPLES (for integrators that want the raw samples).
#[inline]
pub fn cie_xyz_sample(i: usize) -> [f32; 3] {
    [CIE_X[i], CIE_Y[i], CIE_Z[i]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn y_integral_matches_table() {
        let s: f64 = CIE_Y.iter().map(|&v| v as f64).sum();
        assert!((s - CIE_Y_INTEGRAL as f64).abs() < 1e-4, "{s}");
        assert!((s - 106.857).abs() < 1e-2);
    }

    #[test]
    fn d65_has_unit_luminance() {
        let y = spectrum_to_xyz(d65)[1];
        assert!((y - 1.0).abs() < 1e-5, "{y}");
    }

    #[test]
    fn d65_maps_to_srgb_white() {
        let rgb = xyz_to_linear_srgb(spectrum_to_xyz(d65));
        for c in rgb {
            assert!((c - 1.0).abs() < 2e-3, "{rgb:?}");
        }
    }

    #[test]
    fn matrices_are_inverse() {
        for v in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.3, 0.5, 0.9]] {
            let w = xyz_to_linear_srgb(linear_srgb_to_xyz(v));
            for k in 0..3 {
                assert!((w[k] - v[k]).abs() < 1e-6, "{v:?} {w:?}");
            }
        }
        // Rounds to the four-decimal matrix printed in IEC 61966-2-1.
        assert!((SRGB_TO_XYZ[0][0] - 0.4124).abs() < 5e-5 && (XYZ_TO_SRGB[0][0] - 3.2406).abs() < 5e-4);
    }

    #[test]
    fn cie_xyz_interpolates_and_is_zero_outside() {
        assert_eq!(cie_xyz(359.9), [0.0; 3]);
        assert_eq!(cie_xyz(830.1), [0.0; 3]);
        assert_eq!(cie_xyz(f32::NAN), [0.0; 3]);
        assert_eq!(cie_xyz(555.0), cie_xyz_sample(195));
        assert_eq!(cie_xyz(830.0), cie_xyz_sample(470));
        let a = cie_xyz_sample(200);
        let b = cie_xyz_sample(201);
        let m = cie_xyz(560.5);
        for k in 0..3 {
            assert!((m[k] - 0.5 * (a[k] + b[k])).abs() < 1e-6);
        }
        assert!((cie_xyz(555.0)[1] - 1.0).abs() < 1e-3);
    }
}
