//! Emission spectra: Planck's law, CIE standard illuminants A and F11, and
//! user-supplied tabulated spectra.

/// Planck constant h in J·s (SI 2019, exact).
const PLANCK_H: f64 = 6.626_070_15e-34;
/// Speed of light in vacuum c in m/s (exact).
const LIGHT_C: f64 = 299_792_458.0;
/// Boltzmann constant k_B in J/K (SI 2019, exact).
const BOLTZMANN_K: f64 = 1.380_649e-23;
/// Wien's displacement constant b in m·K (CODATA 2018): λ_max = b / T.
const WIEN_B: f64 = 2.897_772_1e-3;

/// Planck's law in f64, wavelength in metres: `2hc² / λ⁵ / (exp(hc / (λ k_B T)) − 1)`.
fn planck_si(lambda_m: f64, temperature_k: f64) -> f64 {
    let x = PLANCK_H * LIGHT_C / (lambda_m * BOLTZMANN_K * temperature_k);
    2.0 * PLANCK_H * LIGHT_C * LIGHT_C / lambda_m.powi(5) / x.exp_m1()
}

/// Spectral radiance of a black body (Planck's law),
/// `B_λ(T) = 2hc² / λ⁵ / (exp(hc / (λ k_B T)) − 1)`, in W·sr⁻¹·m⁻³ (per metre of
/// wavelength), for `lambda_nm` in nm and `temperature_k` in kelvin.
///
/// Computed in f64 with the exact SI 2019 constants. Returns 0 when the
/// temperature or the wavelength is not positive (or is NaN).
pub fn planck(lambda_nm: f32, temperature_k: f32) -> f32 {
    if temperature_k.is_nan() || temperature_k <= 0.0 || lambda_nm.is_nan() || lambda_nm <= 0.0 {
        return 0.0;
    }
    planck_si(f64::from(lambda_nm) * 1e-9, f64::from(temperature_k)) as f32
}

/// Black-body spectrum normalised to a peak of 1: `B_λ(T) / B_λmax(T)` with
/// Wien's `λ_max = 2.8977721·10⁻³ m·K / T`, the convention of pbrt-v4's
/// `BlackbodySpectrum`. Returns 0 when the temperature or the wavelength is
/// not positive (or is NaN).
pub fn blackbody_normalized(lambda_nm: f32, temperature_k: f32) -> f32 {
    if temperature_k.is_nan() || temperature_k <= 0.0 || lambda_nm.is_nan() || lambda_nm <= 0.0 {
        return 0.0;
    }
    let t = f64::from(temperature_k);
    let peak = planck_si(WIEN_B / t, t);
    (planck_si(f64::from(lambda_nm) * 1e-9, t) / peak) as f32
}

/// CIE F11 relative spectral power distribution, 380–780 nm at 5 nm steps
/// (81 values), as published in CIE 015:2018 "Colorimetry", 4th ed., Table 10.1
/// and in the CIE dataset "Relative spectral power distributions of
/// illuminants representing typical fluorescent lamps",
/// DOI 10.25039/CIE.DS.ukaymjdn (CIE data tables are distributed under
/// CC BY-SA 4.0). The values are the CIE's own relative scale (not normalised
/// to 100 at 560 nm).
const F11_SPD: [f32; 81] = [
    0.91, 0.63, 0.46, 0.37, 1.29, 12.68, 1.59, 1.79, 2.46, 3.33, // 380–425
    4.49, 33.94, 12.13, 6.95, 7.19, 7.12, 6.72, 6.13, 5.46, 4.79, // 430–475
    5.66, 14.29, 14.96, 8.97, 4.72, 2.33, 1.47, 1.10, 0.89, 0.83, // 480–525
    1.18, 4.90, 39.59, 72.84, 32.61, 7.52, 2.83, 1.96, 1.67, 4.43, // 530–575
    11.28, 14.76, 12.73, 9.74, 7.33, 9.72, 55.27, 42.58, 13.18, 13.16, // 580–625
    12.26, 5.11, 2.07, 2.34, 3.58, 3.01, 2.48, 2.14, 1.54, 1.33, // 630–675
    1.46, 1.94, 2.00, 1.20, 1.35, 4.10, 5.58, 2.51, 0.57, 0.27, // 680–725
    0.23, 0.21, 0.24, 0.24, 0.20, 0.24, 0.32, 0.26, 0.16, 0.12, 0.09, // 730–780
];
const F11_START_NM: f32 = 380.0;
const F11_STEP_NM: f32 = 5.0;

