//! RGB → spectrum upsampling after W. Jakob and J. Hanika, "A Low-Dimensional Function Space for Efficient
//! Spectral Upsampling", Computer Graphics Forum 38(2), 2019.
//!
//! A reflectance is represented by three coefficients c = (c0, c1, c2) as
//! S(λ) = sigmoid(c0·λ² + c1·λ + c2) with sigmoid(x) = ½ + x / (2·√(1 + x²)) and λ in nanometres.
//!
//! The coefficients for linear sRGB colours in [0, 1]³ are precomputed by [`generate`] on a grid and looked up with
//! trilinear interpolation by [`Rgb2Spec::lookup`]. The grid follows the paper and pbrt-v4: one sub-table per index
//! of the largest component; within it z = the largest component, sampled at `scale[k]` =
//! smoothstep(smoothstep(k / (RES − 1))), and x, y = the other two components (in the order (l+1) mod 3,
//! (l+2) mod 3) divided by the largest, on a uniform RES × RES grid.
//!
//! Fit: for each grid colour the coefficients are found by damped Gauss–Newton (Levenberg–Marquardt) with the
//! analytic Jacobian, minimising the squared residual in *linear sRGB* (not CIELAB as pbrt's `rgb2spec_opt`):
//! rgb(c) = M · Σᵢ S(λᵢ) D65(λᵢ) (x̄, ȳ, z̄)(λᵢ) / CIE_Y_INTEGRAL over λᵢ = 360, 361, …, 830 nm — the same 1 nm
//! quadrature as [`super::cie::spectrum_to_xyz`], with D65 of unit luminance, so a white reflector maps to
//! ≈ (1, 1, 1). Inside the fit the polynomial is in t = (λ − 360) / 470 for conditioning; the stored coefficients
//! are converted to λ in nm. Each (sub-table, y) slab is solved by marching outward from the grey edge x = 1
//! (i = RES − 1 down to 0) at brightness index k₀ = RES / 5, then along increasing brightness k₀ → RES − 1 and
//! decreasing k₀ → 0, each cell warm-started from its neighbour's solution.
//!
//! Table file (`srgb_to_spectrum.bin`): little-endian f32 values `[RES, scale[0..RES], coeffs]`, where the
//! coefficients of cell (l, k, j, i) (sub-table l, brightness k, y index j, x index i) start at
//! 3·(((l·RES + k)·RES + j)·RES + i). Regenerate it with `cargo test --release --lib -- --ignored write_table_file` (or `cargo run --release --example gen_rgb2spec -- 64 FILE`).

use super::cie;
use std::sync::OnceLock;

/// Grid resolution of the committed table `srgb_to_spectrum.bin`.
pub const TABLE_RES: usize = 64;

/// The committed sRGB table (see the module documentation for the layout).
pub static SRGB_TABLE_BYTES: &[u8] = include_bytes!("srgb_to_spectrum.bin");

