//! The error function's pieces that sampling needs: erfc on x ≥ 0, 1 + erf, and erf⁻¹.

/// 1/√π.
pub const FRAC_1_SQRT_PI: f32 = 0.564_189_6;

/// erfc(x) for x ≥ 0, by Abramowitz & Stegun 7.1.26 (absolute error below 1.5·10⁻⁷):
/// t·(a₁ + t(a₂ + t(a₃ + t(a₄ + t a₅))))·e^(−x²), t = 1/(1 + p x).
#[inline]
pub fn erfc_positive(x: f32) -> f32 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t * (0.254_829_6 + t * (-0.284_496_74 + t * (1.421_413_7 + t * (-1.453_152 + t * 1.061_405_4))));
    poly * (-x * x).exp()
}

/// 1 + erf(x) = erfc(−x), accurate in both tails.
#[inline]
pub fn one_plus_erf(x: f32) -> f32 {
    if x < 0.0 {
        erfc_positive(-x)
    } else {
        2.0 - erfc_positive(x)
    }
}

/// The inverse error function, by Giles's single-precision approximation ("Approximating the
/// erfinv function", GPU Computing Gems, 2011), for |x| < 1 (clamped to ±0.99999).
pub fn erf_inv(x: f32) -> f32 {
    let x = x.clamp(-0.99999, 0.99999);
    let mut w = -((1.0 - x) * (1.0 + x)).ln();
    let p = if w < 5.0 {
        w -= 2.5;
        let mut p = 2.810_226_4e-8;
        for c in [
            3.432_739_4e-7,
            -3.523_387_7e-6,
            -4.391_506_5e-6,
            0.000_218_580_87,
            -0.001_253_725,
            -0.004_177_681_6,
            0.246_640_73,
            1.501_409_4,
        ] {
            p = c + p * w;
        }
        p
    } else {
        w = w.sqrt() - 3.0;
        let mut p = -0.000_200_214_26;
        for c in [
            0.000_100_950_56,
            0.001_349_343_2,
            -0.003_673_428_4,
            0.005_739_507_7,
            -0.007_622_461,
            0.009_438_870_5,
            1.001_674,
            2.832_976_8,
        ] {
            p = c + p * w;
        }
        p
    };
    p * x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_inv_matches_tabulated_values() {
        // erfinv from Abramowitz & Stegun / mpmath, 10 digits.
        for (x, y) in [
            (0.0, 0.0),
            (0.5, 0.476_936_28),
            (0.9, 1.163_087_2),
            (-0.3, -0.272_462_7),
            (0.999, 2.326_753_8),
        ] {
            assert!(
                (erf_inv(x) - y).abs() < 2e-6 * (1.0 + y.abs()),
                "erfinv({x}) = {} not {y}",
                erf_inv(x)
            );
        }
    }

    #[test]
    fn erfc_matches_tabulated_values() {
        // erfc from mpmath, 10 digits.
        for (x, y) in [
            (0.0f32, 1.0f32),
            (0.5, 0.479_500_1),
            (1.0, 0.157_299_2),
            (2.0, 0.004_677_735),
            (3.0, 2.209_05e-5),
        ] {
            assert!(
                (erfc_positive(x) - y).abs() < 2e-7,
                "erfc({x}) = {} not {y}",
                erfc_positive(x)
            );
            assert!((one_plus_erf(-x) - y).abs() < 2e-7);
        }
    }
}
