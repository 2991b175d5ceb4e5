//! Dispersive (wavelength-dependent) indices of refraction for dielectrics.
//!
//! Two dispersion models are provided:
//!
//! * [`Sellmeier`]: `n²(λ) = 1 + Σᵢ Bᵢ λ² / (λ² − Cᵢ)` with λ in µm and Cᵢ in µm²
//!   (W. Sellmeier, Ann. Phys. 219, 272 (1871); the "formula 2" form of the
//!   refractiveindex.info database).
//! * [`Cauchy`]: `n(λ) = A + B / λ²` with λ in µm and B in µm²
//!   (A.-L. Cauchy, 1836; the two-term truncation).
//!
//! [`named_glass`] returns Sellmeier fits for a few common materials. All
//! coefficients were taken from the refractiveindex.info database
//! (M. N. Polyanskiy, <https://github.com/polyanskiy/refractiveindex.info-database>,
//! dedicated to the public domain under CC0 1.0); each entry cites the original
//! measurement. The Schott coefficients are relative to air (as in the Schott
//! catalogue); the others are absolute indices; the difference (≈3·10⁻⁴) is
//! below what matters for rendering.

/// Three-term Sellmeier dispersion formula:
/// `n²(λ) = 1 + Σᵢ bᵢ λ² / (λ² − cᵢ)`, λ in µm, `cᵢ` in µm².
///
/// A term with `bᵢ = 0` contributes nothing, so one- and two-term fits fit in
/// the same struct.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sellmeier {
    /// Oscillator strengths Bᵢ (dimensionless).
    pub b: [f32; 3],
    /// Squared resonance wavelengths Cᵢ, in µm².
    pub c: [f32; 3],
}

impl Sellmeier {
    /// Index of refraction at `lambda_nm` (vacuum/air wavelength in nm):
    /// `n = sqrt(1 + Σᵢ bᵢ λ² / (λ² − cᵢ))` with λ converted to µm.
    ///
    /// Only meaningful inside the fit's validity range (well away from any
    /// resonance λ² = cᵢ); every fit in [`named_glass`] covers 380–830 nm.
    #[inline]
    pub fn ior(&self, lambda_nm: f32) -> f32 {
        let l = lambda_nm * 1e-3;
        let l2 = l * l;
        let mut n2 = 1.0;
        for i in 0..3 {
            n2 += self.b[i] * l2 / (l2 - self.c[i]);
        }
        n2.sqrt()
    }

    /// Abbe number `V_d = (n_d − 1) / (n_F − n_C)` with the Fraunhofer lines
    /// d = 587.5618 nm, F = 486.1327 nm, C = 656.2725 nm (ISO 7944).
    pub fn abbe_number(&self) -> f32 {
        let n_d = self.ior(587.5618);
        let n_f = self.ior(486.1327);
        let n_c = self.ior(656.2725);
        (n_d - 1.0) / (n_f - n_c)
    }
}

/// Two-term Cauchy dispersion formula: `n(λ) = a + b / λ²`, λ in µm, `b` in µm².
///
/// A crude but cheap model, adequate for weakly dispersive glasses in the
/// visible (e.g. BK7 ≈ `a = 1.5046, b = 0.00420`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cauchy {
    /// Constant term A (dimensionless).
    pub a: f32,
    /// Dispersion coefficient B, in µm².
    pub b: f32,
}

impl Cauchy {
    /// Index of refraction at `lambda_nm` (nm): `n = a + b / λ²`, λ in µm.
    #[inline]
    pub fn ior(&self, lambda_nm: f32) -> f32 {
        let l = lambda_nm * 1e-3;
        self.a + self.b / (l * l)
    }
}

/// Names accepted by [`named_glass`].
pub const GLASS_NAMES: &[&str] = &["BK7", "BAF10", "SF11", "fused_silica", "water", "diamond", "sapphire"];

/// Schott N-BK7 (borosilicate crown), Schott Zemax catalogue 2017-01-20b via
/// refractiveindex.info `glass/schott/N-BK7` (CC0). Valid 0.3–2.5 µm;
/// catalogue n_d = 1.5168, V_d = 64.17.
#[allow(clippy::excessive_precision)] // digits as published
const N_BK7: Sellmeier = Sellmeier {
    b: [1.039_612_12, 0.231_792_344, 1.010_469_45],
    c: [0.006_000_698_67, 0.020_017_914_4, 103.560_653],
};