/// CIE standard illuminants available by name (D65 is provided elsewhere).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NamedIlluminant {
    /// CIE standard illuminant A (incandescent tungsten, Planckian at 2856 K),
    /// evaluated from its defining formula in CIE 015:2018 §4.1 / ISO 11664-2.
    A,
    /// CIE F11 (narrow-band tri-phosphor fluorescent, CCT ≈ 4000 K), linearly
    /// interpolated from the CIE 5 nm table (CIE 015:2018 Table 10.1).
    F11,
}

/// Names accepted by [`named_illuminant`].
pub const ILLUMINANT_NAMES: &[&str] = &["A", "F11"];

impl NamedIlluminant {
    /// Relative spectral power at `lambda_nm` (nm).
    ///
    /// * `A`: `S_A(λ) = 100 · (560/λ)⁵ · (exp(1.435·10⁷ / (2848·560)) − 1) /
    ///   (exp(1.435·10⁷ / (2848·λ)) − 1)`, λ in nm, so `S_A(560) = 100`; defined
    ///   for any λ > 0 (0 otherwise).
    /// * `F11`: the CIE table at 5 nm from 380 to 780 nm, linearly interpolated;
    ///   0 outside 380–780 nm. On the CIE's own scale (peak 72.84 at 545 nm).
    pub fn value(&self, lambda_nm: f32) -> f32 {
        match self {
            NamedIlluminant::A => {
                if lambda_nm.is_nan() || lambda_nm <= 0.0 {
                    return 0.0;
                }
                let l = f64::from(lambda_nm);
                let c: f64 = 1.435e7 / 2848.0;
                let v = 100.0 * (560.0 / l).powi(5) * (c / 560.0).exp_m1() / (c / l).exp_m1();
                v as f32
            }
            NamedIlluminant::F11 => {
                let x = (lambda_nm - F11_START_NM) / F11_STEP_NM;
                let last = (F11_SPD.len() - 1) as f32;
                // Also rejects NaN.
                if !(0.0..=last).contains(&x) {
                    return 0.0;
                }
                let i = (x as usize).min(F11_SPD.len() - 2);
                let f = x - i as f32;
                F11_SPD[i] + f * (F11_SPD[i + 1] - F11_SPD[i])
            }
        }
    }
}

/// The CIE illuminant called `name` ("A" or "F11", case-sensitive), or `None`.
pub fn named_illuminant(name: &str) -> Option<NamedIlluminant> {
    match name {
        "A" => Some(NamedIlluminant::A),
        "F11" => Some(NamedIlluminant::F11),
        _ => None,
    }
}

/// A piecewise-linear spectrum through user-supplied `(λ nm, value)` points.
///
/// Between points the value is interpolated linearly; outside
/// `[wavelengths[0], wavelengths[n-1]]` it is 0, as pbrt-v4's
/// `PiecewiseLinearSpectrum`. A single point is the exception: it stands for a
/// constant spectrum, equal to that value at every wavelength.
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated {
    /// Sample wavelengths in nm, finite and strictly increasing.
    pub wavelengths: Vec<f32>,
    /// Sample values, finite and ≥ 0, one per wavelength.
    pub values: Vec<f32>,
}

