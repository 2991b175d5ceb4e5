//! Tests of the thin-film optics against closed forms and brute-force integration.

use super::*;

const LAMBDAS: [f64; 5] = [400.0, 480.0, 550.0, 630.0, 700.0];

// Minimal complex helpers on (re, im) tuples, independent of `Cx`.
type C2 = (f64, f64);
fn cmul(a: C2, b: C2) -> C2 {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}
fn cdiv(a: C2, b: C2) -> C2 {
    let d = b.0 * b.0 + b.1 * b.1;
    ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
}
fn csqrt(a: C2) -> C2 {
    // principal root (Im ≥ 0 for the arguments used here, whose imaginary part is ≥ 0)
    let r = (a.0 * a.0 + a.1 * a.1).sqrt();
    (((r + a.0) / 2.0).sqrt(), ((r - a.0) / 2.0).sqrt().copysign(a.1))
}

/// Real-valued Airy closed form for one polarisation.
fn airy_real(r12: f64, r23: f64, two_delta: f64) -> f64 {
    let c = 2.0 * r12 * r23 * two_delta.cos();
    (r12 * r12 + r23 * r23 + c) / (1.0 + r12 * r12 * r23 * r23 + c)
}

/// Airy closed form with a complex r23 = ρ e^{iφ} (real r12).
fn airy_cplx(r12: f64, r23: C2, two_delta: f64) -> f64 {
    let rho = (r23.0 * r23.0 + r23.1 * r23.1).sqrt();
    let phi = r23.1.atan2(r23.0);
    let c = 2.0 * r12 * rho * (two_delta + phi).cos();
    (r12 * r12 + rho * rho + c) / (1.0 + r12 * r12 * rho * rho + c)
}