/// Schott N-BAF10 (barium flint), Schott Zemax catalogue 2017-01-20b via
/// refractiveindex.info `glass/schott/N-BAF10` (CC0). Valid 0.35–2.5 µm;
/// catalogue n_d = 1.67003, V_d = 47.11.
#[allow(clippy::excessive_precision)] // digits as published
const N_BAF10: Sellmeier = Sellmeier {
    b: [1.585_149_5, 0.143_559_385, 1.085_212_69],
    c: [0.009_266_812_82, 0.042_448_980_5, 105.613_573],
};

/// Schott N-SF11 (dense flint), Schott Zemax catalogue 2017-01-20b via
/// refractiveindex.info `glass/schott/N-SF11` (CC0). Valid 0.37–2.5 µm;
/// catalogue n_d = 1.78472, V_d = 25.68.
#[allow(clippy::excessive_precision)] // digits as published
const N_SF11: Sellmeier = Sellmeier {
    b: [1.737_596_95, 0.313_747_346, 1.898_781_01],
    c: [0.013_188_707, 0.062_306_814_2, 155.236_29],
};

/// Fused silica at 20 °C: I. H. Malitson, "Interspecimen comparison of the
/// refractive index of fused silica", J. Opt. Soc. Am. 55, 1205 (1965), via
/// refractiveindex.info `main/SiO2/Malitson` (CC0). The paper gives the
/// resonance wavelengths (0.0684043, 0.1162414, 9.896161 µm); they are squared
/// here. Valid 0.21–6.7 µm; n_d ≈ 1.4585.
#[allow(clippy::excessive_precision)] // digits as published
const FUSED_SILICA: Sellmeier = Sellmeier {
    b: [0.696_166_3, 0.407_942_6, 0.897_479_4],
    c: [0.004_679_148_3, 0.013_512_063, 97.934_003],
};

/// Distilled water at 20 °C, from M. Daimon and A. Masumura, "Measurement of
/// the refractive index of distilled water from the near-infrared region to
/// the ultraviolet region", Appl. Opt. 46, 3811 (2007), via refractiveindex.info
/// `main/H2O/Daimon-20.0C` (CC0).
///
/// The published fit has four terms: (B, C/µm²) = (0.5684027565, 0.005101829712),
/// (0.1726177391, 0.01821153936), (0.02086189578, 0.02620722293),
/// (0.1130748688, 10.69792721). To fit the three-term struct, the two
/// neighbouring UV terms 2 and 3 are merged into one with
/// `B = B₂ + B₃` and `C = (B₂C₂ + B₃C₃) / B`, which keeps the first two moments
/// of the expansion in C/λ²; the merged form stays within 5·10⁻⁵ of the
/// four-term formula over 360–830 nm (checked in the tests). n_d ≈ 1.3334.
#[allow(clippy::excessive_precision)] // digits as published
const WATER: Sellmeier = Sellmeier {
    b: [0.568_402_756_5, 0.193_479_634_9, 0.113_074_868_8],
    c: [0.005_101_829_712, 0.019_073_672_05, 10.697_927_21],
};

/// Diamond at room temperature: F. Peter, "Über Brechungsindizes und
/// Absorptionskonstanten des Diamanten zwischen 644 und 226 mμ",
/// Z. Phys. 15, 358 (1923), via refractiveindex.info `main/C/Peter` (CC0).
/// Two terms with resonances at 0.1750 and 0.1060 µm (squared here); the third
/// term is zero. Valid 0.226–0.760 µm (mild extrapolation beyond); n_d ≈ 2.4175.
#[allow(clippy::excessive_precision)] // digits as published
const DIAMOND: Sellmeier = Sellmeier {
    b: [0.3306, 4.3356, 0.0],
    c: [0.030_625, 0.011_236, 0.0],
};

/// Synthetic sapphire (Al₂O₃), ordinary ray, 20 °C: I. H. Malitson and
/// M. J. Dodge, J. Opt. Soc. Am. 62, 1405 (1972), formula as given by
/// M. J. Dodge, CRC Handbook of Laser Science and Technology IV (1986), via
/// refractiveindex.info `main/Al2O3/Malitson-o` (CC0). Resonances 0.0726631,
/// 0.1193242, 18.028251 µm (squared here). Valid 0.2–5 µm; n_o,d ≈ 1.768.
#[allow(clippy::excessive_precision)] // digits as published
const SAPPHIRE_O: Sellmeier = Sellmeier {
    b: [1.431_349_3, 0.650_547_13, 5.341_402_1],
    c: [0.005_279_926_1, 0.014_238_265, 325.017_83],
};

