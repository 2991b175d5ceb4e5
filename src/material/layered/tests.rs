//! Tests of the layered BSDFs. Their `eval`, `sample` and `pdf` are stochastic, so the checks
//! are statistical, with tolerances from the measured variance:
//! - sampling agrees with evaluation: per (θ, φ) bin of the hemisphere the sum of `sample`'s
//!   weights estimates n·∫ f·|cos θ| dω, which `eval` estimates by quadrature; a χ² of the
//!   differences over their combined variances (the existing harness's quantile); for a rough
//!   coating over a smooth metal, where `eval` is too heavy-tailed away from the lobe for
//!   per-bin quadrature, the directional albedo by a million evaluations instead;
//! - `pdf` is positive wherever f is, integrates to about one, and is what `sample` reports;
//! - energy: the directional albedo is at most one, and one for a lossless white base;
//! - limits with known answers: index 1 gives the bare base (times the slab's transmittance),
//!   a smooth coating over white Lambert with no slab gives plastic's closed form, a smooth
//!   coating over a smooth metal gives the closed-form series of `specular`;
//! - reciprocity of the estimate's mean.

use super::*;
use crate::material::chi2::chi2_quantile;
use crate::material::{conductor_preset, Conductor, Plastic};
use crate::sampling::{square_to_cosine_hemisphere, square_to_uniform_sphere};

fn coated_diffuse(rho: f32, eta: f32, alpha: f32) -> Layered {
    Layered {
        interface: Interface { eta, alpha },
        base: Base::Diffuse(Spectrum::splat(rho)),
        thickness: 0.01,
        albedo: Spectrum::ZERO,
        g: 0.0,
        max_depth: 10,
        samples: 1,
    }
}

fn coated_conductor(eta: f32, alpha: f32, metal_alpha: f32) -> Layered {
    let (me, mk) = conductor_preset("Cu").unwrap();
    Layered {
        interface: Interface { eta, alpha },
        base: Base::Conductor(Conductor {
            eta: me,
            k: mk,
            alpha: metal_alpha,
            distribution: crate::material::Distribution::Ggx,
            film: None,
        }),
        thickness: 0.01,
        albedo: Spectrum::ZERO,
        g: 0.0,
        max_depth: 10,
        samples: 1,
    }
}

const WOS: [Vec3A; 3] = [
    Vec3A::new(0.0, 0.0, 1.0),
    Vec3A::new(0.6, 0.2, 0.77),
    Vec3A::new(-0.85, 0.3, -0.43),
];

const TB: usize = 8;
const PB: usize = 16;

fn hemi_bin(w: Vec3A) -> usize {
    let theta = w.z.abs().clamp(0.0, 1.0).acos();
    let phi = w.y.atan2(w.x) + PI;
    let t = ((theta / (0.5 * PI)) * TB as f32) as usize;
    let p = ((phi / (2.0 * PI)) * PB as f32) as usize;
    t.min(TB - 1) * PB + p.min(PB - 1)
}

/// ∫ f·|cos| over each bin on wo's side by a sub × sub midpoint rule of `eval`, with the
/// variance of that estimate (the spread of the integrand over the bin, as if random).
fn eval_integrals(l: &Layered, wo: Vec3A, sub: usize) -> Vec<(f64, f64)> {
    let s = wo.z.signum() as f64;
    let dt = 0.5 * PI as f64 / TB as f64 / sub as f64;
    let dp = 2.0 * PI as f64 / PB as f64 / sub as f64;
    (0..TB * PB)
        .map(|bin| {
            let (ti, pi) = (bin / PB, bin % PB);
            let (mut sum, mut sum2, mut area) = (0.0f64, 0.0f64, 0.0f64);
            for a in 0..sub {
                for b in 0..sub {
                    let theta = (ti * sub + a) as f64 * dt + 0.5 * dt;
                    let phi = (pi * sub + b) as f64 * dp + 0.5 * dp - PI as f64;
                    let w = Vec3A::new(
                        (theta.sin() * phi.cos()) as f32,
                        (theta.sin() * phi.sin()) as f32,
                        (s * theta.cos()) as f32,
                    );
                    let da = theta.sin() * dt * dp;
                    let x = l.eval(wo, w, TransportMode::Radiance).average() as f64 * theta.cos();
                    sum += x * da;
                    sum2 += x * x * da;
                    area += da;
                }
            }
            let m = (sub * sub) as f64;
            let mean = sum / area;
            let var_x = (sum2 / area - mean * mean).max(0.0);
            (sum, var_x * area * area / m)
        })
        .collect()
}

