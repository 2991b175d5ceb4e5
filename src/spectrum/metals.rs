//! Measured complex indices of refraction `η + i·k` of conductors.
//!
//! Each table lists `(λ nm, η, k)` at the wavelengths of the original
//! measurement (converted from µm), covering at least 300–880 nm so that the
//! whole 360–830 nm rendering range is inside the data; beyond the table the
//! end values are held (flat extrapolation).
//!
//! Data were taken from the refractiveindex.info database (M. N. Polyanskiy,
//! <https://github.com/polyanskiy/refractiveindex.info-database>, dedicated to
//! the public domain under CC0 1.0):
//!
//! * Au, Ag, Cu: P. B. Johnson and R. W. Christy, "Optical constants of the
//!   noble metals", Phys. Rev. B 6, 4370–4379 (1972); room temperature,
//!   database files `main/{Au,Ag,Cu}/Johnson`.
//! * Al: A. D. Rakić, "Algorithm for the determination of intrinsic optical
//!   constants of metal films: application to aluminum", Appl. Opt. 34,
//!   4755–4767 (1995); database file `main/Al/Rakic`.

/// Gold, Johnson & Christy 1972 (see module docs), `(λ nm, η, k)`.
const AU: &[(f32, f32, f32)] = &[
    (300.9, 1.53, 1.889),
    (310.7, 1.53, 1.893),
    (320.4, 1.54, 1.898),
    (331.5, 1.48, 1.883),
    (342.5, 1.48, 1.871),
    (354.2, 1.50, 1.866),
    (367.9, 1.48, 1.895),
    (381.5, 1.46, 1.933),
    (397.4, 1.47, 1.952),
    (413.3, 1.46, 1.958),
    (430.5, 1.45, 1.948),
    (450.9, 1.38, 1.914),
    (471.4, 1.31, 1.849),
    (495.9, 1.04, 1.833),
    (520.9, 0.62, 2.081),
    (548.6, 0.43, 2.455),
    (582.1, 0.29, 2.863),
    (616.8, 0.21, 3.272),
    (659.5, 0.14, 3.697),
    (704.5, 0.13, 4.103),
    (756.0, 0.14, 4.542),
    (821.1, 0.16, 5.083),
    (892.0, 0.17, 5.663),
    (984.0, 0.22, 6.350),
];

/// Silver, Johnson & Christy 1972 (see module docs), `(λ nm, η, k)`.
const AG: &[(f32, f32, f32)] = &[
    (300.9, 1.34, 0.964),
    (310.7, 1.13, 0.616),
    (320.4, 0.81, 0.392),
    (331.5, 0.17, 0.829),
    (342.5, 0.14, 1.142),
    (354.2, 0.10, 1.419),
    (367.9, 0.07, 1.657),
    (381.5, 0.05, 1.864),
    (397.4, 0.05, 2.070),
    (413.3, 0.05, 2.275),
    (430.5, 0.04, 2.462),
    (450.9, 0.04, 2.657),
    (471.4, 0.05, 2.869),
    (495.9, 0.05, 3.093),
    (520.9, 0.05, 3.324),
    (548.6, 0.06, 3.586),
    (582.1, 0.05, 3.858),
    (616.8, 0.06, 4.152),
    (659.5, 0.05, 4.483),
    (704.5, 0.04, 4.838),
    (756.0, 0.03, 5.242),
    (821.1, 0.04, 5.727),
    (892.0, 0.04, 6.312),
    (984.0, 0.04, 6.992),
];

/// Copper, Johnson & Christy 1972 (see module docs), `(λ nm, η, k)`.
const CU: &[(f32, f32, f32)] = &[
    (300.9, 1.40, 1.679),
    (310.7, 1.38, 1.729),
    (320.4, 1.38, 1.783),
    (331.5, 1.34, 1.821),
    (342.5, 1.36, 1.864),
    (354.2, 1.37, 1.916),
    (367.9, 1.36, 1.975),
    (381.5, 1.33, 2.045),
    (397.4, 1.32, 2.116),
    (413.3, 1.28, 2.207),
    (430.5, 1.25, 2.305),
    (450.9, 1.24, 2.397),
    (471.4, 1.25, 2.483),
    (495.9, 1.22, 2.564),
    (520.9, 1.18, 2.608),
    (548.6, 1.02, 2.577),
    (582.1, 0.70, 2.704),
    (616.8, 0.30, 3.205),
    (659.5, 0.22, 3.747),
    (704.5, 0.21, 4.205),
    (756.0, 0.24, 4.665),
    (821.1, 0.26, 5.180),
    (892.0, 0.30, 5.768),
    (984.0, 0.32, 6.421),
];