/// The sigmoid ½ + x / (2√(1 + x²)) mapping ℝ onto (0, 1); ±∞ (and |x| > 1e18, where x² would overflow) give 1 or 0.
#[inline]
pub fn sigmoid(x: f32) -> f32 {
    if x.abs() > 1e18 {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 + x / (2.0 * (1.0 + x * x).sqrt())
}

/// Reflectance S(λ) = sigmoid(c0·λ² + c1·λ + c2) for λ in nm (Jakob & Hanika 2019, eq. 3 with their sigmoid).
#[inline]
pub fn eval(c: [f32; 3], lambda_nm: f32) -> f32 {
    sigmoid((c[0] * lambda_nm + c[1]) * lambda_nm + c[2])
}

/// Coefficients of the constant reflectance v (0 ≤ v ≤ 1): c = (0, 0, (v − ½) / √(v(1 − v))), so that
/// sigmoid(c2) = v exactly; v = 0 and 1 give c2 = ∓∞.
#[inline]
pub fn constant_coefficients(v: f32) -> [f32; 3] {
    [0.0, 0.0, (v - 0.5) / (v * (1.0 - v)).sqrt()]
}

/// Brightness sample positions of the grid: scale\[k\] = smoothstep(smoothstep(k / (res − 1))),
/// smoothstep(x) = x²(3 − 2x).
pub fn scale_array(res: usize) -> Vec<f32> {
    let smoothstep = |x: f64| x * x * (3.0 - 2.0 * x);
    (0..res)
        .map(|k| smoothstep(smoothstep(k as f64 / (res - 1) as f64)) as f32)
        .collect()
}

/// An RGB → sigmoid-coefficient table with trilinear lookup (Jakob & Hanika 2019, section 4.3).
pub struct Rgb2Spec {
    res: usize,
    scale: Vec<f32>,
    coeffs: Vec<f32>,
}

impl Rgb2Spec {
    /// Parses a table in the file layout (little-endian f32 `[RES, scale[RES], coeffs[9·RES³]]`).
    /// Panics if the byte length does not match.
    pub fn from_bytes(bytes: &[u8]) -> Rgb2Spec {
        assert!(
            bytes.len().is_multiple_of(4),
            "rgb2spec table: length not a multiple of 4"
        );
        let data: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        Rgb2Spec::from_f32s(data)
    }

    /// Builds a table from the f32 values of the file layout, as returned by [`generate`].
    /// Panics if the length does not match.
    pub fn from_f32s(mut data: Vec<f32>) -> Rgb2Spec {
        assert!(!data.is_empty(), "rgb2spec table: empty");
        let res = data[0] as usize;
        assert!(
            res >= 2 && data.len() == 1 + res + 9 * res * res * res,
            "rgb2spec table: bad length"
        );
        let scale = data[1..1 + res].to_vec();
        data.drain(..1 + res);
        Rgb2Spec {
            res,
            scale,
            coeffs: data,
        }
    }

    /// Grid resolution RES of the table.
    pub fn res(&self) -> usize {
        self.res
    }

    /// The stored coefficients of cell (sub-table l, brightness k, y index j, x index i).
    #[inline]
    pub fn cell(&self, l: usize, k: usize, j: usize, i: usize) -> [f32; 3] {
        let o = 3 * (((l * self.res + k) * self.res + j) * self.res + i);
        [self.coeffs[o], self.coeffs[o + 1], self.coeffs[o + 2]]
    }

    /// Sigmoid-polynomial coefficients (λ in nm) of a reflectance whose linear sRGB under D65 is ≈ `rgb`:
    /// trilinear interpolation of the grid; rgb is clamped to [0, 1]; r = g = b gives the exact constant spectrum.
    pub fn lookup(&self, rgb: [f32; 3]) -> [f32; 3] {
        let rgb = rgb.map(|v| if v > 0.0 { v.min(1.0) } else { 0.0 });
        if rgb[0] == rgb[1] && rgb[1] == rgb[2] {
            return constant_coefficients(rgb[0]);
        }
        let l = if rgb[0] > rgb[1] {
            if rgb[0] > rgb[2] {
                0
            } else {
                2
            }
        } else if rgb[1] > rgb[2] {
            1
        } else {
            2
        };
        let res = self.res;
        let z = rgb[l];
        let rm = (res - 1) as f32;
        let x = rgb[(l + 1) % 3] / z * rm;
        let y = rgb[(l + 2) % 3] / z * rm;
        let xi = (x as usize).min(res - 2);
        let yi = (y as usize).min(res - 2);
        // Largest k with scale[k] <= z, kept in [0, res − 2].
        let zi = (self.scale.partition_point(|&s| s <= z).max(1) - 1).min(res - 2);
        let dx = x - xi as f32;
        let dy = y - yi as f32;
        let dz = (z - self.scale[zi]) / (self.scale[zi + 1] - self.scale[zi]);
        let mut out = [0.0f32; 3];
        for (bz, wz) in [(0, 1.0 - dz), (1, dz)] {
            for (by, wy) in [(0, 1.0 - dy), (1, dy)] {
                for (bx, wx) in [(0, 1.0 - dx), (1, dx)] {
                    let w = wx * wy * wz;
                    let c = self.cell(l, zi + bz, yi + by, xi + bx);
                    for n in 0..3 {
                        out[n] += w * c[n];
                    }
                }
            }
        }
        out
    }
}

/// The committed sRGB table, parsed on first use.
pub fn srgb() -> &'static Rgb2Spec {
    static TABLE: OnceLock<Rgb2Spec> = OnceLock::new();
    TABLE.get_or_init(|| Rgb2Spec::from_bytes(SRGB_TABLE_BYTES))
}

