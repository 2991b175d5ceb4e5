//! Warps from the unit square to other domains, each with its pdf (Shirley & Chiu 1997;
//! pbrt-v4 §A.5). Every warp is tested against its pdf.

use crate::math::{Vec2, Vec3A, PI};

/// Concentric map of [0,1)² onto the unit disk (Shirley & Chiu 1997); pdf 1/π on the disk.
/// The angle is θ = φ or θ = π/2 − φ with |φ| ≤ π/4, so (cos θ, sin θ) is (cos φ, sin φ) or
/// (sin φ, cos φ), evaluated by `sin_cos_quarter`.
#[inline]
pub fn square_to_disk_concentric(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    if o.x.abs() > o.y.abs() {
        let (s, c) = sin_cos_quarter(PI / 4.0 * (o.y / o.x));
        o.x * Vec2::new(c, s)
    } else {
        let (s, c) = sin_cos_quarter(PI / 4.0 * (o.x / o.y));
        o.y * Vec2::new(s, c)
    }
}

/// (sin x, cos x) for |x| ≤ π/4 by their Taylor polynomials to x⁹ and x¹⁰, whose truncation
/// errors, below (π/4)¹¹/11! ≈ 2·10⁻⁹ and (π/4)¹²/12! ≈ 10⁻¹⁰, are far under f32 rounding
/// (Horner evaluation in x²): as accurate as the library's sincos, without its range reduction.
#[inline]
pub fn sin_cos_quarter(x: f32) -> (f32, f32) {
    let x2 = x * x;
    let s = x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0)))));
    let c =
        1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40_320.0 + x2 * (-1.0 / 3_628_800.0)))));
    (s, c)
}