/// Aluminium, Rakić 1995 (see module docs), `(λ nm, η, k)`. The interband
/// absorption near 800 nm shows up as the bump in η.
const AL: &[(f32, f32, f32)] = &[
    (309.96, 0.280_03, 3.7081),
    (326.28, 0.314_74, 3.9165),
    (364.66, 0.398_77, 4.3957),
    (413.28, 0.521_35, 5.0008),
    (442.80, 0.607_90, 5.3676),
    (476.87, 0.727_80, 5.7781),
    (516.60, 0.873_40, 6.2418),
    (563.57, 1.0728, 6.7839),
    (619.93, 1.3660, 7.4052),
    (652.25, 1.5724, 7.7354),
    (688.81, 1.8301, 8.0601),
    (729.32, 2.1606, 8.3565),
    (774.91, 2.6154, 8.4914),
    (794.78, 2.7675, 8.3866),
    (815.69, 2.7668, 8.2573),
    (837.74, 2.6945, 8.1878),
    (885.61, 2.2802, 8.1134),
    (911.66, 1.9739, 8.3058),
    (939.28, 1.6784, 8.5970),
    (968.63, 1.4867, 9.0655),
    (999.88, 1.4359, 9.4939),
];

/// Names accepted by [`metal`].
pub const METAL_NAMES: &[&str] = &["Au", "Ag", "Cu", "Al"];

/// A measured spectral complex index `η(λ) + i·k(λ)` of a conductor, held as a
/// `&'static` table of `(λ nm, η, k)` rows with strictly increasing λ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetalSpectrum {
    name: &'static str,
    table: &'static [(f32, f32, f32)],
}

impl MetalSpectrum {
    /// The metal's name, as passed to [`metal`].
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// First and last tabulated wavelengths in nm; outside them the end
    /// values are held.
    pub fn wavelength_range(&self) -> (f32, f32) {
        (self.table[0].0, self.table[self.table.len() - 1].0)
    }

    /// `(η, k)` at `lambda_nm`, linearly interpolated between the two
    /// bracketing measurements (binary search, O(log n)); clamped to the first
    /// or last row outside the table. A NaN wavelength yields the first row.
    #[inline]
    pub fn eta_k(&self, lambda_nm: f32) -> (f32, f32) {
        let t = self.table;
        // Index of the first row with λ > lambda_nm.
        let i = t.partition_point(|row| row.0 <= lambda_nm);
        if i == 0 {
            return (t[0].1, t[0].2);
        }
        if i == t.len() {
            let last = t[t.len() - 1];
            return (last.1, last.2);
        }
        let (l0, e0, k0) = t[i - 1];
        let (l1, e1, k1) = t[i];
        let f = (lambda_nm - l0) / (l1 - l0);
        (e0 + f * (e1 - e0), k0 + f * (k1 - k0))
    }

    /// The table's rows `(λ nm, η, k)`, λ strictly increasing.
    pub fn rows(&self) -> &'static [(f32, f32, f32)] {
        self.table
    }

    /// Normal-incidence reflectance from air,
    /// `R = ((η − 1)² + k²) / ((η + 1)² + k²)` (Born & Wolf, §14.2).
    pub fn normal_reflectance(&self, lambda_nm: f32) -> f32 {
        let (eta, k) = self.eta_k(lambda_nm);
        let k2 = k * k;
        ((eta - 1.0) * (eta - 1.0) + k2) / ((eta + 1.0) * (eta + 1.0) + k2)
    }
}

/// The measured spectrum of one of [`METAL_NAMES`] (case-sensitive): "Au",
/// "Ag", "Cu" (Johnson & Christy 1972) or "Al" (Rakić 1995). `None` otherwise.
pub fn metal(name: &str) -> Option<MetalSpectrum> {
    let (name, table) = match name {
        "Au" => ("Au", AU),
        "Ag" => ("Ag", AG),
        "Cu" => ("Cu", CU),
        "Al" => ("Al", AL),
        _ => return None,
    };
    Some(MetalSpectrum { name, table })
}

/// A conductor's η or k given as a table of `(λ nm, value)` points: linear in between, the end
/// values held outside (as the measured metals above), so that a copy of a metal's column
/// evaluates exactly as [`MetalSpectrum::eta_k`].
#[derive(Debug, Clone, PartialEq)]
pub struct IndexTable {
    wavelengths: Vec<f32>,
    values: Vec<f32>,
}