/// The fitting problem: 1 nm samples t_i = (λᵢ − 360)/470 and weights wᵢ = M_XYZ→sRGB · cmf(λᵢ) · D65(λᵢ) / ∫ȳ, so that
/// rgb(c) = Σ sigmoid(A tᵢ² + B tᵢ + C) wᵢ.
pub struct Fitter {
    t: Vec<f64>,
    w: Vec<[f64; 3]>,
}

const FIT_TOL: f64 = 1e-12;
const FIT_MAX_ITER: usize = 100;

impl Default for Fitter {
    fn default() -> Self {
        Self::new()
    }
}

impl Fitter {
    /// Precomputes the quadrature (D65-weighted CMFs in linear sRGB, 1 nm, 360–830 nm).
    pub fn new() -> Fitter {
        let n = cie::CIE_SAMPLES;
        let span = (cie::LAMBDA_MAX - cie::LAMBDA_MIN) as f64;
        let norm = cie::CIE_Y_INTEGRAL as f64;
        let mut t = Vec::with_capacity(n);
        let mut w = Vec::with_capacity(n);
        for i in 0..n {
            let lambda = cie::LAMBDA_MIN + i as f32;
            let xyz = cie::cie_xyz_sample(i);
            let e = cie::d65(lambda) as f64 / norm;
            let m = &cie::XYZ_TO_SRGB;
            let row = |r: &[f64; 3]| e * (r[0] * xyz[0] as f64 + r[1] * xyz[1] as f64 + r[2] * xyz[2] as f64);
            t.push(i as f64 / span);
            w.push([row(&m[0]), row(&m[1]), row(&m[2])]);
        }
        Fitter { t, w }
    }

    /// rgb(a) and its Jacobian J\[channel\]\[coefficient\] for normalised coefficients a (polynomial in t).
    fn eval(&self, a: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut rgb = [0.0; 3];
        let mut jac = [[0.0; 3]; 3];
        for (&t, w) in self.t.iter().zip(&self.w) {
            let x = (a[0] * t + a[1]) * t + a[2];
            let q = 1.0 + x * x;
            let s = 0.5 + x / (2.0 * q.sqrt());
            let ds = 0.5 / (q * q.sqrt());
            let basis = [t * t, t, 1.0];
            for ch in 0..3 {
                rgb[ch] += s * w[ch];
                let dw = ds * w[ch];
                for k in 0..3 {
                    jac[ch][k] += dw * basis[k];
                }
            }
        }
        (rgb, jac)
    }

    /// Levenberg–Marquardt fit of normalised coefficients reproducing `target` (linear sRGB), from `start`.
    /// Returns the coefficients and the final residual norm |rgb(a) − target|.
    pub fn fit_normalised(&self, target: [f64; 3], start: [f64; 3]) -> ([f64; 3], f64) {
        let residual = |rgb: [f64; 3]| [rgb[0] - target[0], rgb[1] - target[1], rgb[2] - target[2]];
        let norm2 = |r: [f64; 3]| r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        let mut a = start;
        let (rgb, mut jac) = self.eval(a);
        let mut r = residual(rgb);
        let mut cost = norm2(r);
        let mut mu = 1e-6;
        for _ in 0..FIT_MAX_ITER {
            if cost < FIT_TOL * FIT_TOL {
                break;
            }
            // Normal equations JᵀJ δ = −Jᵀr, damped on the diagonal.
            let mut jtj = [[0.0; 3]; 3];
            let mut g = [0.0; 3];
            for p in 0..3 {
                for q in 0..3 {
                    jtj[p][q] = (0..3).map(|c| jac[c][p] * jac[c][q]).sum();
                }
                g[p] = -(0..3).map(|c| jac[c][p] * r[c]).sum::<f64>();
            }
            let mut accepted = false;
            for _ in 0..30 {
                let mut m = jtj;
                for p in 0..3 {
                    m[p][p] += mu * jtj[p][p] + 1e-300;
                }
                let Some(d) = solve3(m, g) else {
                    mu *= 10.0;
                    continue;
                };
                let an = [a[0] + d[0], a[1] + d[1], a[2] + d[2]];
                let (rgbn, jacn) = self.eval(an);
                let rn = residual(rgbn);
                let cn = norm2(rn);
                if cn < cost {
                    a = an;
                    r = rn;
                    jac = jacn;
                    cost = cn;
                    mu = (mu * 0.1).max(1e-12);
                    accepted = true;
                    break;
                }
                mu *= 10.0;
            }
            if !accepted {
                break;
            }
        }
        (a, cost.sqrt())
    }
}