impl Tabulated {
    /// Validates and builds a tabulated spectrum. Requires: equal lengths, at
    /// least one point, every wavelength finite and strictly greater than the
    /// previous one, every value finite and ≥ 0. The error names the first
    /// offending index and the reason.
    pub fn new(wavelengths: Vec<f32>, values: Vec<f32>) -> Result<Tabulated, String> {
        if wavelengths.len() != values.len() {
            return Err(format!(
                "tabulated spectrum has {} wavelengths but {} values",
                wavelengths.len(),
                values.len()
            ));
        }
        if wavelengths.is_empty() {
            return Err("tabulated spectrum needs at least one point".to_string());
        }
        for (i, (&l, &v)) in wavelengths.iter().zip(&values).enumerate() {
            if !l.is_finite() {
                return Err(format!("wavelength at index {i} is not finite ({l})"));
            }
            if i > 0 && l <= wavelengths[i - 1] {
                return Err(format!(
                    "wavelength at index {i} ({l} nm) is not greater than the previous one ({} nm); \
                     wavelengths must be strictly increasing",
                    wavelengths[i - 1]
                ));
            }
            if !v.is_finite() {
                return Err(format!("value at index {i} is not finite ({v})"));
            }
            if v < 0.0 {
                return Err(format!("value at index {i} is negative ({v})"));
            }
        }
        Ok(Tabulated { wavelengths, values })
    }

