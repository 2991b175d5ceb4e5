//! Statistical tests of every BSDF's sampling: χ² goodness of fit of `sample` against `pdf`
//! (as pbrt-v4's `bsdfs_test.cpp` and Mitsuba's `chi2.py`), consistency of the returned
//! weight and pdf with `eval` and `pdf`, and energy conservation.

use super::*;
use crate::math::PI;
use crate::sampling::Rng;

const THETA_BINS: usize = 16;
const PHI_BINS: usize = 32;

fn bin_of(w: Vec3A) -> usize {
    let theta = w.z.clamp(-1.0, 1.0).acos();
    let phi = w.y.atan2(w.x) + PI;
    let t = ((theta / PI) * THETA_BINS as f32) as usize;
    let p = ((phi / (2.0 * PI)) * PHI_BINS as f32) as usize;
    t.min(THETA_BINS - 1) * PHI_BINS + p.min(PHI_BINS - 1)
}

/// n·∫ pdf dω over one (θ, φ) bin by a sub × sub midpoint rule.
fn bin_integral(lobe: &Lobe, wo: Vec3A, bin: usize, sub: usize) -> f64 {
    let (ti, pi) = (bin / PHI_BINS, bin % PHI_BINS);
    let dt = PI as f64 / THETA_BINS as f64 / sub as f64;
    let dp = 2.0 * PI as f64 / PHI_BINS as f64 / sub as f64;
    let mut e = 0.0;
    for a in 0..sub {
        for b in 0..sub {
            let theta = (ti * sub + a) as f64 * dt + 0.5 * dt;
            let phi = (pi * sub + b) as f64 * dp + 0.5 * dp - PI as f64;
            let w = Vec3A::new(
                (theta.sin() * phi.cos()) as f32,
                (theta.sin() * phi.sin()) as f32,
                theta.cos() as f32,
            );
            e += lobe.pdf(wo, w) as f64 * theta.sin() * dt * dp;
        }
    }
    e
}

/// Expected sample counts per (θ, φ) bin: n·∫ pdf dω, refined (40 × 40 points) in the bins
/// that hold much of the mass, where narrow lobes make a coarse rule inaccurate.
fn expected(lobe: &Lobe, wo: Vec3A, n: usize) -> Vec<f64> {
    (0..THETA_BINS * PHI_BINS)
        .map(|bin| {
            let coarse = bin_integral(lobe, wo, bin, 6);
            let fine = if coarse > 1e-4 {
                bin_integral(lobe, wo, bin, 40)
            } else {
                coarse
            };
            fine * n as f64
        })
        .collect()
}

/// The χ² statistic over bins pooled so that each has ≥ 5 expected samples, and the degrees
/// of freedom.
fn chi2(observed: &[f64], expected: &[f64]) -> (f64, usize) {
    let mut idx: Vec<usize> = (0..observed.len()).collect();
    idx.sort_by(|&a, &b| expected[a].total_cmp(&expected[b]));
    let (mut stat, mut dof) = (0.0, 0usize);
    let (mut po, mut pe) = (0.0, 0.0);
    for i in idx {
        if expected[i] < 5.0 {
            po += observed[i];
            pe += expected[i];
            if pe >= 5.0 {
                stat += (po - pe) * (po - pe) / pe;
                dof += 1;
                po = 0.0;
                pe = 0.0;
            }
            continue;
        }
        stat += (observed[i] - expected[i]).powi(2) / expected[i];
        dof += 1;
    }
    if pe > 0.0 {
        stat += (po - pe) * (po - pe) / pe.max(1.0);
        dof += 1;
    }
    (stat, dof.saturating_sub(1).max(1))
}

/// Upper quantile of χ²(k) at a normal score z (Wilson & Hilferty 1931).
pub(super) fn chi2_quantile(k: usize, z: f64) -> f64 {
    let k = k as f64;
    let c = 2.0 / (9.0 * k);
    k * (1.0 - c + z * c.sqrt()).powi(3)
}

fn check_lobe(name: &str, lobe: Lobe, mode: TransportMode) {
    check_lobe_n(name, lobe, mode, 300_000);
}