/// Solves the 3×3 system m·x = b by Cramer's rule; None if singular.
fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det3 = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det3(&m);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let mut x = [0.0; 3];
    for (col, xc) in x.iter_mut().enumerate() {
        let mut mc = m;
        for row in 0..3 {
            mc[row][col] = b[row];
        }
        *xc = det3(&mc) / d;
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Converts coefficients of the polynomial in t = (λ − 360)/470 to the polynomial in λ (nm):
/// with t = sλ + o, A t² + B t + C = A s² λ² + s(2Ao + B) λ + (Ao² + Bo + C).
pub fn normalised_to_nm(a: [f64; 3]) -> [f32; 3] {
    let s = 1.0 / (cie::LAMBDA_MAX - cie::LAMBDA_MIN) as f64;
    let o = -(cie::LAMBDA_MIN as f64) * s;
    [
        (a[0] * s * s) as f32,
        (s * (2.0 * a[0] * o + a[1])) as f32,
        (a[0] * o * o + a[1] * o + a[2]) as f32,
    ]
}

/// The inverse of [`normalised_to_nm`]: with λ = (t − o)/s, c₀λ² + c₁λ + c₂ = A t² + B t + C.
pub fn nm_to_normalised(c: [f32; 3]) -> [f64; 3] {
    let s = 1.0 / (cie::LAMBDA_MAX - cie::LAMBDA_MIN) as f64;
    let o = -(cie::LAMBDA_MIN as f64) * s;
    let (c0, c1, c2) = (c[0] as f64, c[1] as f64, c[2] as f64);
    [
        c0 / (s * s),
        -2.0 * c0 * o / (s * s) + c1 / s,
        c0 * o * o / (s * s) - c1 * o / s + c2,
    ]
}

/// Coefficients for one colour, fitted from the table's interpolated ones by the generator's
/// Levenberg–Marquardt iterations (for colours known at load time: the table's trilinear
/// interpolation costs up to 3.3e-3 near white, the fit about 1e-5). Keeps the table's answer
/// when the fit does not improve on it (colours outside what a sigmoid can reach).
pub fn refine(rgb: [f32; 3], start: [f32; 3]) -> [f32; 3] {
    static FITTER: OnceLock<Fitter> = OnceLock::new();
    if rgb.iter().any(|c| !c.is_finite()) || rgb[0] == rgb[1] && rgb[1] == rgb[2] {
        return start; // grey has an exact constant solution already
    }
    let err = |c: [f32; 3]| {
        let back = reflectance_to_srgb(c);
        (0..3).map(|n| (back[n] - rgb[n]).abs()).fold(0.0f32, f32::max)
    };
    let target = rgb.map(|c| c.clamp(0.0, 1.0) as f64);
    let fitter = FITTER.get_or_init(Fitter::new);
    let (a, _) = fitter.fit_normalised(target, nm_to_normalised(start));
    let fitted = normalised_to_nm(a);
    if fitted.iter().all(|c| c.is_finite()) && err(fitted) < err(start) {
        fitted
    } else {
        start
    }
}

/// The target linear sRGB of grid cell (sub-table l, brightness b = scale\[k\], x = i/(res−1), y = j/(res−1)):
/// rgb\[l\] = b, rgb\[(l+1) mod 3\] = x·b, rgb\[(l+2) mod 3\] = y·b.
pub fn cell_target(res: usize, scale: &[f32], l: usize, k: usize, j: usize, i: usize) -> [f64; 3] {
    let b = scale[k] as f64;
    let mut rgb = [0.0; 3];
    rgb[l] = b;
    rgb[(l + 1) % 3] = i as f64 / (res - 1) as f64 * b;
    rgb[(l + 2) % 3] = j as f64 / (res - 1) as f64 * b;
    rgb
}

/// Fits one (sub-table l, y index j) slab of res × res cells; returns the nm coefficients indexed [k·res + i].
/// This is the per-cell routine of [`generate`] (the warm-start path of the module documentation).
pub fn fit_slab(fitter: &Fitter, res: usize, scale: &[f32], l: usize, j: usize) -> Vec<[f32; 3]> {
    let mut out = vec![[0.0f32; 3]; res * res];
    let k0 = res / 5;
    let mut start_i = [0.0f64; 3];
    for i in (0..res).rev() {
        let (a0, _) = fitter.fit_normalised(cell_target(res, scale, l, k0, j, i), start_i);
        start_i = a0;
        out[k0 * res + i] = normalised_to_nm(a0);
        let mut a = a0;
        for k in k0 + 1..res {
            a = fitter.fit_normalised(cell_target(res, scale, l, k, j, i), a).0;
            out[k * res + i] = normalised_to_nm(a);
        }
        a = a0;
        for k in (0..k0).rev() {
            a = fitter.fit_normalised(cell_target(res, scale, l, k, j, i), a).0;
            out[k * res + i] = normalised_to_nm(a);
        }
    }
    out
}

/// Generates the table at resolution `res` in the file layout (`[res, scale, coeffs]` as f32), using two threads.
pub fn generate(res: usize) -> Vec<f32> {
    assert!(res >= 2);
    let scale = scale_array(res);
    let fitter = Fitter::new();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let slabs: Vec<(usize, Vec<[f32; 3]>)> = std::thread::scope(|sc| {
        let workers: Vec<_> = (0..2)
            .map(|_| {
                sc.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let n = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if n >= 3 * res {
                            break done;
                        }
                        done.push((n, fit_slab(&fitter, res, &scale, n / res, n % res)));
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("rgb2spec worker panicked"))
            .collect()
    });
    let mut data = vec![0.0f32; 1 + res + 9 * res * res * res];
    data[0] = res as f32;
    data[1..1 + res].copy_from_slice(&scale);
    let coeffs = &mut data[1 + res..];
    for (n, slab) in slabs {
        let (l, j) = (n / res, n % res);
        for k in 0..res {
            for i in 0..res {
                let o = 3 * (((l * res + k) * res + j) * res + i);
                coeffs[o..o + 3].copy_from_slice(&slab[k * res + i]);
            }
        }
    }
    data
}

/// Serialises f32 values as little-endian bytes (the table file format).
pub fn to_le_bytes(data: &[f32]) -> Vec<u8> {
    data.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Linear sRGB under D65 of the reflectance with coefficients `c`: xyz_to_linear_srgb(spectrum_to_xyz(S·D65)).
pub fn reflectance_to_srgb(c: [f32; 3]) -> [f32; 3] {
    cie::xyz_to_linear_srgb(cie::spectrum_to_xyz(|l| eval(c, l) * cie::d65(l)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64 → uniform f32 in [0, 1).
    fn rng(state: &mut u64) -> f32 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }

    fn max_err(rgb: [f32; 3]) -> f32 {
        let back = reflectance_to_srgb(srgb().lookup(rgb));
        (0..3).map(|n| (back[n] - rgb[n]).abs()).fold(0.0, f32::max)
    }

    #[test]
    fn eval_handles_infinities() {
        assert_eq!(eval([0.0, 0.0, f32::INFINITY], 500.0), 1.0);
        assert_eq!(eval([0.0, 0.0, f32::NEG_INFINITY], 500.0), 0.0);
        assert_eq!(sigmoid(1e30), 1.0);
        assert_eq!(sigmoid(-1e30), 0.0);
        assert_eq!(sigmoid(0.0), 0.5);
        assert_eq!(eval(constant_coefficients(1.0), 600.0), 1.0);
        assert_eq!(eval(constant_coefficients(0.0), 600.0), 0.0);
    }

    #[test]
    fn grey_is_flat() {
        let t = srgb();
        for v in [0.0, 0.01, 0.18, 0.5, 0.73, 0.99, 1.0] {
            let c = t.lookup([v, v, v]);
            assert_eq!((c[0], c[1]), (0.0, 0.0));
            for l in [360.0, 500.0, 830.0] {
                assert!((eval(c, l) - v).abs() < 1e-6, "{v} {}", eval(c, l));
            }
        }
    }

    /// Round trip rgb → lookup → S(λ) → XYZ under D65 → linear sRGB for random colours in [0.001, 0.999]³.
    /// Measured at RES 64 (10,000 colours, release): max 3.3e-3, 99th percentile 5.9e-4, median 1.8e-4; the
    /// worst cases are bright near-white and saturated colours near the cube's faces, where the coefficients
    /// vary fastest.
    #[test]
    fn round_trip_random() {
        let mut s = 1u64;
        let mut errs: Vec<f32> = (0..2000)
            .map(|_| max_err([0; 3].map(|_| 0.001 + 0.998 * rng(&mut s))))
            .collect();
        errs.sort_by(f32::total_cmp);
        let (median, p99, worst) = (errs[errs.len() / 2], errs[errs.len() * 99 / 100], errs[errs.len() - 1]);
        assert!(median < 3e-4 && p99 < 1e-3 && worst < 5e-3, "{median} {p99} {worst}");
    }

    /// Round trip on a grid reaching the cube's faces. Measured at RES 64: up to 8.4e-3 for bright near-white
    /// colours such as (0.99, 0.999, 0.9); below 2e-3 once every component is ≤ 0.9, saturated ones included.
    #[test]
    fn round_trip_grid_near_faces() {
        let vals = [0.001, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999];
        let (mut worst, mut worst_dim) = (0.0f32, 0.0f32);
        for &r in &vals {
            for &g in &vals {
                for &b in &vals {
                    let e = max_err([r, g, b]);
                    worst = worst.max(e);
                    if r <= 0.9 && g <= 0.9 && b <= 0.9 {
                        worst_dim = worst_dim.max(e);
                    }
                }
            }
        }
        assert!(worst < 1e-2 && worst_dim < 2e-3, "{worst} {worst_dim}");
    }

    #[test]
    fn table_matches_generator() {
        let t = srgb();
        let res = t.res();
        assert_eq!(res, TABLE_RES);
        let scale = scale_array(res);
        assert_eq!(scale, t.scale);
        let fitter = Fitter::new();
        for (l, j) in [(0, res / 3), (2, res - 1)] {
            let slab = fit_slab(&fitter, res, &scale, l, j);
            for k in (0..res).step_by(7) {
                for i in (0..res).step_by(5) {
                    let (a, b) = (slab[k * res + i], t.cell(l, k, j, i));
                    for n in 0..3 {
                        assert!(
                            (a[n] - b[n]).abs() <= 1e-5 * (1.0 + b[n].abs()),
                            "{l} {k} {j} {i}: {a:?} {b:?}"
                        );
                    }
                }
            }
        }
    }

    /// Regenerates `srgb_to_spectrum.bin` next to this source file (or at $RGB2SPEC_OUT).
    #[test]
    #[ignore]
    fn write_table_file() {
        let path = std::env::var("RGB2SPEC_OUT").unwrap_or_else(|_| {
            let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file!());
            src.with_file_name("srgb_to_spectrum.bin")
                .to_string_lossy()
                .into_owned()
        });
        let t0 = std::time::Instant::now();
        let data = generate(TABLE_RES);
        std::fs::write(&path, to_le_bytes(&data)).expect("write table");
        eprintln!("wrote {path} (RES {TABLE_RES}) in {:.1} s", t0.elapsed().as_secs_f64());
    }
}