    /// Value at `lambda_nm`: linear interpolation between the bracketing
    /// points (binary search), 0 outside the tabulated range (and for NaN);
    /// a one-point table is constant everywhere.
    pub fn value(&self, lambda_nm: f32) -> f32 {
        let w = &self.wavelengths;
        let v = &self.values;
        let n = w.len();
        if n == 1 {
            return v[0];
        }
        if !(w[0]..=w[n - 1]).contains(&lambda_nm) {
            return 0.0;
        }
        // First index with wavelength > lambda, clamped so that i-1, i bracket it.
        let i = w.partition_point(|&x| x <= lambda_nm).clamp(1, n - 1);
        let f = (lambda_nm - w[i - 1]) / (w[i] - w[i - 1]);
        v[i - 1] + f * (v[i] - v[i - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32, rel: f32) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn planck_hand_value() {
        // 2hc² = 1.19104e-16 W·m²/sr; λ⁵ = (500e-9)⁵ = 3.125e-32 m⁵ → 3.81134e15;
        // hc/(λ k T) = 1.438777e-2 / (500e-9 · 5800) = 4.96130, exp − 1 = 141.778;
        // B = 2.68822e13 W·sr⁻¹·m⁻³.
        let b = planck(500.0, 5800.0);
        assert!(close(b, 2.688_22e13, 1e-4), "{b}");
        assert_eq!(planck(500.0, 0.0), 0.0);
        assert_eq!(planck(500.0, -10.0), 0.0);
        assert_eq!(planck(500.0, f32::NAN), 0.0);
        assert_eq!(planck(0.0, 5800.0), 0.0);
        // Very cold bodies underflow gracefully to 0 rather than NaN.
        assert_eq!(planck(400.0, 1.0), 0.0);
        // Monotone in temperature.
        assert!(planck(550.0, 3000.0) < planck(550.0, 6000.0));
    }

    #[test]
    fn wien_peak_is_one() {
        for t in [1000.0_f32, 2856.0, 5800.0, 6504.0, 10000.0] {
            let peak_nm = (WIEN_B / f64::from(t) * 1e9) as f32;
            let at_peak = blackbody_normalized(peak_nm, t);
            assert!((at_peak - 1.0).abs() < 1e-5, "T={t}: {at_peak}");
            for d in [0.97, 0.99, 1.01, 1.03] {
                let v = blackbody_normalized(peak_nm * d, t);
                assert!(v < 1.0 && v > 0.99, "T={t}, {d}: {v}");
            }
        }
        assert_eq!(blackbody_normalized(500.0, 0.0), 0.0);
        // 5800 K peaks near 499.6 nm.
        assert!(blackbody_normalized(500.0, 5800.0) > 0.9999);
    }

    #[test]
    fn illuminant_a() {
        let a = named_illuminant("A").unwrap();
        assert_eq!(a, NamedIlluminant::A);
        assert!((a.value(560.0) - 100.0).abs() < 1e-4);
        // CIE 015 Table 5 values.
        assert!(close(a.value(380.0), 9.7951, 1e-4));
        assert!(close(a.value(780.0), 241.675, 1e-4));
        assert!(a.value(400.0) < a.value(700.0));
        assert_eq!(a.value(0.0), 0.0);
    }

    #[test]
    fn illuminant_f11() {
        let f = named_illuminant("F11").unwrap();
        assert_eq!(f, NamedIlluminant::F11);
        assert_eq!(F11_SPD.len(), 81);
        assert_eq!(f.value(380.0), 0.91);
        assert_eq!(f.value(780.0), 0.09);
        assert_eq!(f.value(545.0), 72.84);
        assert!((f.value(547.5) - (72.84 + 32.61) / 2.0).abs() < 1e-4);
        assert_eq!(f.value(379.9), 0.0);
        assert_eq!(f.value(780.1), 0.0);
        assert_eq!(f.value(f32::NAN), 0.0);
        // The two tallest peaks (sampled at 1 nm) are the green ~545 nm and
        // red ~611 nm phosphor lines.
        let mut samples: Vec<(f32, f32)> = (380..=780).map(|l| (l as f32, f.value(l as f32))).collect();
        samples.sort_by(|a, b| b.1.total_cmp(&a.1));
        let first = samples[0].0;
        let second = samples.iter().find(|s| (s.0 - first).abs() > 20.0).unwrap().0;
        assert!((first - 545.0).abs() <= 2.0, "{first}");
        assert!((second - 611.0).abs() <= 3.0, "{second}");
        assert!(named_illuminant("D65").is_none());
        assert!(named_illuminant("f11").is_none());
        for n in ILLUMINANT_NAMES {
            assert!(named_illuminant(n).is_some());
        }
    }

    #[test]
    fn tabulated_validation() {
        let err = Tabulated::new(vec![400.0, 500.0], vec![1.0]).unwrap_err();
        assert!(err.contains("2 wavelengths") && err.contains("1 values"), "{err}");
        assert!(Tabulated::new(vec![], vec![]).is_err());
        let err = Tabulated::new(vec![400.0, 500.0, 500.0], vec![1.0, 1.0, 1.0]).unwrap_err();
        assert!(err.contains("index 2") && err.contains("strictly increasing"), "{err}");
        let err = Tabulated::new(vec![400.0, 390.0], vec![1.0, 1.0]).unwrap_err();
        assert!(err.contains("index 1"), "{err}");
        let err = Tabulated::new(vec![400.0, f32::NAN], vec![1.0, 1.0]).unwrap_err();
        assert!(err.contains("index 1") && err.contains("not finite"), "{err}");
        let err = Tabulated::new(vec![400.0, 500.0], vec![1.0, f32::NAN]).unwrap_err();
        assert!(err.contains("value at index 1") && err.contains("not finite"), "{err}");
        let err = Tabulated::new(vec![400.0, 500.0], vec![1.0, f32::INFINITY]).unwrap_err();
        assert!(err.contains("value at index 1"), "{err}");
        let err = Tabulated::new(vec![400.0, 500.0, 600.0], vec![1.0, 2.0, -0.5]).unwrap_err();
        assert!(err.contains("index 2") && err.contains("negative"), "{err}");
        assert!(Tabulated::new(vec![400.0, 500.0], vec![0.0, 0.0]).is_ok());
    }

    #[test]
    fn tabulated_interpolation() {
        let t = Tabulated::new(vec![400.0, 500.0, 700.0], vec![1.0, 3.0, 0.0]).unwrap();
        assert_eq!(t.value(400.0), 1.0);
        assert_eq!(t.value(450.0), 2.0);
        assert_eq!(t.value(500.0), 3.0);
        assert_eq!(t.value(600.0), 1.5);
        assert_eq!(t.value(700.0), 0.0);
        assert_eq!(t.value(399.0), 0.0);
        assert_eq!(t.value(701.0), 0.0);
        assert_eq!(t.value(f32::NAN), 0.0);
        let c = Tabulated::new(vec![550.0], vec![0.7]).unwrap();
        assert_eq!(c.value(300.0), 0.7);
        assert_eq!(c.value(550.0), 0.7);
        assert_eq!(c.value(900.0), 0.7);
    }
}