/// [`check_lobe`] with `n` samples per direction.
fn check_lobe_n(name: &str, lobe: Lobe, mode: TransportMode, n: usize) {
    for (i, wo) in [
        Vec3A::new(0.0, 0.0, 1.0),
        Vec3A::new(0.6, 0.2, 0.77),
        Vec3A::new(-0.9, 0.3, 0.3),
        Vec3A::new(0.4, -0.1, -0.9),
    ]
    .into_iter()
    .enumerate()
    {
        let wo = wo.normalize();
        let mut rng = Rng::new(1234 + i as u64, name.len() as u64);
        let mut observed = vec![0.0f64; THETA_BINS * PHI_BINS];
        let (mut sum_w, mut sum_w2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let uc = rng.uniform();
            let u = rng.uniform2();
            let Some(s) = lobe.sample(wo, uc, u, mode) else {
                continue;
            };
            let w = s.weight.average() as f64;
            assert!(w.is_finite() && w >= 0.0, "{name}: weight {w}");
            assert!(
                s.weight.0.min_element() >= 0.0 && s.weight.is_finite(),
                "{name}: weight {:?}",
                s.weight
            );
            sum_w += w;
            sum_w2 += w * w;
            if s.delta {
                continue;
            }
            observed[bin_of(s.wi)] += 1.0;
            // The sample's own pdf and weight agree with pdf() and eval().
            let pdf = lobe.pdf(wo, s.wi);
            assert!(
                (pdf - s.pdf).abs() <= 1e-3 * pdf.max(1e-3),
                "{name}: pdf {} vs {}",
                s.pdf,
                pdf
            );
            let expect = lobe.eval(wo, s.wi, mode) * (s.wi.z.abs() / pdf);
            assert!(
                (expect.0 - s.weight.0).abs().max_element() <= 1e-3 * expect.max_component().max(1e-2),
                "{name}: weight"
            );
        }
        // Energy: the directional albedo ∫ f |cos| = E[weight] is at most 1.
        let mean = sum_w / n as f64;
        let se = ((sum_w2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
        assert!(
            mean <= 1.0 + 4.0 * se + 1e-3,
            "{name} at wo {wo:?}: albedo {mean} ± {se}"
        );
        if lobe.is_delta() {
            continue;
        }
        let exp = expected(&lobe, wo, n);
        let (stat, dof) = chi2(&observed, &exp);
        // z = 4.3: a false alarm rate of 1e-5 per test, so the whole suite passes reliably
        // with its fixed seeds while a wrong pdf (usually χ² ≫ 10·dof) is caught.
        let limit = chi2_quantile(dof, 4.3);
        assert!(
            stat < limit,
            "{name} at wo {wo:?}: χ² = {stat:.1} > {limit:.1} with {dof} dof"
        );
    }
}

#[test]
fn diffuse_and_phong_sample_their_pdf() {
    check_lobe(
        "diffuse",
        Lobe::Diffuse(Diffuse {
            reflectance: Spectrum::splat(0.8),
        }),
        TransportMode::Radiance,
    );
    for n in [5.0, 60.0] {
        let p = Phong {
            diffuse: Spectrum::splat(0.4),
            specular: Spectrum::splat(0.5),
            exponent: n,
        };
        check_lobe("phong", Lobe::Phong(p), TransportMode::Radiance);
    }
}

#[test]
fn rough_conductors_sample_their_pdf() {
    let (eta, k) = conductor_preset("Au").unwrap();
    for alpha in [0.1, 0.3, 0.7] {
        check_lobe(
            "conductor",
            Lobe::Conductor(Conductor {
                eta,
                k,
                alpha,
                distribution: crate::material::Distribution::Ggx,
                film: None,
            }),
            TransportMode::Radiance,
        );
    }
}

#[test]
fn beckmann_lobes_sample_their_pdf() {
    use crate::material::Distribution::Beckmann;
    let (eta, k) = conductor_preset("Cu").unwrap();
    for alpha in [0.1, 0.3, 0.7] {
        check_lobe(
            "beckmann conductor",
            Lobe::Conductor(Conductor {
                eta,
                k,
                alpha,
                distribution: Beckmann,
                film: None,
            }),
            TransportMode::Radiance,
        );
    }
    for eta in [1.5, 1.0 / 1.33] {
        check_lobe(
            "beckmann rough dielectric",
            Lobe::RoughDielectric(RoughDielectric {
                eta,
                alpha: 0.3,
                distribution: Beckmann,
                film: None,
            }),
            TransportMode::Importance,
        );
    }
    let mut p = Plastic::new(Spectrum::rgb(0.2, 0.4, 0.8), 1.5, 0.25);
    p.distribution = Beckmann;
    check_lobe("beckmann plastic", Lobe::Plastic(p), TransportMode::Radiance);
}

#[test]
fn plastics_sample_their_pdf() {
    for alpha in [0.0, 0.1, 0.4] {
        check_lobe(
            "plastic",
            Lobe::Plastic(Plastic::new(Spectrum::rgb(0.2, 0.4, 0.8), 1.5, alpha)),
            TransportMode::Radiance,
        );
    }
}

#[test]
fn rough_dielectrics_sample_their_pdf() {
    for alpha in [0.1, 0.3, 0.6] {
        for eta in [1.5, 1.0 / 1.33] {
            check_lobe(
                "rough dielectric",
                Lobe::RoughDielectric(RoughDielectric {
                    eta,
                    alpha,
                    distribution: crate::material::Distribution::Ggx,
                    film: None,
                }),
                TransportMode::Importance,
            );
        }
    }
}

#[test]
fn delta_lobes_conserve_energy() {
    check_lobe(
        "mirror",
        Lobe::Mirror(Mirror {
            reflectance: Spectrum::ONE,
        }),
        TransportMode::Radiance,
    );
    check_lobe(
        "glass",
        Lobe::Dielectric(Dielectric { eta: 1.5, film: None }),
        TransportMode::Importance,
    );
    let (eta, k) = conductor_preset("Cu").unwrap();
    check_lobe(
        "smooth conductor",
        Lobe::Conductor(Conductor {
            eta,
            k,
            alpha: 0.0,
            distribution: crate::material::Distribution::Ggx,
            film: None,
        }),
        TransportMode::Radiance,
    );
}

#[test]
fn blends_sample_their_mixture() {
    let a = Lobe::Diffuse(Diffuse {
        reflectance: Spectrum::splat(0.5),
    });
    let (eta, k) = conductor_preset("Ag").unwrap();
    let b = Lobe::Conductor(Conductor {
        eta,
        k,
        alpha: 0.2,
        distribution: crate::material::Distribution::Ggx,
        film: None,
    });
    let bsdf = Bsdf { a, b: Some((b, 0.3)) };
    let n = 200_000;
    let wo = Vec3A::new(0.3, 0.2, 0.9).normalize();
    let mut rng = Rng::new(77, 1);
    for _ in 0..n {
        let Some(s) = bsdf.sample(wo, rng.uniform(), rng.uniform2(), TransportMode::Radiance) else {
            continue;
        };
        let pdf = bsdf.pdf(wo, s.wi);
        assert!((pdf - s.pdf).abs() <= 1e-3 * pdf.max(1e-3));
    }
}

#[test]
fn reciprocity() {
    let mut rng = Rng::new(5, 5);
    let (eta, k) = conductor_preset("Al").unwrap();
    let lobes = [
        Lobe::Diffuse(Diffuse {
            reflectance: Spectrum::splat(0.7),
        }),
        Lobe::Phong(Phong {
            diffuse: Spectrum::splat(0.3),
            specular: Spectrum::splat(0.6),
            exponent: 20.0,
        }),
        Lobe::Conductor(Conductor {
            eta,
            k,
            alpha: 0.25,
            distribution: crate::material::Distribution::Ggx,
            film: None,
        }),
        Lobe::Plastic(Plastic::new(Spectrum::splat(0.5), 1.5, 0.2)),
    ];
    for lobe in lobes {
        for _ in 0..1000 {
            let a = crate::sampling::square_to_uniform_sphere(rng.uniform2());
            let b = crate::sampling::square_to_uniform_sphere(rng.uniform2());
            let (f1, f2) = (
                lobe.eval(a, b, TransportMode::Radiance),
                lobe.eval(b, a, TransportMode::Radiance),
            );
            assert!(
                (f1.0 - f2.0).abs().max_element() <= 1e-4 * f1.max_component().max(1.0),
                "{lobe:?}"
            );
        }
    }
}

#[test]
fn thin_film_variants_sample_their_pdf_and_conserve_energy() {
    use super::{Coating, ThinDielectric};
    use crate::math::Vec4;
    let lambda = Some(Vec4::new(430.0, 510.0, 590.0, 680.0));
    let film = |thickness: f32| Coating {
        ior: 1.45,
        thickness,
        lambda,
    };
    let n = 60_000;
    let (eta, k) = conductor_preset("Ag").unwrap();
    for (alpha, d) in [(0.0, 300.0), (0.3, 300.0), (0.3, 650.0)] {
        let c = Lobe::Conductor(Conductor {
            eta,
            k,
            alpha,
            distribution: crate::material::Distribution::Ggx,
            film: Some(film(d)),
        });
        check_lobe_n("coated conductor", c, TransportMode::Radiance, n);
    }
    for eta in [1.5, 1.0 / 1.33] {
        let d = Lobe::RoughDielectric(RoughDielectric {
            eta,
            alpha: 0.3,
            distribution: crate::material::Distribution::Ggx,
            film: Some(film(300.0)),
        });
        check_lobe_n("coated rough dielectric", d, TransportMode::Importance, n);
        let d = Lobe::Dielectric(Dielectric {
            eta,
            film: Some(film(300.0)),
        });
        check_lobe_n("coated glass", d, TransportMode::Importance, n);
    }
    for alpha in [0.0, 0.2] {
        let mut p = Plastic::new(Spectrum::rgb(0.2, 0.4, 0.8), 1.5, alpha);
        p.film = Some(film(400.0));
        check_lobe_n("coated plastic", Lobe::Plastic(p), TransportMode::Radiance, n);
    }
    for thickness in [None, Some(400.0)] {
        let t = Lobe::ThinDielectric(ThinDielectric {
            ior: 1.33,
            thickness,
            lambda,
        });
        check_lobe_n("thin dielectric", t, TransportMode::Radiance, n);
    }
    // The RGB (Belcour & Barla) form, energy and consistency only (it costs a few µs a call).
    let c = Lobe::Conductor(Conductor {
        eta,
        k,
        alpha: 0.3,
        distribution: crate::material::Distribution::Ggx,
        film: Some(Coating {
            ior: 1.45,
            thickness: 300.0,
            lambda: None,
        }),
    });
    check_lobe_n("coated conductor (rgb)", c, TransportMode::Radiance, 5_000);
}