impl IndexTable {
    /// Checks and builds a table: as many values as wavelengths, at least one, wavelengths
    /// finite and strictly increasing, values finite and ≥ 0. The error names the first
    /// offending entry.
    pub fn new(wavelengths: Vec<f32>, values: Vec<f32>) -> Result<Self, String> {
        if wavelengths.len() != values.len() {
            return Err(format!("{} wavelengths but {} values", wavelengths.len(), values.len()));
        }
        if wavelengths.is_empty() {
            return Err("the table needs at least one point".into());
        }
        for (i, (&l, &v)) in wavelengths.iter().zip(&values).enumerate() {
            if !l.is_finite() || (i > 0 && l <= wavelengths[i - 1]) {
                return Err(format!(
                    "wavelength {i} ({l} nm) is not finite and greater than the one before"
                ));
            }
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("value {i} ({v}) is not finite and ≥ 0"));
            }
        }
        Ok(IndexTable { wavelengths, values })
    }

    /// The value at `lambda_nm`: linear between the bracketing points (binary search), the
    /// first or last value outside them (and the first for NaN).
    #[inline]
    pub fn value(&self, lambda_nm: f32) -> f32 {
        let (w, v) = (&self.wavelengths, &self.values);
        // Index of the first point with λ > lambda_nm, as `MetalSpectrum::eta_k`.
        let i = w.partition_point(|&l| l <= lambda_nm);
        if i == 0 {
            return v[0];
        }
        if i == w.len() {
            return v[v.len() - 1];
        }
        let f = (lambda_nm - w[i - 1]) / (w[i] - w[i - 1]);
        v[i - 1] + f * (v[i] - v[i - 1])
    }

    /// The linear sRGB colour RGB renders use: the table's CIE XYZ under D65 (1 nm steps over
    /// 360–830 nm), to sRGB. This is the projection that lancer's RGB → spectrum upsampling
    /// inverts, so a constant table gives that grey and the colour's upsampled spectrum has
    /// the table's colour. Channels may come out negative for saturated spectra; callers clamp.
    pub fn rgb(&self) -> [f32; 3] {
        use super::cie;
        cie::xyz_to_linear_srgb(cie::spectrum_to_xyz(|l| self.value(l) * cie::d65(l)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_interpolates_clamps_and_copies_a_metal_exactly() {
        let t = IndexTable::new(vec![400.0, 500.0, 700.0], vec![1.0, 2.0, 0.0]).unwrap();
        assert_eq!(t.value(400.0), 1.0);
        assert_eq!(t.value(450.0), 1.5);
        assert_eq!(t.value(600.0), 1.0);
        assert_eq!(t.value(300.0), 1.0);
        assert_eq!(t.value(900.0), 0.0);
        assert_eq!(t.value(f32::NAN), 1.0);
        let one = IndexTable::new(vec![550.0], vec![0.7]).unwrap();
        assert_eq!([one.value(300.0), one.value(550.0), one.value(900.0)], [0.7; 3]);
        for name in METAL_NAMES {
            let m = metal(name).unwrap();
            let col = |f: fn(&(f32, f32, f32)) -> f32| m.rows().iter().map(f).collect::<Vec<f32>>();
            let eta = IndexTable::new(col(|r| r.0), col(|r| r.1)).unwrap();
            let k = IndexTable::new(col(|r| r.0), col(|r| r.2)).unwrap();
            for i in 0..=1000 {
                let l = 250.0 + i as f32 * 0.7;
                assert_eq!((eta.value(l), k.value(l)), m.eta_k(l), "{name} at {l}");
            }
        }
        // A constant table is that grey in RGB.
        let rgb = IndexTable::new(vec![300.0, 900.0], vec![1.5, 1.5]).unwrap().rgb();
        assert!(rgb.iter().all(|c| (c - 1.5).abs() < 2e-3), "{rgb:?}");
        for (w, v) in [
            (vec![], vec![]),
            (vec![400.0], vec![1.0, 2.0]),
            (vec![500.0, 400.0], vec![1.0, 2.0]),
            (vec![400.0, 500.0], vec![1.0, -2.0]),
            (vec![400.0, f32::NAN], vec![1.0, 2.0]),
        ] {
            assert!(IndexTable::new(w, v).is_err());
        }
    }

    fn r(name: &str, lambda: f32) -> f32 {
        metal(name).unwrap().normal_reflectance(lambda)
    }

    #[test]
    fn tables_are_well_formed_and_cover_the_visible() {
        for name in METAL_NAMES {
            let m = metal(name).unwrap();
            assert_eq!(m.name(), *name);
            let (lo, hi) = m.wavelength_range();
            assert!(lo <= 360.0 && hi >= 830.0, "{name}: {lo}..{hi}");
            for w in m.table.windows(2) {
                assert!(w[1].0 > w[0].0, "{name}: not increasing at {}", w[1].0);
            }
            for &(l, eta, k) in m.table {
                assert!(
                    eta > 0.0 && k > 0.0 && eta.is_finite() && k.is_finite(),
                    "{name} at {l}"
                );
            }
        }
        assert!(metal("gold").is_none());
        assert!(metal("au").is_none());
    }

    #[test]
    fn interpolation_hits_nodes_and_midpoints_and_clamps() {
        let au = metal("Au").unwrap();
        assert_eq!(au.eta_k(548.6), (0.43, 2.455));
        let (eta, k) = au.eta_k((548.6 + 582.1) / 2.0);
        assert!((eta - 0.36).abs() < 1e-5 && (k - 2.659).abs() < 1e-5);
        assert_eq!(au.eta_k(100.0), (1.53, 1.889));
        assert_eq!(au.eta_k(2000.0), (0.22, 6.350));
        assert_eq!(au.eta_k(f32::INFINITY), (0.22, 6.350));
        assert!(au.eta_k(f32::NAN).0.is_finite());
    }

    #[test]
    fn gold_reflectance() {
        let r450 = r("Au", 450.0);
        let r550 = r("Au", 550.0);
        let r650 = r("Au", 650.0);
        assert!((0.33..0.45).contains(&r450), "{r450}");
        assert!((0.75..0.9).contains(&r550), "{r550}");
        assert!((0.93..0.98).contains(&r650), "{r650}");
    }

    #[test]
    fn silver_reflectance() {
        let mut l = 450.0;
        while l <= 700.0 {
            assert!(r("Ag", l) > 0.9, "Ag at {l}: {}", r("Ag", l));
            l += 10.0;
        }
    }

    #[test]
    fn copper_red_edge() {
        assert!(r("Cu", 450.0) < 0.65);
        assert!(r("Cu", 550.0) < 0.7);
        assert!(r("Cu", 620.0) > 0.85);
        assert!(r("Cu", 650.0) > 0.9);
        // The steepest rise is between 550 and 620 nm.
        let slope = |a: f32| r("Cu", a + 10.0) - r("Cu", a);
        let steepest = (400..700)
            .step_by(10)
            .map(|a| a as f32)
            .max_by(|a, b| slope(*a).total_cmp(&slope(*b)));
        let steepest = steepest.unwrap();
        assert!((550.0..=620.0).contains(&steepest), "{steepest}");
    }

    #[test]
    fn aluminium_flat_and_high() {
        for l in [450.0, 550.0, 650.0] {
            let v = r("Al", l);
            assert!((0.88..0.95).contains(&v), "Al at {l}: {v}");
        }
        // The 800 nm interband dip.
        assert!(r("Al", 820.0) < r("Al", 500.0));
    }

    #[test]
    fn same_order_as_rgb_presets() {
        // Mitsuba's RGB presets (R≈650, G≈550, B≈450 nm), as used by lancer.
        let presets = [
            ("Au", [0.143, 0.375, 1.442], [3.983, 2.386, 1.603]),
            ("Ag", [0.155, 0.117, 0.138], [4.828, 3.122, 2.147]),
            ("Cu", [0.200, 0.924, 1.102], [3.913, 2.453, 2.142]),
            ("Al", [1.657, 0.880, 0.521], [9.224, 6.270, 4.837]),
        ];
        for (name, eta_rgb, k_rgb) in presets {
            let m = metal(name).unwrap();
            for (i, l) in [650.0, 550.0, 450.0].into_iter().enumerate() {
                let (eta, k) = m.eta_k(l);
                // Within a factor of 4 for η (silver's η ≈ 0.05 is tiny and noisy), 1.5 for k.
                let re = eta / eta_rgb[i];
                let rk = k / k_rgb[i];
                assert!((0.25..4.0).contains(&re), "{name} η at {l}: {eta} vs {}", eta_rgb[i]);
                assert!((1.0 / 1.5..1.5).contains(&rk), "{name} k at {l}: {k} vs {}", k_rgb[i]);
            }
        }
    }
}
