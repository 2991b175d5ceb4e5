//! Uniform sampling of the solid angle a rectangle subtends at a point (Ureña, Fajardo & King
//! 2013, "An Area-Preserving Parametrization for Spherical Rectangles", EGSR): the density is
//! 1/Ω over the spherical rectangle, so a light sample's estimate L·f·cos θ·Ω no longer varies
//! with the distance and the emitter's cosine across the light, as area sampling's does.

use crate::math::{Vec2, Vec3A, PI};

/// The rectangle `corner + s·ex + t·ey` (s, t ∈ [0, 1], ex ⟂ ey) as seen from a point `o`, in
/// the paper's frame: x = ex/|ex|, y = ey/|ey|, z = x × y turned so that the rectangle lies at
/// z = z0 < 0; it spans [x0, x1] × [y0, y1] there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphericalRectangle {
    o: Vec3A,
    x: Vec3A,
    y: Vec3A,
    z: Vec3A,
    x0: f32,
    x1: f32,
    y0: f32,
    y1: f32,
    z0: f32,
    b0: f32,
    b1: f32,
    k: f32,
    /// Solid angle Ω of the rectangle seen from `o` (steradians).
    pub solid_angle: f32,
}

impl SphericalRectangle {
    /// The rectangle seen from `o`; `None` when `o` lies in its plane (Ω = 0).
    ///
    /// The planes through `o` and the four edges have inward unit normals n0 … n3; the
    /// spherical rectangle's interior angles are γᵢ = acos(−nᵢ·nᵢ₊₁) and Ω = Σγᵢ − 2π. Each
    /// normal has one zero coordinate, so the dot products reduce to single products.
    #[inline]
    pub fn new(o: Vec3A, corner: Vec3A, ex: Vec3A, ey: Vec3A) -> Option<Self> {
        let (exl, eyl) = (ex.length(), ey.length());
        let (x, y) = (ex / exl, ey / eyl);
        let mut z = x.cross(y);
        let d = corner - o;
        let (x0, y0) = (d.dot(x), d.dot(y));
        let mut z0 = d.dot(z);
        if z0 > 0.0 {
            z0 = -z0;
            z = -z;
        }
        if z0.is_nan() || z0 >= 0.0 {
            return None;
        }
        let (x1, y1) = (x0 + exl, y0 + eyl);
        let z02 = z0 * z0;
        // 1/|·| of n0 = (0, z0, −y0), n1 = (−z0, 0, x1), n2 = (0, −z0, y1), n3 = (z0, 0, −x0).
        let l0 = (z02 + y0 * y0).sqrt().recip();
        let l1 = (z02 + x1 * x1).sqrt().recip();
        let l2 = (z02 + y1 * y1).sqrt().recip();
        let l3 = (z02 + x0 * x0).sqrt().recip();
        let acos = |c: f32| c.clamp(-1.0, 1.0).acos();
        let g0 = acos(y0 * x1 * l0 * l1);
        let g1 = acos(-x1 * y1 * l1 * l2);
        let g2 = acos(x0 * y1 * l2 * l3);
        let g3 = acos(-x0 * y0 * l3 * l0);
        let k = 2.0 * PI - g2 - g3;
        Some(Self {
            o,
            x,
            y,
            z,
            x0,
            x1,
            y0,
            y1,
            z0,
            b0: -y0 * l0,
            b1: y1 * l2,
            k,
            solid_angle: g0 + g1 - k,
        })
    }