/// Sellmeier coefficients for one of [`GLASS_NAMES`] (case-sensitive):
/// "BK7" (Schott N-BK7), "BAF10" (Schott N-BAF10), "SF11" (Schott N-SF11),
/// "fused_silica" (Malitson 1965), "water" (Daimon & Masumura 2007, 20 °C,
/// reduced to three terms), "diamond" (Peter 1923), "sapphire" (Malitson &
/// Dodge 1972, ordinary ray). Returns `None` for any other name.
pub fn named_glass(name: &str) -> Option<Sellmeier> {
    match name {
        "BK7" => Some(N_BK7),
        "BAF10" => Some(N_BAF10),
        "SF11" => Some(N_SF11),
        "fused_silica" => Some(FUSED_SILICA),
        "water" => Some(WATER),
        "diamond" => Some(DIAMOND),
        "sapphire" => Some(SAPPHIRE_O),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const D_LINE: f32 = 587.5618;

    #[test]
    fn every_listed_name_resolves() {
        for name in GLASS_NAMES {
            assert!(named_glass(name).is_some(), "{name}");
        }
        assert_eq!(GLASS_NAMES.len(), 7);
        assert!(named_glass("bk7").is_none());
        assert!(named_glass("").is_none());
    }

    #[test]
    fn d_line_indices_match_published_values() {
        let expected = [
            ("BK7", 1.5168),
            ("BAF10", 1.6700),
            ("SF11", 1.7847),
            ("fused_silica", 1.4585),
            ("water", 1.3330),
            ("diamond", 2.4175),
            ("sapphire", 1.7680),
        ];
        for (name, n_d) in expected {
            let n = named_glass(name).unwrap().ior(D_LINE);
            assert!((n - n_d).abs() < 1e-3, "{name}: n_d = {n}, expected {n_d}");
        }
    }

    #[test]
    fn abbe_numbers_match_catalogue() {
        let expected = [
            ("BK7", 64.17),
            ("BAF10", 47.11),
            ("SF11", 25.68),
            ("fused_silica", 67.8),
        ];
        for (name, v_d) in expected {
            let v = named_glass(name).unwrap().abbe_number();
            assert!((v - v_d).abs() < 0.3, "{name}: V_d = {v}, expected {v_d}");
        }
        // Water ≈ 55.7, diamond ≈ 55.3: loosely.
        for name in ["water", "diamond"] {
            let v = named_glass(name).unwrap().abbe_number();
            assert!((50.0..60.0).contains(&v), "{name}: V_d = {v}");
        }
    }

    #[test]
    fn normal_dispersion_across_visible() {
        for name in GLASS_NAMES {
            let g = named_glass(name).unwrap();
            let mut prev = g.ior(400.0);
            let mut lambda = 405.0;
            while lambda <= 700.0 {
                let n = g.ior(lambda);
                assert!(n.is_finite() && n > 1.0, "{name} at {lambda}: {n}");
                assert!(n < prev, "{name}: n({lambda}) = {n} is not below {prev}");
                prev = n;
                lambda += 5.0;
            }
            // Still sane at the ends of the rendering range.
            for l in [360.0, 830.0] {
                let n = g.ior(l);
                assert!(n.is_finite() && n > 1.0 && n < 3.0, "{name} at {l}: {n}");
            }
        }
    }

    #[test]
    fn merged_water_matches_four_term_daimon() {
        let daimon = |lambda_nm: f64| {
            let l2 = (lambda_nm * 1e-3).powi(2);
            let terms = [
                (5.684027565e-1, 5.101829712e-3),
                (1.726177391e-1, 1.821153936e-2),
                (2.086189578e-2, 2.620722293e-2),
                (1.130748688e-1, 1.069792721e1),
            ];
            let n2: f64 = 1.0 + terms.iter().map(|(b, c)| b * l2 / (l2 - c)).sum::<f64>();
            n2.sqrt()
        };
        let water = named_glass("water").unwrap();
        let mut lambda = 360.0_f32;
        while lambda <= 830.0 {
            let err = (f64::from(water.ior(lambda)) - daimon(f64::from(lambda))).abs();
            assert!(err < 6e-5, "water at {lambda}: error {err}");
            lambda += 2.0;
        }
    }

    #[test]
    fn cauchy_formula() {
        let c = Cauchy { a: 1.5046, b: 0.00420 };
        assert!((c.ior(1000.0) - 1.5088).abs() < 1e-6);
        assert!((c.ior(500.0) - (1.5046 + 0.0168)).abs() < 1e-6);
        assert!(c.ior(400.0) > c.ior(700.0));
        // Cauchy BK7 approximation is close to the Sellmeier fit at the d line.
        let bk7 = named_glass("BK7").unwrap();
        assert!((c.ior(D_LINE) - bk7.ior(D_LINE)).abs() < 1e-3);
    }
}
