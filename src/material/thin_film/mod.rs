//! Optics of thin films: coherent (Airy) reflectance of a single layer over a dielectric or
//! conducting base, the free-standing sheet (coherent and incoherent), and an RGB form that
//! integrates the interference analytically against the colour matching functions
//! (Belcour & Barla 2017, "A Practical Extension to Microfacet Theory for the Modeling of
//! Varying Iridescence").
//!
//! Conventions: media are numbered 1 (outside, real index n1), 2 (film, real index n2,
//! thickness d) and 3 (base, complex index n3 = η + iκ). All lengths are in nanometres.
//! For a medium j the normal component of the wave vector (in units of the vacuum wavenumber) is
//! q_j = n_j cos θ_j = √(n_j² − n1² sin² θ1), taking the root with Im ≥ 0 (evanescent or absorbed
//! waves decay away from the interface); under total internal reflection q_j is imaginary.
//! Internally everything is computed in f64; the public API is f32.

use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Neg, Sub};
use std::sync::OnceLock;

use crate::spectrum::cie;

// ---------------------------------------------------------------------------------------------
// Complex numbers (private).
// ---------------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq)]
struct Cx {
    re: f64,
    im: f64,
}

impl Cx {
    const ONE: Cx = Cx { re: 1.0, im: 0.0 };

    fn new(re: f64, im: f64) -> Self {
        Cx { re, im }
    }

    fn real(re: f64) -> Self {
        Cx { re, im: 0.0 }
    }

    fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }

    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }

    fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }

    fn scale(self, s: f64) -> Self {
        Cx::new(self.re * s, self.im * s)
    }

    /// Square root with Re ≥ 0 and, on the negative real axis (including −0 imaginary parts),
    /// Im ≥ 0, so that a transmitted wave never grows away from the interface.
    fn sqrt(self) -> Self {
        let r = self.abs();
        if r == 0.0 {
            return Cx::real(0.0);
        }
        let re = (0.5 * (r + self.re)).max(0.0).sqrt();
        let im = (0.5 * (r - self.re)).max(0.0).sqrt();
        Cx::new(re, if self.im < 0.0 { -im } else { im })
    }

    /// e^{i z}.
    fn exp_i(self) -> Self {
        let m = (-self.im).exp();
        Cx::new(m * self.re.cos(), m * self.re.sin())
    }
}