    /// The point of the rectangle for `u` ∈ [0,1)², distributed uniformly in solid angle as
    /// seen from `o` (density 1/Ω): u.x fixes the spherical area swept from the edge x = x0,
    /// hence the abscissa xu (the paper's eqs. 5–8), u.y then the height uniformly in the
    /// projected cosine h along that line (eqs. 9–10).
    #[inline]
    pub fn sample(&self, u: Vec2) -> Vec3A {
        let au = u.x * self.solid_angle + self.k;
        let (sin_au, cos_au) = au.sin_cos();
        let fu = (cos_au * self.b0 - self.b1) / sin_au;
        let cu = (1.0 / (fu * fu + self.b0 * self.b0).sqrt())
            .copysign(fu)
            .clamp(-1.0, 1.0);
        let xu = (-(cu * self.z0) / (1.0 - cu * cu).max(0.0).sqrt()).clamp(self.x0, self.x1);
        let d2 = xu * xu + self.z0 * self.z0;
        let d = d2.sqrt();
        let h0 = self.y0 / (d2 + self.y0 * self.y0).sqrt();
        let h1 = self.y1 / (d2 + self.y1 * self.y1).sqrt();
        let hv = h0 + u.y * (h1 - h0);
        let hv2 = hv * hv;
        let yv = if hv2 < 1.0 - 1e-6 {
            (hv * d / (1.0 - hv2).sqrt()).clamp(self.y0, self.y1)
        } else {
            self.y1
        };
        self.o + xu * self.x + yv * self.y + self.z0 * self.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ω by a midpoint rule over the rectangle: ∫ |cos θ| / r² dA.
    fn solid_angle_by_quadrature(o: Vec3A, corner: Vec3A, ex: Vec3A, ey: Vec3A, n: usize) -> f64 {
        let normal = ex.cross(ey).normalize();
        let da = (ex.cross(ey).length() as f64) / (n * n) as f64;
        let mut sum = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let p = corner + ex * ((i as f32 + 0.5) / n as f32) + ey * ((j as f32 + 0.5) / n as f32);
                let d = p - o;
                let r2 = d.length_squared() as f64;
                sum += (normal.dot(d).abs() as f64 / r2.sqrt()) / r2 * da;
            }
        }
        sum
    }

    fn cases() -> Vec<(Vec3A, Vec3A, Vec3A, Vec3A)> {
        vec![
            // Above the centre, off to the side, close and grazing, from behind, tilted.
            (
                Vec3A::ZERO,
                Vec3A::new(-0.5, -0.4, 1.0),
                Vec3A::new(1.0, 0.0, 0.0),
                Vec3A::new(0.0, 0.8, 0.0),
            ),
            (
                Vec3A::new(2.0, 1.5, 0.0),
                Vec3A::new(-0.5, -0.4, 1.0),
                Vec3A::X,
                Vec3A::new(0.0, 0.8, 0.0),
            ),
            (
                Vec3A::new(0.1, 0.2, 0.95),
                Vec3A::new(-0.5, -0.4, 1.0),
                Vec3A::X,
                Vec3A::new(0.0, 0.8, 0.0),
            ),
            (
                Vec3A::new(0.2, 0.1, 2.0),
                Vec3A::new(-0.5, -0.4, 1.0),
                Vec3A::X,
                Vec3A::new(0.0, 0.8, 0.0),
            ),
            (
                Vec3A::new(0.3, -0.2, 0.1),
                Vec3A::new(-0.3, 0.9, -0.2),
                Vec3A::new(0.6, 0.0, 0.8) * 0.5,
                Vec3A::new(0.0, 0.3, 0.0),
            ),
        ]
    }

    #[test]
    fn solid_angle_matches_quadrature() {
        for (o, c, ex, ey) in cases() {
            let sr = SphericalRectangle::new(o, c, ex, ey).unwrap();
            let q = solid_angle_by_quadrature(o, c, ex, ey, 400);
            let rel = (sr.solid_angle as f64 - q).abs() / q;
            assert!(rel < 1e-4, "Ω {} vs quadrature {q} (o = {o:?})", sr.solid_angle);
        }
        // In the rectangle's plane it subtends nothing.
        assert!(SphericalRectangle::new(
            Vec3A::new(3.0, 0.0, 1.0),
            Vec3A::new(-0.5, -0.4, 1.0),
            Vec3A::X,
            Vec3A::Y
        )
        .is_none());
    }

    /// χ² test of the samples' distribution over an 8 × 8 grid of cells on the rectangle
    /// against each cell's share of the solid angle Ω_cell / Ω (cells by quadrature): the
    /// density is uniform in solid angle, 1/Ω, exactly what the light's pdf reports.
    #[test]
    fn samples_are_uniform_in_solid_angle() {
        let mut rng = crate::sampling::Rng::new(5, 9);
        let cells = 8usize;
        for (o, c, ex, ey) in cases() {
            let sr = SphericalRectangle::new(o, c, ex, ey).unwrap();
            let n = 200_000;
            let mut counts = vec![0f64; cells * cells];
            let (exl2, eyl2) = (ex.length_squared(), ey.length_squared());
            for _ in 0..n {
                let p = sr.sample(rng.uniform2());
                let rel = p - c;
                let (s, t) = (rel.dot(ex) / exl2, rel.dot(ey) / eyl2);
                assert!(
                    (-1e-4..=1.0001).contains(&s) && (-1e-4..=1.0001).contains(&t),
                    "{s} {t}"
                );
                // On the rectangle's plane.
                assert!(rel.dot(ex.cross(ey).normalize()).abs() < 1e-4);
                let (i, j) = (
                    ((s * cells as f32) as usize).min(cells - 1),
                    ((t * cells as f32) as usize).min(cells - 1),
                );
                counts[i * cells + j] += 1.0;
            }
            let mut chi2 = 0.0;
            for i in 0..cells {
                for j in 0..cells {
                    let cc = c + ex * (i as f32 / cells as f32) + ey * (j as f32 / cells as f32);
                    let omega = solid_angle_by_quadrature(o, cc, ex / cells as f32, ey / cells as f32, 40);
                    let expected = n as f64 * omega / sr.solid_angle as f64;
                    chi2 += (counts[i * cells + j] - expected).powi(2) / expected;
                }
            }
            // 63 degrees of freedom: the 1e-4 significance level is about χ² = 118.
            assert!(chi2 < 118.0, "χ² = {chi2} for o = {o:?}");
        }
    }
}