/// χ² of `sample`'s weighted histogram against `eval`'s quadrature; also checks `sample`'s
/// pdf against `pdf` and returns the mean weight (the directional albedo) and its error.
fn check_sampling(name: &str, l: &Layered, wo: Vec3A, n: usize) -> (f64, f64) {
    let wo = wo.normalize();
    let mut rng = Rng::new(99, hash_dir(wo));
    let mut w_bin = vec![0.0f64; TB * PB];
    let mut w2_bin = vec![0.0f64; TB * PB];
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let Some(s) = l.sample(wo, rng.uniform(), rng.uniform2(), TransportMode::Radiance) else {
            continue;
        };
        let w = s.weight.average() as f64;
        assert!(s.weight.is_finite() && s.weight.0.min_element() >= 0.0, "{name}: {s:?}");
        assert!(s.wi.z * wo.z > 0.0, "{name}: the base is opaque");
        sum += w;
        sum2 += w * w;
        if s.delta {
            continue;
        }
        assert_eq!(s.pdf, l.pdf(wo, s.wi), "{name}: sample's pdf is pdf()");
        let b = hemi_bin(s.wi);
        w_bin[b] += w;
        w2_bin[b] += w * w;
    }
    let exp = eval_integrals(l, wo, 10);
    let (mut stat, mut dof) = (0.0, 0usize);
    for b in 0..TB * PB {
        let (e, var_e) = (exp[b].0 * n as f64, exp[b].1 * (n as f64).powi(2));
        // The sampled sum's variance, estimated from its own samples (at least one sample's
        // worth, for bins that drew few).
        let var = w2_bin[b] + var_e;
        if var <= 0.0 || (e < 1e-9 * n as f64 && w_bin[b] == 0.0) {
            continue;
        }
        stat += (w_bin[b] - e).powi(2) / var;
        dof += 1;
    }
    let limit = chi2_quantile(dof.max(1), 4.3);
    assert!(
        stat < limit,
        "{name} at wo {wo:?}: χ² = {stat:.1} > {limit:.1} with {dof} bins"
    );
    let mean = sum / n as f64;
    let se = ((sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
    (mean, se)
}

#[test]
fn sampling_agrees_with_evaluation() {
    let mut scattering = coated_diffuse(0.7, 1.5, 0.3);
    scattering.thickness = 0.5;
    scattering.albedo = Spectrum::rgb(0.9, 0.6, 0.3);
    scattering.g = 0.4;
    let mut spectral = coated_conductor(1.5, 0.3, 0.3);
    if let Base::Conductor(c) = &mut spectral.base {
        c.eta = Spectrum::lanes([0.2, 0.6, 1.0, 1.1]);
        c.k = Spectrum::lanes([3.9, 3.0, 2.4, 2.1]);
    }
    let cases = [
        ("coated diffuse, smooth", coated_diffuse(0.8, 1.5, 0.0)),
        ("coated diffuse, rough", coated_diffuse(0.5, 1.5, 0.3)),
        ("coated diffuse, scattering slab", scattering),
        ("coated conductor, rough over rough", coated_conductor(1.5, 0.3, 0.3)),
        ("coated conductor, smooth over rough", coated_conductor(1.5, 0.0, 0.4)),
        ("coated conductor, spectral", spectral),
    ];
    for (name, l) in cases {
        for wo in WOS {
            let (albedo, se) = check_sampling(name, &l, wo, 120_000);
            assert!(albedo <= 1.0 + 4.0 * se, "{name}: albedo {albedo} ± {se}");
        }
    }
}

#[test]
fn pdf_covers_f_and_integrates_to_about_one() {
    for l in [
        coated_diffuse(0.5, 1.5, 0.3),
        coated_diffuse(0.5, 1.5, 0.0),
        coated_conductor(1.5, 0.2, 0.3),
        coated_conductor(1.33, 0.5, 0.0),
    ] {
        for wo in WOS {
            let wo = wo.normalize();
            let mut rng = Rng::new(7, 3);
            let n = 40_000;
            let mut integral = 0.0f64;
            for _ in 0..n {
                let wi = square_to_uniform_sphere(rng.uniform2());
                let pdf = l.pdf(wo, wi);
                let f = l.eval(wo, wi, TransportMode::Radiance);
                assert!(pdf >= 0.0 && pdf.is_finite());
                if wi.z * wo.z <= 0.0 {
                    assert_eq!(pdf, 0.0);
                    assert!(f.is_black());
                } else {
                    assert!(pdf > 0.0, "the defensive mixture keeps the pdf positive");
                }
                integral += pdf as f64 * 4.0 * PI as f64 / n as f64;
            }
            assert!((0.5..2.0).contains(&integral), "{l:?} at {wo:?}: ∫ pdf = {integral}");
        }
    }
}

/// The mean of `eval` at directions perturbed by tiny amounts (each perturbation seeds its own
/// walks), with its standard error.
fn eval_mean(l: &Layered, wo: Vec3A, wi: Vec3A, k: usize) -> (f64, f64) {
    let (mut s, mut s2) = (0.0f64, 0.0f64);
    for i in 0..k {
        let e = 1e-6 * (i as f32 + 1.0);
        let v = l
            .eval((wo + Vec3A::new(e, 0.0, 0.0)).normalize(), wi, TransportMode::Radiance)
            .average() as f64;
        s += v;
        s2 += v * v;
    }
    let m = s / k as f64;
    (m, ((s2 / k as f64 - m * m).max(0.0) / k as f64).sqrt())
}

#[test]
fn index_one_is_the_bare_base_through_the_slab() {
    let wo = Vec3A::new(0.3, -0.2, 0.9).normalize();
    let wi = Vec3A::new(-0.5, 0.4, 0.6).normalize();
    let slab = (-0.01 / wo.z - 0.01 / wi.z).exp();
    // Diffuse: f = ρ/π · exp(−h/cos θo − h/cos θi), exactly (one path).
    let l = coated_diffuse(0.6, 1.0, 0.0);
    let f = l.eval(wo, wi, TransportMode::Radiance).average();
    let expect = 0.6 * INV_PI_T * slab;
    assert!((f - expect).abs() < 1e-5 * expect.max(1.0), "{f} vs {expect}");
    let mut rng = Rng::new(1, 1);
    for _ in 0..100 {
        let s = l
            .sample(wo, rng.uniform(), rng.uniform2(), TransportMode::Radiance)
            .unwrap();
        let expect = 0.6 * (-0.01 / wo.z - 0.01 / s.wi.z).exp();
        assert!((s.weight.average() - expect).abs() < 1e-5, "{s:?}");
    }
    // Conductor: the bare rough metal's f, through the slab.
    let l = coated_conductor(1.0, 0.0, 0.3);
    let Base::Conductor(metal) = l.base else { unreachable!() };
    let f = l.eval(wo, wi, TransportMode::Radiance);
    let bare = metal.eval(wo, wi) * slab;
    assert!(
        (f.0 - bare.0).abs().max_element() < 1e-5 * bare.max_component().max(1.0),
        "{f:?} {bare:?}"
    );
}

const INV_PI_T: f32 = crate::math::INV_PI;

#[test]
fn a_smooth_coating_without_a_slab_is_plastic() {
    // Lambert under a smooth dielectric with no absorption in between has the closed form
    // f = ρ (1 − F(θo)) (1 − F(θi)) / (π η² (1 − ρ F_dr)) (plastic's diffuse term).
    for rho in [1.0f32, 0.5] {
        let mut l = coated_diffuse(rho, 1.5, 0.0);
        l.thickness = f32::MIN_POSITIVE;
        l.max_depth = 200;
        let p = Plastic::new(Spectrum::splat(rho), 1.5, 0.0);
        for (wo, wi) in [
            (Vec3A::new(0.0, 0.0, 1.0), Vec3A::new(0.5, 0.1, 0.8)),
            (Vec3A::new(0.7, 0.0, 0.5), Vec3A::new(-0.3, 0.6, 0.4)),
        ] {
            let (wo, wi) = (wo.normalize(), wi.normalize());
            let (m, se) = eval_mean(&l, wo, wi, 4000);
            let exact = p.eval(wo, wi).average() as f64;
            assert!(
                (m - exact).abs() < 4.0 * se + 0.002 * exact,
                "ρ {rho}: layered {m} ± {se} vs plastic {exact}"
            );
        }
    }
}

#[test]
fn white_furnace() {
    // A white base under a lossless slab reflects everything (up to the walk's truncation);
    // with absorption or grey bases, less.
    let mut lossless = coated_diffuse(1.0, 1.5, 0.0);
    lossless.thickness = f32::MIN_POSITIVE;
    lossless.max_depth = 100;
    let mut scattering = coated_diffuse(1.0, 1.5, 0.0);
    scattering.thickness = 0.1;
    scattering.albedo = Spectrum::ONE;
    scattering.g = -0.3;
    scattering.max_depth = 100;
    for (name, l, lo) in [
        ("lossless", lossless, 0.98),
        ("lossless scattering slab", scattering, 0.97),
    ] {
        for wo in WOS {
            let wo = wo.normalize();
            let mut rng = Rng::new(3, 4);
            let n = 100_000;
            let (mut s, mut s2) = (0.0f64, 0.0f64);
            for _ in 0..n {
                if let Some(x) = l.sample(wo, rng.uniform(), rng.uniform2(), TransportMode::Radiance) {
                    let w = x.weight.average() as f64;
                    s += w;
                    s2 += w * w;
                }
            }
            let m = s / n as f64;
            let se = ((s2 / n as f64 - m * m).max(0.0) / n as f64).sqrt();
            assert!(
                m <= 1.0 + 4.0 * se && m >= lo - 4.0 * se,
                "{name} at {wo:?}: {m} ± {se}"
            );
        }
    }
    // The default slab (thickness 0.01, σ_t = 1) absorbs a little, mostly along grazing
    // paths, and walks stop after 10 bounces: measured 0.865.
    let l = coated_diffuse(1.0, 1.5, 0.0);
    let (m, se) = check_sampling("default white", &l, WOS[1], 100_000);
    assert!(m < 1.0 && m > 0.8, "{m} ± {se}");
}

#[test]
fn smooth_over_smooth_metal_is_the_closed_form_series() {
    let l = coated_conductor(1.5, 0.0, 0.0);
    assert!(l.is_delta());
    for wo in WOS {
        let wo = wo.normalize();
        let lobes = l.specular(wo);
        let expect = lobes.reflection.unwrap().weight;
        let mut rng = Rng::new(5, 6);
        let n = 100_000;
        let mut sum = Spectrum::ZERO;
        for _ in 0..n {
            if let Some(s) = l.sample(wo, rng.uniform(), rng.uniform2(), TransportMode::Radiance) {
                assert!(s.delta && (s.wi - Vec3A::new(-wo.x, -wo.y, wo.z)).length() < 1e-4);
                sum += s.weight;
            }
        }
        let m = sum * (1.0 / n as f32);
        assert!((m.0 - expect.0).abs().max_element() < 0.01, "{m:?} vs {expect:?}");
    }
}

#[test]
fn reciprocal_on_average() {
    let mut scattering = coated_diffuse(0.6, 1.5, 0.2);
    scattering.thickness = 0.3;
    scattering.albedo = Spectrum::splat(0.8);
    for l in [
        coated_diffuse(0.7, 1.5, 0.3),
        coated_conductor(1.5, 0.3, 0.2),
        scattering,
    ] {
        let mut rng = Rng::new(11, 12);
        for _ in 0..4 {
            let a = square_to_uniform_sphere(rng.uniform2());
            let mut b = square_to_uniform_sphere(rng.uniform2());
            if a.z * b.z < 0.0 {
                b.z = -b.z;
            }
            let (fab, sab) = eval_mean(&l, a, b, 800);
            let (fba, sba) = eval_mean(&l, b, a, 800);
            let tol = 4.5 * (sab * sab + sba * sba).sqrt() + 1e-4;
            assert!(
                (fab - fba).abs() < tol,
                "{l:?}: f(a,b) {fab} ± {sab}, f(b,a) {fba} ± {sba}"
            );
        }
    }
}

/// The directional albedo by `sample`: the mean weight and its standard error (and a check
/// that non-delta samples report `pdf`'s value).
fn sample_albedo(l: &Layered, wo: Vec3A, n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Rng::new(seed, hash_dir(wo));
    let (mut s, mut s2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        if let Some(x) = l.sample(wo, rng.uniform(), rng.uniform2(), TransportMode::Radiance) {
            if !x.delta {
                assert_eq!(x.pdf, l.pdf(wo, x.wi), "sample's pdf is pdf()");
            }
            let w = x.weight.average() as f64;
            s += w;
            s2 += w * w;
        }
    }
    let m = s / n as f64;
    (m, ((s2 / n as f64 - m * m).max(0.0) / n as f64).sqrt())
}

/// The directional albedo ∫ f·|cos θ| dω by `eval`: one `eval` per cell of a k × k jittered
/// grid warped to the cosine-weighted hemisphere on wo's side, so each value is π·f. The
/// error is the spread of the values as if they were independent, which overstates the
/// stratified mean's error by the (small) share of the integrand's own variation.
fn eval_albedo(l: &Layered, wo: Vec3A, k: usize, seed: u64) -> (f64, f64) {
    let mut rng = Rng::new(seed, hash_dir(wo));
    let (mut s, mut s2) = (0.0f64, 0.0f64);
    for i in 0..k * k {
        let u = Vec2::new(
            ((i % k) as f32 + rng.uniform()) / k as f32,
            ((i / k) as f32 + rng.uniform()) / k as f32,
        );
        let mut wi = square_to_cosine_hemisphere(u.min(Vec2::splat(1.0 - f32::EPSILON)));
        if wo.z < 0.0 {
            wi.z = -wi.z;
        }
        let x = l.eval(wo, wi, TransportMode::Radiance).average() as f64 * PI as f64;
        s += x;
        s2 += x * x;
    }
    let n = (k * k) as f64;
    let m = s / n;
    (m, ((s2 / n - m * m).max(0.0) / n).sqrt())
}

/// A rough coating over a smooth metal: `eval` and `sample` agree on the directional albedo
/// within the combined standard error (4.3 σ, the histogram test's level).
///
/// The histogram χ² of [`check_sampling`] does not apply here. With a delta base `eval` has
/// a single strategy (the entrance's refraction sampled, the exit's BTDF evaluated towards
/// wi), so for wi away from the lobe its value comes from rare internal directions: in such
/// bins the largest 0.1 % of the values carry 12–20 % of the integral (max/mean up to
/// ~2000). A bin's 100 quadrature points (even 40 replicates of them) then typically fall
/// 15–25 % short of `sample`'s histogram and χ² reaches 260–390 over 128 bins (limit 209),
/// while 2 million `eval`s in such a bin match it (0.000892 ± 0.000003 against 0.00090 ±
/// 0.00001 at normal incidence, θ 45–56°, where the quadrature gave 0.00073). The 128-bin
/// quadrature's total has a 2.3 % standard deviation, skewed high: that was the "about 2 %"
/// this case used to be excused by (it read 0.5593 against 40 replicates' 0.5464 ± 0.0020
/// and `sample`'s 0.54559 ± 0.00014). Over the whole hemisphere the values are bounded and
/// the estimate is well behaved (z over 32 seeds: rms 0.9, largest 2.4), so the albedo is
/// checked strictly instead, by a million evaluations per direction.
#[test]
fn rough_coating_over_smooth_metal_albedo() {
    let l = coated_conductor(1.5, 0.35, 0.0);
    for wo in [Vec3A::new(0.3, 0.1, 0.9), WOS[2]] {
        let wo = wo.normalize();
        let (sampled, se_s) = sample_albedo(&l, wo, 200_000, 3);
        let (evaluated, se_e) = eval_albedo(&l, wo, 1024, 9);
        let z = (sampled - evaluated) / (se_s * se_s + se_e * se_e).sqrt();
        assert!(
            z.abs() < 4.3 && sampled <= 1.0,
            "at {wo:?}: sampled {sampled} ± {se_s}, evaluated {evaluated} ± {se_e} (z = {z:.2})"
        );
    }
}