/// Cosine-weighted direction on the +z hemisphere (Malley's method: a uniform disk point
/// lifted to the hemisphere); pdf cos θ / π.
#[inline]
pub fn square_to_cosine_hemisphere(u: Vec2) -> Vec3A {
    let d = square_to_disk_concentric(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3A::new(d.x, d.y, z)
}

/// Tent distribution on [−1, 1] with density 1 − |x|, by inverting its CDF.
pub fn square_to_tent(u: f32) -> f32 {
    if u < 0.5 {
        (2.0 * u).sqrt() - 1.0
    } else {
        1.0 - (2.0 - 2.0 * u).sqrt()
    }
}

/// Uniform barycentric coordinates (b0, b1) on a triangle (b2 = 1 − b0 − b1), by the square-
/// root parameterisation (Turk 1990); pdf 1/area.
pub fn square_to_triangle(u: Vec2) -> Vec2 {
    let s = u.x.sqrt();
    Vec2::new(1.0 - s, u.y * s)
}

/// Uniform direction on the unit sphere; pdf 1/(4π).
pub fn square_to_uniform_sphere(u: Vec2) -> Vec3A {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3A::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform direction in the cone of half-angle θmax around +z, given cos θmax;
/// pdf 1/(2π(1 − cos θmax)) per steradian.
pub fn square_to_cone(u: Vec2, cos_max: f32) -> Vec3A {
    let cos_t = 1.0 - u.x * (1.0 - cos_max);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3A::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
}

/// The pdf of `square_to_cone`, per steradian.
pub fn square_to_cone_pdf(cos_max: f32) -> f32 {
    1.0 / (2.0 * PI * (1.0 - cos_max))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// χ²-style check: histogram the warp's output over `bins` cells of its domain and compare
    /// each cell's count with n·∫pdf; with ≥ 500 expected per cell the relative standard
    /// deviation is ≤ 4.5 %, so 6σ bounds are safe with a fixed seed.
    fn check_cells(counts: &[f64], expected: &[f64]) {
        for (c, e) in counts.iter().zip(expected) {
            assert!(*e > 400.0);
            let sigma = e.sqrt();
            assert!((c - e).abs() < 6.0 * sigma, "count {c} vs expected {e}");
        }
    }

    #[test]
    fn quarter_sin_cos_matches_the_library() {
        for i in 0..=10_000 {
            let x = (i as f32 / 10_000.0 * 2.0 - 1.0) * PI / 4.0;
            let (s, c) = sin_cos_quarter(x);
            assert!((s - x.sin()).abs() <= 1.2e-7, "sin {x}: {s} vs {}", x.sin());
            assert!((c - x.cos()).abs() <= 1.2e-7, "cos {x}: {c} vs {}", x.cos());
        }
        // The disk map still lands on the unit disk, exactly at the boundary for u on an edge.
        let p = square_to_disk_concentric(Vec2::new(1.0, 0.5));
        assert!((p.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn disk_is_uniform() {
        // 8 rings of equal area × 8 sectors: each cell has probability 1/64.
        let mut rng = Rng::new(1, 1);
        let n = 64_000;
        let mut counts = vec![0.0; 64];
        for _ in 0..n {
            let p = square_to_disk_concentric(rng.uniform2());
            let r2 = p.length_squared();
            assert!(r2 <= 1.0 + 1e-6);
            let ring = ((r2 * 8.0) as usize).min(7);
            let sector = (((p.y.atan2(p.x) + PI) / (2.0 * PI) * 8.0) as usize).min(7);
            counts[ring * 8 + sector] += 1.0;
        }
        check_cells(&counts, &[n as f64 / 64.0; 64]);
    }

    #[test]
    fn cosine_hemisphere_matches_its_density() {
        // P(θ < t) = sin² t for the cosine density: bins of equal sin²θ have equal mass.
        let mut rng = Rng::new(6, 1);
        let n = 50_000;
        let mut counts = vec![0.0; 10];
        for _ in 0..n {
            let d = square_to_cosine_hemisphere(rng.uniform2());
            assert!(d.z >= 0.0 && (d.length() - 1.0).abs() < 1e-5);
            let s2 = 1.0 - d.z * d.z;
            counts[((s2 * 10.0) as usize).min(9)] += 1.0;
        }
        check_cells(&counts, &[n as f64 / 10.0; 10]);
    }

    #[test]
    fn tent_matches_its_density() {
        let mut rng = Rng::new(2, 1);
        let n = 100_000;
        let mut counts = vec![0.0; 10];
        for _ in 0..n {
            let x = square_to_tent(rng.uniform());
            assert!((-1.0..=1.0).contains(&x));
            counts[(((x + 1.0) * 5.0) as usize).min(9)] += 1.0;
        }
        // ∫ of (1 − |x|) over each bin of width 0.2.
        let cdf = |x: f64| {
            if x < 0.0 {
                0.5 * (1.0 + x) * (1.0 + x)
            } else {
                1.0 - 0.5 * (1.0 - x) * (1.0 - x)
            }
        };
        let expected: Vec<f64> = (0..10)
            .map(|i| n as f64 * (cdf(-1.0 + 0.2 * (i + 1) as f64) - cdf(-1.0 + 0.2 * i as f64)))
            .collect();
        check_cells(&counts, &expected);
    }

    #[test]
    fn triangle_is_uniform() {
        // Split the triangle (0,0),(1,0),(0,1) into 4 congruent sub-triangles by the midpoints.
        let mut rng = Rng::new(3, 1);
        let n = 40_000;
        let mut counts = vec![0.0; 4];
        for _ in 0..n {
            let b = square_to_triangle(rng.uniform2());
            assert!(b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0 + 1e-6);
            let cell = if b.x > 0.5 {
                0
            } else if b.y > 0.5 {
                1
            } else if b.x + b.y < 0.5 {
                2
            } else {
                3
            };
            counts[cell] += 1.0;
        }
        check_cells(&counts, &[n as f64 / 4.0; 4]);
    }

    #[test]
    fn sphere_and_cone_are_uniform_in_solid_angle() {
        let mut rng = Rng::new(4, 1);
        let n = 60_000;
        // Uniform in solid angle ⇔ z uniform (Archimedes): bins in z have equal mass.
        let mut counts = vec![0.0; 12];
        for _ in 0..n {
            let d = square_to_uniform_sphere(rng.uniform2());
            assert!((d.length() - 1.0).abs() < 1e-5);
            counts[(((d.z + 1.0) * 6.0) as usize).min(11)] += 1.0;
        }
        check_cells(&counts, &[n as f64 / 12.0; 12]);
        let cos_max = 0.8f32;
        let mut counts = vec![0.0; 8];
        for _ in 0..n {
            let d = square_to_cone(rng.uniform2(), cos_max);
            assert!(d.z >= cos_max - 1e-6);
            counts[(((d.z - cos_max) / (1.0 - cos_max) * 8.0) as usize).min(7)] += 1.0;
        }
        check_cells(&counts, &[n as f64 / 8.0; 8]);
        // The pdf integrates to one over the cone: pdf · solid angle = 1.
        let solid = 2.0 * PI * (1.0 - cos_max);
        assert!((square_to_cone_pdf(cos_max) * solid - 1.0).abs() < 1e-5);
    }
}