impl Add for Cx {
    type Output = Cx;
    fn add(self, o: Cx) -> Cx {
        Cx::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for Cx {
    type Output = Cx;
    fn sub(self, o: Cx) -> Cx {
        Cx::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for Cx {
    type Output = Cx;
    fn mul(self, o: Cx) -> Cx {
        Cx::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
}

impl Div for Cx {
    type Output = Cx;
    fn div(self, o: Cx) -> Cx {
        let d = o.norm_sqr();
        Cx::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

impl Neg for Cx {
    type Output = Cx;
    fn neg(self) -> Cx {
        Cx::new(-self.re, -self.im)
    }
}

// ---------------------------------------------------------------------------------------------
// Fresnel amplitudes and the Airy sum.
// ---------------------------------------------------------------------------------------------

/// The three-medium stack at one angle of incidence.
struct Stack {
    /// n_j² for j = 1, 2, 3.
    n_sq: [Cx; 3],
    /// q_j = n_j cos θ_j for j = 1, 2, 3.
    q: [Cx; 3],
}

impl Stack {
    fn new(cos_i: f64, n1: f64, n2: f64, n3: Cx) -> Self {
        let cos_i = cos_i.clamp(0.0, 1.0);
        let s = n1 * n1 * (1.0 - cos_i * cos_i); // n1² sin² θ1, conserved across layers
        let n_sq = [Cx::real(n1 * n1), Cx::real(n2 * n2), n3 * n3];
        let mut q2 = (n_sq[1] - Cx::real(s)).sqrt();
        // Exactly at the film's critical angle q2 = 0 and the Airy quotient becomes 0/0 (a
        // removable singularity); nudge q2 off it, the reflectance is continuous there.
        if q2.norm_sqr() < 1e-20 {
            q2 = Cx::real(1e-10);
        }
        let q = [Cx::real(n1 * cos_i), q2, (n_sq[2] - Cx::real(s)).sqrt()];
        Stack { n_sq, q }
    }

    /// Admittance of medium j for polarisation `pol` (0 = s: q_j; 1 = p: q_j / n_j²).
    fn y(&self, pol: usize, j: usize) -> Cx {
        if pol == 0 {
            self.q[j]
        } else {
            self.q[j] / self.n_sq[j]
        }
    }

    /// Fresnel amplitude reflection coefficient from medium a into medium b: (y_a − y_b)/(y_a + y_b).
    /// For s this is (n_a cos θ_a − n_b cos θ_b)/(n_a cos θ_a + n_b cos θ_b), for p
    /// (n_b cos θ_a − n_a cos θ_b)/(n_b cos θ_a + n_a cos θ_b).
    fn r(&self, pol: usize, a: usize, b: usize) -> Cx {
        let (ya, yb) = (self.y(pol, a), self.y(pol, b));
        (ya - yb) / (ya + yb)
    }

    /// Airy amplitude reflection coefficient of the film for polarisation `pol`.
    fn airy(&self, pol: usize, lambda: f64, d: f64) -> Cx {
        if d <= 0.0 {
            return self.r(pol, 0, 2);
        }
        let r12 = self.r(pol, 0, 1);
        let r23 = self.r(pol, 1, 2);
        // e^{2iδ}, δ = 2π d q2 / λ (complex under TIR, where it becomes a decay).
        let e = self.q[1].scale(4.0 * PI * d / lambda).exp_i();
        let r23e = r23 * e;
        (r12 + r23e) / (Cx::ONE + r12 * r23e)
    }
}

fn to_f32_unit(x: f64) -> f32 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(0.0, 1.0) as f32
    }
}

/// Reflectance of a single film for s and p polarisation separately, `(R_s, R_p)`.
///
/// Same arguments and formula as [`airy_reflectance`]: R_{s,p} = |r_{s,p}|² with
/// r = (r12 + r23·e^{2iδ}) / (1 + r12·r23·e^{2iδ}), δ = 2π·n_film·d·cos θ_film / λ.
pub fn airy_reflectance_sp(
    cos_i: f32,
    lambda_nm: f32,
    n_outside: f32,
    film_ior: f32,
    thickness_nm: f32,
    base_eta: f32,
    base_k: f32,
) -> (f32, f32) {
    let st = Stack::new(
        cos_i as f64,
        n_outside as f64,
        film_ior as f64,
        Cx::new(base_eta as f64, base_k as f64),
    );
    let (l, d) = (lambda_nm as f64, thickness_nm as f64);
    (
        to_f32_unit(st.airy(0, l, d).norm_sqr()),
        to_f32_unit(st.airy(1, l, d).norm_sqr()),
    )
}

/// Unpolarised reflectance of a thin film (Airy summation of all internal reflections).
///
/// A film of real index n2 = `film_ior` and thickness d = `thickness_nm` lies on a base of
/// complex index n3 = `base_eta` + i·`base_k`, lit from a medium of real index n1 = `n_outside`
/// at cos θ1 = `cos_i` and vacuum wavelength λ = `lambda_nm`. Per polarisation
/// r = (r12 + r23·e^{2iδ}) / (1 + r12·r23·e^{2iδ}),  δ = 2π·n2·d·cos θ2 / λ,
/// with the complex Fresnel amplitude coefficients r_ab; R = (|r_s|² + |r_p|²)/2 ∈ [0, 1].
/// cos θ2 is complex beyond the film's critical angle (frustrated total internal reflection) and
/// cos θ3 is complex for a conductor or beyond the base's critical angle. For d = 0 the bare
/// base's Fresnel reflectance from n1 is returned exactly.
pub fn airy_reflectance(
    cos_i: f32,
    lambda_nm: f32,
    n_outside: f32,
    film_ior: f32,
    thickness_nm: f32,
    base_eta: f32,
    base_k: f32,
) -> f32 {
    let (rs, rp) = airy_reflectance_sp(cos_i, lambda_nm, n_outside, film_ior, thickness_nm, base_eta, base_k);
    (0.5 * (rs + rp)).clamp(0.0, 1.0)
}

/// Unpolarised transmittance into the base of a thin film on a dielectric base: T = 1 − R.
///
/// R is [`airy_reflectance`] with the same arguments. This assumes no absorption in the film or
/// the base (`base_k` = 0, the intended use); if `base_k` > 0 the value is the fraction of energy
/// that enters the base, where it is absorbed.
pub fn airy_transmittance(
    cos_i: f32,
    lambda_nm: f32,
    n_outside: f32,
    film_ior: f32,
    thickness_nm: f32,
    base_eta: f32,
    base_k: f32,
) -> f32 {
    1.0 - airy_reflectance(cos_i, lambda_nm, n_outside, film_ior, thickness_nm, base_eta, base_k)
}

/// Unpolarised reflectance of a free-standing sheet of index `ior` in air (n = 1 both sides).
///
/// With `Some(d)` the sheet interferes with itself: [`airy_reflectance`] with n1 = 1, n2 = `ior`,
/// n3 = 1 (the wavelength matters). With `None` the two interfaces add incoherently (pbrt-v4's
/// thin dielectric): R' = R + T²·R / (1 − R²) with R the single-interface unpolarised Fresnel
/// reflectance at `cos_i` and T = 1 − R (R' = 1 if R = 1); `lambda_nm` is then unused.
pub fn sheet_reflectance(cos_i: f32, lambda_nm: f32, ior: f32, thickness_nm: Option<f32>) -> f32 {
    match thickness_nm {
        Some(d) => airy_reflectance(cos_i, lambda_nm, 1.0, ior, d, 1.0, 0.0),
        None => {
            let st = Stack::new(cos_i as f64, 1.0, 1.0, Cx::real(ior as f64));
            let r = 0.5 * (st.r(0, 0, 2).norm_sqr() + st.r(1, 0, 2).norm_sqr());
            if r >= 1.0 {
                return 1.0;
            }
            let t = 1.0 - r;
            to_f32_unit(r + t * t * r / (1.0 - r * r))
        }
    }
}

/// Transmittance of a free-standing sheet in air: T' = 1 − R' with R' = [`sheet_reflectance`]
/// (lossless sheet, no absorption).
pub fn sheet_transmittance(cos_i: f32, lambda_nm: f32, ior: f32, thickness_nm: Option<f32>) -> f32 {
    1.0 - sheet_reflectance(cos_i, lambda_nm, ior, thickness_nm)
}

// ---------------------------------------------------------------------------------------------
// Colour: the CIE 1931 observer under D65 as linear sRGB channel weights; spectral integration.
// ---------------------------------------------------------------------------------------------

/// Brute-force spectral integration of a reflectance spectrum to linear sRGB:
/// XYZ = ∫ r(λ)·illum(λ)·(x̄, ȳ, z̄)(λ) dλ / ∫ illum(λ)·ȳ(λ) dλ over 360–830 nm (trapezoid rule,
/// 1 nm steps), then [`cie::xyz_to_linear_srgb`]. `cmf` returns [x̄, ȳ, z̄] at λ (nm), `illum` the
/// illuminant's relative power. With [`cie::cie_xyz`] and [`cie::d65`] a perfect reflector maps to
/// (1, 1, 1) within 1e-3 (no white balance is applied; see [`integrate_rgb_cie`]).
pub fn integrate_rgb(r: impl Fn(f32) -> f32, cmf: impl Fn(f32) -> [f32; 3], illum: impl Fn(f32) -> f32) -> [f32; 3] {
    let mut xyz = [0.0f64; 3];
    let mut norm = 0.0f64;
    for l in 360..=830 {
        let lambda = l as f32;
        let w = if l == 360 || l == 830 { 0.5 } else { 1.0 };
        let e = illum(lambda) as f64 * w;
        let c = cmf(lambda);
        let re = r(lambda) as f64 * e;
        for k in 0..3 {
            xyz[k] += re * c[k] as f64;
        }
        norm += e * c[1] as f64;
    }
    cie::xyz_to_linear_srgb(xyz.map(|v| (v / norm) as f32))
}

/// Raw linear sRGB of a perfect reflector under D65 with the CIE 1931 2° tables, the quantity
/// [`integrate_rgb_cie`] and [`airy_reflectance_rgb`] divide by per channel.
fn cie_white() -> [f32; 3] {
    static WHITE: OnceLock<[f32; 3]> = OnceLock::new();
    *WHITE.get_or_init(|| cie_rgb_raw(|_| 1.0))
}

fn cie_rgb_raw(r: impl Fn(f32) -> f32) -> [f32; 3] {
    cie::xyz_to_linear_srgb(cie::spectrum_to_xyz(|l| r(l) * cie::d65(l)))
}

/// Linear sRGB of a reflectance spectrum under CIE D65 with the CIE 1931 2° observer, white-balanced.
///
/// rgb_c = S_c(r) / S_c(1) with S(r) = [`cie::xyz_to_linear_srgb`]([`cie::spectrum_to_xyz`] of
/// r(λ)·D65(λ), D65 = [`cie::d65`]), the 1 nm sum over 360–830 nm. The per-channel division (by
/// S(1) ≈ (1.000162, 0.999976, 0.999759), i.e. factors 1/S(1) within 2.5e-4 of 1) makes a perfect reflector
/// exactly (1, 1, 1); it is the white balance [`airy_reflectance_rgb`] uses. No clamping.
pub fn integrate_rgb_cie(r: impl Fn(f32) -> f32) -> [f32; 3] {
    let v = cie_rgb_raw(r);
    let w = cie_white();
    [v[0] / w[0], v[1] / w[1], v[2] / w[2]]
}

// ---------------------------------------------------------------------------------------------
// RGB form (Belcour & Barla 2017).
// ---------------------------------------------------------------------------------------------

/// One Gaussian in wavenumber ν = 1/λ (nm⁻¹) of the fitted channel weights: `rgb[c]`·N(ν; mean, var),
/// with the mean and variance kept in [`RgbFit`] (evenly spaced means, one common variance).
#[derive(Clone, Copy)]
struct NuGaussian {
    rgb: [f64; 3],
}

struct RgbFit {
    /// The lobes, with means `nu0 + j·spacing` and the common variance `var`.
    lobes: Vec<NuGaussian>,
    nu0: f64,
    spacing: f64,
    var: f64,
    /// White-balanced channel weights at λ = 360, 361, …, 830 nm (each channel sums to 1).
    weights: Vec<[f64; 3]>,
}

/// White-balanced linear sRGB channel weights w_c(λ) = M·(x̄, ȳ, z̄)(λ)·D65(λ) / (CIE_Y_INTEGRAL·S_c(1))
/// per nm, M the XYZ → sRGB matrix, S_c(1) the raw white of [`integrate_rgb_cie`].
fn srgb_weight(lambda: f32) -> [f64; 3] {
    let s = cie::d65(lambda) / cie::CIE_Y_INTEGRAL;
    let rgb = cie::xyz_to_linear_srgb(cie::cie_xyz(lambda).map(|v| v * s));
    let w = cie_white();
    [0, 1, 2].map(|c| rgb[c] as f64 / w[c] as f64)
}

/// Gaussian fit, in wavenumber, of the sRGB channel sensitivities (CIE 1931 2° × D65).
///
/// With ν = 1/λ, ∫ f(λ) w_c(λ) dλ = ∫ f(1/ν) W_c(ν) dν, W_c(ν) = w_c(1/ν)/ν², where w_c is
/// [`srgb_weight`] over 360–830 nm (zero outside). W_c is least-squares fitted by
/// Σ_j a_cj·exp(−½((ν − ν_j)/σ)²) with [`FIT_GAUSSIANS`] centres ν_j evenly spaced over
/// [1/830, 1/360] nm⁻¹ and σ = [`FIT_WIDTH`]·spacing (computed once). The masses are renormalised
/// per channel so that a perfect reflector integrates to exactly 1.
fn rgb_fit() -> &'static RgbFit {
    static FIT: OnceLock<RgbFit> = OnceLock::new();
    FIT.get_or_init(|| {
        let (nu0, nu1) = (1.0 / 830.0, 1.0 / 360.0);
        let n = FIT_GAUSSIANS;
        let spacing = (nu1 - nu0) / (n - 1) as f64;
        let sigma = FIT_WIDTH * spacing;
        let centres: Vec<f64> = (0..n).map(|j| nu0 + spacing * j as f64).collect();
        let mut ata = vec![vec![0.0f64; n]; n];
        let mut atb = vec![[0.0f64; 3]; n];
        let (s0, s1) = (nu0 - 4.0 * sigma, nu1 + 4.0 * sigma);
        let mut b = vec![0.0f64; n];
        for s in 0..=FIT_SAMPLES {
            let nu = s0 + (s1 - s0) * s as f64 / FIT_SAMPLES as f64;
            let target = if (nu0..=nu1).contains(&nu) {
                srgb_weight((1.0 / nu) as f32).map(|v| v / (nu * nu))
            } else {
                [0.0; 3]
            };
            for (bj, cj) in b.iter_mut().zip(&centres) {
                *bj = (-0.5 * ((nu - cj) / sigma).powi(2)).exp();
            }
            for i in 0..n {
                for j in 0..n {
                    ata[i][j] += b[i] * b[j];
                }
                for c in 0..3 {
                    atb[i][c] += b[i] * target[c];
                }
            }
        }
        let amps = solve(ata, atb);
        let mass = sigma * (2.0 * PI).sqrt();
        let mut lobes: Vec<NuGaussian> = amps
            .iter()
            .map(|a| NuGaussian {
                rgb: a.map(|a| a * mass),
            })
            .collect();
        let white = [0, 1, 2].map(|c| lobes.iter().map(|g| g.rgb[c]).sum::<f64>());
        for g in &mut lobes {
            g.rgb = [0, 1, 2].map(|c| g.rgb[c] / white[c]);
        }
        let mut weights: Vec<[f64; 3]> = (0..cie::CIE_SAMPLES)
            .map(|i| srgb_weight(cie::LAMBDA_MIN + i as f32))
            .collect();
        let total = [0, 1, 2].map(|c| weights.iter().map(|w| w[c]).sum::<f64>());
        for w in &mut weights {
            *w = [0, 1, 2].map(|c| w[c] / total[c]);
        }
        RgbFit {
            lobes,
            nu0,
            spacing,
            var: sigma * sigma,
            weights,
        }
    })
}

/// Number of Gaussians in the wavenumber fit of the channel sensitivities. Worst error against
/// [`integrate_rgb_cie`] in the test `rgb_form_vs_spectral`: 16 → 2.4e-3, 20 → 7.4e-4,
/// 24 → 2.2e-4, 28 → 1.3e-4, 32 → 6.7e-5 (the cost per series term grows linearly).
const FIT_GAUSSIANS: usize = 20;
/// Width of each fitted Gaussian in units of the centre spacing.
const FIT_WIDTH: f64 = 1.0;
/// Number of sample intervals in ν for the least-squares fit.
const FIT_SAMPLES: usize = 2000;
/// Solves A·x = b (three right-hand sides) by Gaussian elimination with partial pivoting.
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<[f64; 3]>) -> Vec<[f64; 3]> {
    let n = a.len();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        a.swap(col, piv);
        b.swap(col, piv);
        let (pivot_row, pivot_b) = (a[col].clone(), b[col]);
        for (row, rhs) in a.iter_mut().zip(b.iter_mut()).skip(col + 1) {
            let f = row[col] / pivot_row[col];
            for (x, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                *x -= f * p;
            }
            for (x, p) in rhs.iter_mut().zip(&pivot_b) {
                *x -= f * p;
            }
        }
    }
    let mut x = vec![[0.0f64; 3]; n];
    for row in (0..n).rev() {
        for c in 0..3 {
            let mut v = b[row][c];
            for k in row + 1..n {
                v -= a[row][k] * x[k][c];
            }
            x[row][c] = v / a[row][row];
        }
    }
    x
}

/// White-balanced brute-force RGB with the same observer (CIE 1931 2° × D65, 1 nm) as
/// [`integrate_rgb_cie`]; `r(c, λ)` is the reflectance for channel c. Used where the Fourier form
/// does not apply (total internal reflection inside the film). `same[c]` names an earlier channel
/// whose reflectance is identical, to skip re-evaluating it.
fn builtin_rgb_brute(r: impl Fn(usize, f64) -> f64, same: [usize; 3]) -> [f64; 3] {
    let fit = rgb_fit();
    let mut acc = [0.0; 3];
    for (i, w) in fit.weights.iter().enumerate() {
        let lambda = (cie::LAMBDA_MIN + i as f32) as f64;
        let mut rc = [0.0; 3];
        for c in 0..3 {
            rc[c] = if same[c] < c { rc[same[c]] } else { r(c, lambda) };
            acc[c] += rc[c] * w[c];
        }
    }
    acc
}

/// Linear sRGB reflectance of a thin film, spectrally integrated in closed form
/// (Belcour & Barla 2017).
///
/// Per polarisation the Airy reflectance is rewritten exactly as a Fourier series in the phase
/// Φ(λ) = 2π·h/λ + φ, with optical path difference h = 2·n2·d·cos θ2 and φ = arg(−r12) + arg(r23):
/// R = 1 − K·(1 + 2 Σ_{m≥1} ρᵐ cos(mΦ)),  K = T12·T23 / (1 − ρ²),  ρ = |r12|·|r23|,
/// T_ab = 1 − |r_ab|². Each cos(mΦ) is integrated against (CMF × illuminant) written as a sum of
/// Gaussians in wavenumber ν = 1/λ, ∫ G(ν) cos(2π m h ν + mφ) dν =
/// mass·cos(2π m h μ + mφ)·exp(−2π² σ² m² h²), so the sum is cheap and stops once ρᵐ or the
/// Gaussian envelope is negligible.
///
/// Approximations: the observer is the CIE 1931 2° observer under D65 ([`crate::spectrum::cie`]),
/// each linear sRGB channel's weight least-squares fitted by 20 Gaussians in ν (first use only,
/// lazily); the result is white-balanced per channel as in [`integrate_rgb_cie`], so that a
/// perfect reflector gives (1, 1, 1), and agrees with it to within ~7.4e-4 (worst case in the
/// tests, films up to 800 nm); all indices are constant over the spectrum, and channel c uses the
/// base index `base_eta[c]` + i·`base_k[c]` over the whole spectrum (the base's Fresnel phase per
/// RGB channel). Under total internal reflection in the film (n1 sin θ1 ≥ n2) the series does not
/// apply and the 1 nm sum of [`integrate_rgb_cie`] is used instead (slower: ~470 Airy evaluations
/// per distinct base, tens of µs). The output is clamped to [0, 1] (saturated interference colours
/// can fall outside the sRGB gamut). At d = 0 the bare base's Fresnel reflectance per channel.
pub fn airy_reflectance_rgb(
    cos_i: f32,
    n_outside: f32,
    film_ior: f32,
    thickness_nm: f32,
    base_eta: [f32; 3],
    base_k: [f32; 3],
) -> [f32; 3] {
    let (cos_i, n1, n2, d) = (cos_i as f64, n_outside as f64, film_ior as f64, thickness_nm as f64);
    let stacks: [Stack; 3] =
        [0, 1, 2].map(|c| Stack::new(cos_i, n1, n2, Cx::new(base_eta[c] as f64, base_k[c] as f64)));
    let unpol = |st: &Stack, lambda: f64| 0.5 * (st.airy(0, lambda, d).norm_sqr() + st.airy(1, lambda, d).norm_sqr());
    if d <= 0.0 {
        return stacks.map(|st| to_f32_unit(unpol(&st, 550.0)));
    }
    let sin2 = 1.0 - cos_i.clamp(0.0, 1.0).powi(2);
    if n1 * n1 * sin2 >= n2 * n2 {
        let same = [0, 1, 2].map(|c| {
            (0..c)
                .find(|&e| base_eta[e] == base_eta[c] && base_k[e] == base_k[c])
                .unwrap_or(c)
        });
        let rgb = builtin_rgb_brute(|c, lambda| unpol(&stacks[c], lambda), same);
        return rgb.map(to_f32_unit);
    }

    // Per channel and polarisation: K, ρ and φ of the series.
    let mut k_coef = [[0.0f64; 2]; 3];
    let mut rho = [[0.0f64; 2]; 3];
    let mut phi = [[0.0f64; 2]; 3];
    let mut dc = [0.0f64; 3];
    for c in 0..3 {
        for pol in 0..2 {
            let r12 = stacks[c].r(pol, 0, 1);
            let r23 = stacks[c].r(pol, 1, 2);
            let (a, b) = (r12.abs(), r23.abs());
            let p = a * b;
            let k = (1.0 - a * a) * (1.0 - b * b) / (1.0 - p * p);
            k_coef[c][pol] = k;
            rho[c][pol] = p;
            phi[c][pol] = (-r12).arg() + r23.arg();
            dc[c] += 0.5 * (1.0 - k);
        }
    }
    let h = 2.0 * d * stacks[0].q[1].re;

    let fit = rgb_fit();
    let mut out = dc;
    let zstep = [0, 1, 2].map(|c| [0, 1].map(|pol| Cx::new(phi[c][pol].cos(), phi[c][pol].sin()).scale(rho[c][pol])));
    let mut zpow = [[Cx::ONE; 2]; 3];
    for m in 1..=64 {
        let mf = m as f64;
        // Fourier transform of each channel's weight at frequency m·h: A − i·B.
        let mut fa = [0.0f64; 3];
        let mut fb = [0.0f64; 3];
        // All lobes share one variance (one envelope) and their means are evenly spaced, so the
        // phases e^{2πi·mh·ν_j} follow by rotation from the first.
        let mh = mf * h;
        let env_max = (-2.0 * PI * PI * fit.var * mh * mh).exp();
        let (s0, c0) = (2.0 * PI * mh * fit.nu0).sin_cos();
        let (ss, cs) = (2.0 * PI * mh * fit.spacing).sin_cos();
        let (mut co, mut s) = (c0, s0);
        for g in &fit.lobes {
            for c in 0..3 {
                fa[c] += g.rgb[c] * co;
                fb[c] += g.rgb[c] * s;
            }
            (co, s) = (co * cs - s * ss, s * cs + co * ss);
        }
        for c in 0..3 {
            fa[c] *= env_max;
            fb[c] *= env_max;
        }
        let mut term_max = 0.0f64;
        for c in 0..3 {
            for pol in 0..2 {
                // z = ρᵐ·e^{imφ}, by repeated multiplication.
                let z = zpow[c][pol] * zstep[c][pol];
                zpow[c][pol] = z;
                let k = k_coef[c][pol];
                term_max = term_max.max(k * rho[c][pol].powi(m));
                // ∫ W_c cos(2π m h ν + mφ) dν = A cos(mφ) − B sin(mφ); ½ for the polarisation mean.
                out[c] -= k * (fa[c] * z.re - fb[c] * z.im);
            }
        }
        if term_max < 1e-7 || env_max < 1e-9 {
            break;
        }
    }
    out.map(to_f32_unit)
}

// ---------------------------------------------------------------------------------------------
// Tests.
// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests;