#[test]
fn normal_incidence_closed_form() {
    for &(n1, n2, n3) in &[(1.0, 1.38, 1.5), (1.0, 2.3, 1.5), (1.33, 1.5, 1.0), (1.0, 1.2, 3.5)] {
        let r12 = (n1 - n2) / (n1 + n2);
        let r23 = (n2 - n3) / (n2 + n3);
        for &l in &LAMBDAS {
            for d in (0..=800).step_by(5) {
                let d = d as f64;
                let two_delta = 4.0 * PI * n2 * d / l;
                let want = airy_real(r12, r23, two_delta);
                let got = airy_reflectance(1.0, l as f32, n1 as f32, n2 as f32, d as f32, n3 as f32, 0.0);
                assert!(
                    (got as f64 - want).abs() < 2e-6,
                    "n={n1},{n2},{n3} λ={l} d={d}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn oblique_closed_form_s_and_p_dielectric() {
    let (n1, n3) = (1.0f64, 1.5f64);
    let cos1 = 60f64.to_radians().cos();
    let sin1 = 60f64.to_radians().sin();
    for &n2 in &[1.33f64, 2.0] {
        let cos2 = (1.0 - (n1 * sin1 / n2).powi(2)).sqrt();
        let cos3 = (1.0 - (n1 * sin1 / n3).powi(2)).sqrt();
        let rs12 = (n1 * cos1 - n2 * cos2) / (n1 * cos1 + n2 * cos2);
        let rs23 = (n2 * cos2 - n3 * cos3) / (n2 * cos2 + n3 * cos3);
        let rp12 = (n2 * cos1 - n1 * cos2) / (n2 * cos1 + n1 * cos2);
        let rp23 = (n3 * cos2 - n2 * cos3) / (n3 * cos2 + n2 * cos3);
        for &l in &LAMBDAS {
            for d in (0..=800).step_by(5) {
                let d = d as f64;
                let two_delta = 4.0 * PI * n2 * d * cos2 / l;
                let (rs, rp) = airy_reflectance_sp(cos1 as f32, l as f32, 1.0, n2 as f32, d as f32, 1.5, 0.0);
                let (ws, wp) = (airy_real(rs12, rs23, two_delta), airy_real(rp12, rp23, two_delta));
                assert!((rs as f64 - ws).abs() < 2e-6, "s n2={n2} λ={l} d={d}: {rs} vs {ws}");
                assert!((rp as f64 - wp).abs() < 2e-6, "p n2={n2} λ={l} d={d}: {rp} vs {wp}");
                let r = airy_reflectance(cos1 as f32, l as f32, 1.0, n2 as f32, d as f32, 1.5, 0.0);
                assert!((r as f64 - 0.5 * (ws + wp)).abs() < 2e-6);
            }
        }
    }
}

#[test]
fn closed_form_conductor_base() {
    let (n1, n2) = (1.0f64, 1.45f64);
    let n3: C2 = (0.155, 4.83);
    for &deg in &[0.0f64, 60.0] {
        let cos1 = deg.to_radians().cos();
        let sin1 = deg.to_radians().sin();
        let cos2 = (1.0 - (n1 * sin1 / n2).powi(2)).sqrt();
        // n3 cos θ3 = √(n3² − n1² sin² θ1), cos θ3 = that / n3
        let n3sq = cmul(n3, n3);
        let q3 = csqrt((n3sq.0 - (n1 * sin1).powi(2), n3sq.1));
        let cos3 = cdiv(q3, n3);
        let rs12 = (n1 * cos1 - n2 * cos2) / (n1 * cos1 + n2 * cos2);
        let rp12 = (n2 * cos1 - n1 * cos2) / (n2 * cos1 + n1 * cos2);
        let a = n2 * cos2;
        let rs23 = cdiv((a - q3.0, -q3.1), (a + q3.0, q3.1));
        let n3c2 = (n3.0 * cos2, n3.1 * cos2);
        let n2c3 = (n2 * cos3.0, n2 * cos3.1);
        let rp23 = cdiv((n3c2.0 - n2c3.0, n3c2.1 - n2c3.1), (n3c2.0 + n2c3.0, n3c2.1 + n2c3.1));
        for &l in &LAMBDAS {
            for d in (0..=800).step_by(5) {
                let d = d as f64;
                let two_delta = 4.0 * PI * n2 * d * cos2 / l;
                let (rs, rp) = airy_reflectance_sp(cos1 as f32, l as f32, 1.0, n2 as f32, d as f32, 0.155, 4.83);
                let (ws, wp) = (airy_cplx(rs12, rs23, two_delta), airy_cplx(rp12, rp23, two_delta));
                assert!((rs as f64 - ws).abs() < 2e-6, "s {deg}° λ={l} d={d}: {rs} vs {ws}");
                assert!((rp as f64 - wp).abs() < 2e-6, "p {deg}° λ={l} d={d}: {rp} vs {wp}");
            }
        }
    }
}

/// Bare-interface unpolarised Fresnel reflectance from real n1 into n3 = η + iκ, closed form.
fn bare_fresnel(cos1: f64, n1: f64, eta: f64, k: f64) -> f64 {
    let sin1sq = 1.0 - cos1 * cos1;
    let n3 = (eta, k);
    let n3sq = cmul(n3, n3);
    let q3 = csqrt((n3sq.0 - n1 * n1 * sin1sq, n3sq.1));
    let q1 = n1 * cos1;
    let rs = cdiv((q1 - q3.0, -q3.1), (q1 + q3.0, q3.1));
    // p: (n3² q1 − n1² q3) / (n3² q1 + n1² q3)
    let a = (n3sq.0 * q1, n3sq.1 * q1);
    let b = (n1 * n1 * q3.0, n1 * n1 * q3.1);
    let rp = cdiv((a.0 - b.0, a.1 - b.1), (a.0 + b.0, a.1 + b.1));
    0.5 * (rs.0 * rs.0 + rs.1 * rs.1 + rp.0 * rp.0 + rp.1 * rp.1)
}

#[test]
fn zero_thickness_is_bare_base() {
    for &(n1, n2, eta, k) in &[
        (1.0, 1.33, 1.5, 0.0),
        (1.0, 2.0, 0.155, 4.83),
        (1.5, 1.0, 1.2, 0.0),
        (1.0, 1.6, 1.0, 0.0),
    ] {
        for i in 1..=20 {
            // Reference evaluated at the f32-rounded inputs (R is not smooth at a critical angle).
            let c = (i as f32 / 20.0) as f64;
            let (n1, eta, k) = (n1 as f32 as f64, eta as f32 as f64, k as f32 as f64);
            let got = airy_reflectance(c as f32, 550.0, n1 as f32, n2 as f32, 0.0, eta as f32, k as f32);
            let want = bare_fresnel(c, n1, eta, k);
            assert!(
                (got as f64 - want).abs() < 1e-6,
                "cos={c} {n1},{n2},{eta},{k}: {got} vs {want}"
            );
            let rgb = airy_reflectance_rgb(c as f32, n1 as f32, n2 as f32, 0.0, [eta as f32; 3], [k as f32; 3]);
            for v in rgb {
                assert!((v as f64 - want).abs() < 1e-6);
            }
        }
    }
}

#[test]
fn range_sweep_including_tir() {
    let cases: &[(f32, f32, f32, f32)] = &[
        (1.0, 1.33, 1.5, 0.0),
        (1.0, 2.4, 1.5, 0.0),
        (1.5, 1.0, 1.5, 0.0),  // film below outside: TIR in the film
        (1.5, 1.33, 1.0, 0.0), // TIR at the base
        (1.0, 1.5, 0.155, 4.83),
        (1.33, 1.0, 0.2, 3.0),
        (1.0, 1.0, 1.5, 0.0),
        (2.0, 1.2, 1.1, 0.0),
    ];
    for &(n1, n2, eta, k) in cases {
        for ci in 0..=40 {
            let c = (ci as f32 / 40.0).max(1e-4);
            for d in (0..=1000).step_by(7) {
                for &l in &[380.0f32, 550.0, 780.0] {
                    let r = airy_reflectance(c, l, n1, n2, d as f32, eta, k);
                    assert!(
                        (0.0..=1.0).contains(&r) && r.is_finite(),
                        "{n1},{n2},{eta},{k} c={c} d={d}: {r}"
                    );
                    if k == 0.0 {
                        let t = airy_transmittance(c, l, n1, n2, d as f32, eta, k);
                        assert!((r + t - 1.0).abs() < 1e-6);
                    }
                }
            }
        }
    }
    // Exactly at the film's critical angle (removable 0/0 in the Airy quotient).
    let c_crit = (1.0f32 - (1.0f32 / 1.5).powi(2)).sqrt();
    let r = airy_reflectance(c_crit, 550.0, 1.5, 1.0, 100.0, 1.5, 0.0);
    assert!((0.0..=1.0).contains(&r));
}

#[test]
fn frustrated_total_internal_reflection() {
    // Glass / air gap / glass at 60°: beyond the critical angle (1.5·sin 60° > 1).
    let c = 0.5f32;
    assert!(airy_reflectance(c, 550.0, 1.5, 1.0, 0.0, 1.5, 0.0) < 1e-6); // no gap: no interface
    let thin = airy_reflectance(c, 550.0, 1.5, 1.0, 50.0, 1.5, 0.0);
    let thick = airy_reflectance(c, 550.0, 1.5, 1.0, 2000.0, 1.5, 0.0);
    assert!(thin > 0.05 && thin < 0.99, "{thin}");
    assert!(thick > 0.9999, "{thick}");
    // Monotone in the gap width (evanescent coupling decays).
    let mut prev = 0.0;
    for d in (0..=1000).step_by(10) {
        let r = airy_reflectance(c, 550.0, 1.5, 1.0, d as f32, 1.5, 0.0);
        assert!(r >= prev - 1e-6);
        prev = r;
    }
}

#[test]
fn quarter_wave_coating() {
    for &(n1, n3) in &[(1.0f32, 1.5f32), (1.0, 2.25), (1.33, 1.9)] {
        let nf = (n1 * n3).sqrt();
        for &l in &[450.0f32, 550.0, 650.0] {
            let d = l / (4.0 * nf);
            let r = airy_reflectance(1.0, l, n1, nf, d, n3, 0.0);
            assert!(r < 1e-6, "{n1},{n3} λ={l}: {r}");
        }
    }
}

#[test]
fn sheet() {
    for ci in 1..=20 {
        let c = ci as f32 / 20.0;
        let r1 = bare_fresnel(c as f64, 1.0, 1.5, 0.0);
        let want = r1 + (1.0 - r1).powi(2) * r1 / (1.0 - r1 * r1);
        let got = sheet_reflectance(c, 550.0, 1.5, None);
        assert!((got as f64 - want).abs() < 1e-6);
        assert!((sheet_transmittance(c, 550.0, 1.5, None) + got - 1.0).abs() < 1e-6);
        assert!(sheet_reflectance(c, 550.0, 1.5, Some(0.0)) < 1e-12);
        let coh = sheet_reflectance(c, 550.0, 1.5, Some(300.0));
        assert_eq!(coh, airy_reflectance(c, 550.0, 1.0, 1.5, 300.0, 1.0, 0.0));
    }
    // At normal incidence, averaging the coherent sheet over one period in thickness gives the
    // incoherent sum 2R/(1 + R).
    let (l, n) = (550.0f32, 1.5f32);
    let period = l / (2.0 * n);
    let steps = 2000;
    let mean: f64 = (0..steps)
        .map(|i| sheet_reflectance(1.0, l, n, Some(1000.0 + period * (i as f32 + 0.5) / steps as f32)) as f64)
        .sum::<f64>()
        / steps as f64;
    let inc = sheet_reflectance(1.0, l, n, None) as f64;
    assert!((mean - inc).abs() < 1e-4, "{mean} vs {inc}");
    // ior < 1 sheet (e.g. an air gap seen from air is trivial, but must stay in range).
    assert!((0.0..=1.0).contains(&sheet_reflectance(0.3, 550.0, 0.8, None)));
}

#[test]
fn integrate_rgb_white() {
    // A perfect reflector under D65 with the CIE 1931 tables is sRGB white.
    let w = integrate_rgb(|_| 1.0, cie::cie_xyz, cie::d65);
    println!("perfect reflector, CIE 1931 x D65, trapezoid: sRGB {w:?}");
    for v in w {
        assert!((v - 1.0).abs() < 1e-3, "{w:?}");
    }
    let raw = cie_white();
    println!(
        "raw white S(1) = {raw:?}, white-balance factors {:?}",
        raw.map(|v| 1.0 / v)
    );
    for v in raw {
        assert!((v - 1.0).abs() < 1e-3, "{raw:?}");
    }
    assert_eq!(integrate_rgb_cie(|_| 1.0), [1.0; 3]);
    // The Fourier form's white balance: its lobes carry unit mass per channel.
    let fit = rgb_fit();
    for c in 0..3 {
        let m: f64 = fit.lobes.iter().map(|g| g.rgb[c]).sum();
        let t: f64 = fit.weights.iter().map(|w| w[c]).sum();
        assert!((m - 1.0).abs() < 1e-12 && (t - 1.0).abs() < 1e-12);
    }
    // A grey reflector of 0.3 through both paths.
    let g = integrate_rgb_cie(|_| 0.3);
    for v in g {
        assert!((v - 0.3).abs() < 1e-6);
    }
}

/// [`integrate_rgb_cie`] clamped to [0, 1] like [`airy_reflectance_rgb`].
fn reference_rgb(r: impl Fn(f32) -> f32) -> [f32; 3] {
    integrate_rgb_cie(r).map(|v| v.clamp(0.0, 1.0))
}

#[test]
fn rgb_form_vs_spectral() {
    let cases: &[(&str, f32, f32, f32, f32)] = &[
        ("soap film 1.33 in air", 1.0, 1.33, 1.0, 0.0),
        ("TiO2-like 2.0 on glass", 1.0, 2.0, 1.5, 0.0),
        ("1.45 on conductor 0.155+4.83i", 1.0, 1.45, 0.155, 4.83),
    ];
    let mut worst = 0.0f32;
    for &(name, n1, n2, eta, k) in cases {
        for &cos_i in &[1.0f32, 0.5] {
            let mut max_err = 0.0f32;
            let mut at = 0;
            for d in (0..=800).step_by(2) {
                let want = reference_rgb(|l| airy_reflectance(cos_i, l, n1, n2, d as f32, eta, k));
                let got = airy_reflectance_rgb(cos_i, n1, n2, d as f32, [eta; 3], [k; 3]);
                for c in 0..3 {
                    let e = (got[c] - want[c]).abs();
                    if e > max_err {
                        max_err = e;
                        at = d;
                    }
                }
            }
            println!("RGB vs spectral, {name}, cos_i = {cos_i}: max |error| = {max_err:.6} (at d = {at} nm)");
            worst = worst.max(max_err);
        }
    }
    println!("RGB vs spectral, worst over all cases: {worst:.6}");
    // Measured worst 7.37e-4 (20 Gaussians, soap film at 60°, d = 482 nm); tolerance 1.5× that.
    assert!(worst < 1.1e-3, "{worst}");
}

#[test]
fn rgb_form_tir_fallback_and_per_channel_base() {
    let rgb = airy_reflectance_rgb(0.5, 1.5, 1.0, 100.0, [1.5; 3], [0.0; 3]);
    let want = reference_rgb(|l| airy_reflectance(0.5, l, 1.5, 1.0, 100.0, 1.5, 0.0));
    println!("TIR fallback: {rgb:?} vs {want:?}");
    for c in 0..3 {
        assert!((rgb[c] - want[c]).abs() < 1e-5, "{rgb:?} vs {want:?}");
    }
    // Per-channel base: each channel equals the uniform-base result for that channel's index.
    let eta = [0.18f32, 0.42, 1.37];
    let k = [3.4f32, 2.35, 1.77];
    let mixed = airy_reflectance_rgb(0.8, 1.0, 1.4, 250.0, eta, k);
    for c in 0..3 {
        let single = airy_reflectance_rgb(0.8, 1.0, 1.4, 250.0, [eta[c]; 3], [k[c]; 3]);
        assert!((mixed[c] - single[c]).abs() < 1e-6);
    }
}
