//! Metaballs (Blinn 1982; "soft objects", Wyvill, McPheeters & Wyvill 1986): a density summed
//! over blobs, each with the compactly supported falloff f(q) = (1 − q²)³ for q = ‖p − c‖/R < 1
//! and 0 beyond. The surface is where the density equals `threshold`; the field is
//! F = threshold − Σ sᵢ·f(qᵢ), negative inside.
//!
//! Bounds over a box come from the monotone falloff: q ranges over [dist(c, box)/R,
//! farthest corner/R]. The gradient of one blob has norm 6q(1 − q²)²·|s|/R, largest
//! (≈ 1.7173·|s|/R) at q = 1/√5.

use crate::math::{Aabb, Vec3A};

/// One blob.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// Centre.
    pub center: Vec3A,
    /// Radius of influence R (the falloff reaches 0 there).
    pub radius: f32,
    /// Strength s (negative strengths carve).
    pub strength: f32,
}

/// A blob cluster with its iso level.
#[derive(Clone, Debug, PartialEq)]
pub struct Metaballs {
    /// The blobs.
    pub balls: Vec<Ball>,
    /// Density of the surface (in (0, 1) for unit strengths).
    pub threshold: f32,
}

/// Where 6q(1 − q²)² peaks.
const Q_PEAK: f32 = 0.447_213_6;

fn falloff(q2: f32) -> f32 {
    if q2 < 1.0 {
        let a = 1.0 - q2;
        a * a * a
    } else {
        0.0
    }
}

fn slope(q: f32) -> f32 {
    if q < 1.0 {
        let a = 1.0 - q * q;
        6.0 * q * a * a
    } else {
        0.0
    }
}

impl Metaballs {
    /// F at a point.
    #[inline]
    pub fn value(&self, p: Vec3A) -> f32 {
        let mut sum = 0.0;
        for b in &self.balls {
            sum += b.strength * falloff((p - b.center).length_squared() / (b.radius * b.radius));
        }
        self.threshold - sum
    }

    /// F and its gradient Σ 6sᵢ(1 − qᵢ²)²(p − cᵢ)/Rᵢ².
    #[inline]
    pub fn value_grad(&self, p: Vec3A) -> (f32, Vec3A) {
        let (mut sum, mut g) = (0.0, Vec3A::ZERO);
        for b in &self.balls {
            let d = p - b.center;
            let inv_r2 = 1.0 / (b.radius * b.radius);
            let q2 = d.length_squared() * inv_r2;
            if q2 < 1.0 {
                let a = 1.0 - q2;
                sum += b.strength * a * a * a;
                g += d * (6.0 * b.strength * a * a * inv_r2);
            }
        }
        (self.threshold - sum, g)
    }

    fn q_range(b: &Ball, bx: &Aabb) -> (f32, f32) {
        let near = b.center.clamp(bx.min, bx.max);
        let far = Vec3A::select((b.center - bx.min).cmpgt(bx.max - b.center), bx.min, bx.max);
        (
            (near - b.center).length() / b.radius,
            (far - b.center).length() / b.radius,
        )
    }

    /// A guaranteed range (lo, hi) of F over a box.
    pub fn range(&self, bx: &Aabb) -> (f32, f32) {
        let (mut lo, mut hi) = (0.0f32, 0.0f32);
        for b in &self.balls {
            let (q0, q1) = Self::q_range(b, bx);
            if q0 >= 1.0 {
                continue;
            }
            let (fmax, fmin) = (falloff(q0 * q0), falloff(q1 * q1));
            let (a, c) = (b.strength * fmin, b.strength * fmax);
            lo += a.min(c);
            hi += a.max(c);
        }
        let pad = 1e-5 * (lo.abs() + hi.abs() + self.threshold.abs()) + 1e-7;
        (self.threshold - hi - pad, self.threshold - lo + pad)
    }

    /// A guaranteed upper bound of ‖∇F‖ over a box.
    pub fn gradient_bound(&self, bx: &Aabb) -> f32 {
        let mut l = 0.0;
        for b in &self.balls {
            let (q0, q1) = Self::q_range(b, bx);
            if q0 >= 1.0 {
                continue;
            }
            let peak = if q0 <= Q_PEAK && Q_PEAK <= q1 {
                slope(Q_PEAK)
            } else {
                slope(q0).max(slope(q1))
            };
            l += b.strength.abs() * peak / b.radius;
        }
        l * (1.0 + 1e-5)
    }

    /// The union of the blobs' supports (nothing is inside beyond them when threshold > 0).
    pub fn bounds(&self) -> Aabb {
        self.balls.iter().fold(Aabb::EMPTY, |a, b| {
            a.union(&Aabb::from_points(
                b.center - Vec3A::splat(b.radius),
                b.center + Vec3A::splat(b.radius),
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_hold_and_gradient_is_exact() {
        let m = Metaballs {
            balls: vec![
                Ball {
                    center: Vec3A::new(-0.3, 0.0, 0.0),
                    radius: 0.8,
                    strength: 1.0,
                },
                Ball {
                    center: Vec3A::new(0.4, 0.2, 0.0),
                    radius: 0.6,
                    strength: 1.0,
                },
                Ball {
                    center: Vec3A::new(0.0, -0.4, 0.3),
                    radius: 0.5,
                    strength: -0.5,
                },
            ],
            threshold: 0.3,
        };
        assert!((slope(Q_PEAK) - 1.717_264).abs() < 1e-4);
        let mut rng = crate::sampling::Rng::new(11, 0);
        let mut u = || rng.uniform();
        for _ in 0..200 {
            let lo = Vec3A::new(u(), u(), u()) * 2.0 - Vec3A::splat(1.0);
            let bx = Aabb::from_points(lo, lo + Vec3A::new(u(), u(), u()) * 0.5);
            let (flo, fhi) = m.range(&bx);
            let l = m.gradient_bound(&bx);
            for _ in 0..30 {
                let p = bx.min + bx.extent() * Vec3A::new(u(), u(), u());
                let (v, g) = m.value_grad(p);
                assert!((v - m.value(p)).abs() < 1e-6);
                assert!(flo <= v && v <= fhi, "{v} outside [{flo}, {fhi}]");
                assert!(g.length() <= l * 1.0001 + 1e-6, "|∇F| = {} > L = {l}", g.length());
                let h = 1e-3;
                let fdx = (m.value(p + Vec3A::X * h) - m.value(p - Vec3A::X * h)) / (2.0 * h);
                assert!((fdx - g.x).abs() < 2e-3, "{fdx} vs {}", g.x);
            }
        }
    }
}
