//! Second-order interval arithmetic: a range of F, of its gradient and of its Hessian over a
//! box, by forward-mode differentiation to second order (Griewank & Walther, ch. 13). The
//! curvature range [k_lo, k_hi] ∋ uᵀ∇²F u (Gershgorin's discs, within ± the norm bound) gives the
//! marcher a parabola bounding F along a ray, F(t + s) ≥ F(t) + F′(t)·s + ½·k_lo‖d‖²·s² where
//! F > 0, whose first root is a safe step that is exact for quadrics and far longer than |F|/L
//! where F is smooth (the rays leaving a surface, above all); see `marcher::curvature_step`.

// The Hessian loops index the packed triangle by (i, j), as the formulas read.
#![allow(clippy::needless_range_loop)]

use super::real::{Interval, Real};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Index of the Hessian entry (i, j), i ≤ j, in the packed upper triangle.
const IJ: [[usize; 3]; 3] = [[0, 1, 2], [1, 3, 4], [2, 4, 5]];

/// Ranges of F, ∇F and the upper triangle of ∇²F over a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalHessian {
    /// Value.
    pub v: Interval,
    /// Gradient.
    pub g: [Interval; 3],
    /// Hessian (xx, xy, xz, yy, yz, zz).
    pub h: [Interval; 6],
}

const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };

impl IntervalHessian {
    /// Variable `axis` ranging over [lo, hi].
    pub fn var(lo: f64, hi: f64, axis: usize) -> Self {
        let mut g = [ZERO; 3];
        g[axis] = Interval::cst(1.0);
        Self {
            v: Interval::new(lo, hi),
            g,
            h: [ZERO; 6],
        }
    }

    /// An upper bound of the spectral norm of ∇²F over the box: the smaller of its Frobenius
    /// norm and its largest absolute row sum (a symmetric matrix's spectral radius is below every
    /// induced norm); infinite when unbounded.
    pub fn hessian_bound(&self) -> f64 {
        let m = |i: usize, j: usize| self.h[IJ[i][j]].mag();
        let frob: f64 = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .map(|(i, j)| m(i, j) * m(i, j))
            .sum();
        let rows = (0..3).map(|i| (0..3).map(|j| m(i, j)).sum::<f64>()).fold(0.0, f64::max);
        let b = frob.sqrt().min(rows);
        if b.is_nan() {
            f64::INFINITY
        } else {
            b * (1.0 + 1e-12)
        }
    }

    /// A guaranteed range [k_lo, k_hi] of the curvature uᵀ∇²F u along every unit direction u,
    /// for every point of the box: Gershgorin's discs of the interval Hessian,
    /// λ ≥ min_i (lo H_ii − Σ_{j≠i} |H_ij|) and λ ≤ max_i (hi H_ii + Σ_{j≠i} |H_ij|), clipped to
    /// ± [`hessian_bound`](Self::hessian_bound). k_lo ≥ 0 proves F convex over the box, which
    /// lets the marcher bound F along a ray from below by a convex parabola (exact for quadrics);
    /// (−∞, ∞) when unbounded.
    pub fn curvature(&self) -> (f64, f64) {
        let m = self.hessian_bound();
        let off = |i: usize| (0..3).filter(|&j| j != i).map(|j| self.h[IJ[i][j]].mag()).sum::<f64>();
        let lo = (0..3)
            .map(|i| self.h[IJ[i][i]].lo - off(i))
            .fold(f64::INFINITY, f64::min);
        let hi = (0..3)
            .map(|i| self.h[IJ[i][i]].hi + off(i))
            .fold(f64::NEG_INFINITY, f64::max);
        if lo.is_nan() || hi.is_nan() || !m.is_finite() {
            return (f64::NEG_INFINITY, f64::INFINITY);
        }
        // Widened by a relative 1e-12, as the norm bound is, for the rounding of the sums.
        let widen = 1e-12 * (lo.abs().max(hi.abs()));
        ((lo - widen).max(-m), (hi + widen).min(m))
    }

    /// f(self) for a scalar function with f(v), f′(v), f″(v) given as ranges:
    /// ∇f = f′·∇a, ∇²f = f″·∇a∇aᵀ + f′·∇²a.
    fn chain(self, f: Interval, d1: Interval, d2: Interval) -> Self {
        let g = self.g.map(|g| g * d1);
        let mut h = [ZERO; 6];
        for i in 0..3 {
            for j in i..3 {
                h[IJ[i][j]] = d2 * self.g[i] * self.g[j] + d1 * self.h[IJ[i][j]];
            }
        }
        Self { v: f, g, h }
    }

    /// The whole real line for every second derivative (a kink: |x|, min, max).
    fn kinked(mut self) -> Self {
        self.h = [Interval::ENTIRE; 6];
        self
    }
}

impl Add for IntervalHessian {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            g: [0, 1, 2].map(|i| self.g[i] + o.g[i]),
            h: [0, 1, 2, 3, 4, 5].map(|k| self.h[k] + o.h[k]),
        }
    }
}
impl Sub for IntervalHessian {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + -o
    }
}
impl Neg for IntervalHessian {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            g: self.g.map(|g| -g),
            h: self.h.map(|h| -h),
        }
    }
}
impl Mul for IntervalHessian {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let mut h = [ZERO; 6];
        for i in 0..3 {
            for j in i..3 {
                let k = IJ[i][j];
                h[k] = self.h[k] * o.v + self.g[i] * o.g[j] + self.g[j] * o.g[i] + self.v * o.h[k];
            }
        }
        Self {
            v: self.v * o.v,
            g: [0, 1, 2].map(|i| self.g[i] * o.v + o.g[i] * self.v),
            h,
        }
    }
}
impl Div for IntervalHessian {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        // a / b = a · (1/b), with (1/x)′ = −1/x², (1/x)″ = 2/x³.
        let inv = Interval::cst(1.0) / o.v;
        let r = o.chain(inv, -(inv * inv), Interval::cst(2.0) * inv * inv * inv);
        self * r
    }
}

impl Real for IntervalHessian {
    fn cst(c: f64) -> Self {
        Self {
            v: Interval::cst(c),
            g: [ZERO; 3],
            h: [ZERO; 6],
        }
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        let d1 = Interval::cst(0.5) / s;
        let d2 = Interval::cst(-0.25) / (s * s * s);
        self.chain(s, d1, d2)
    }
    fn abs(self) -> Self {
        if self.v.lo >= 0.0 {
            self
        } else if self.v.hi <= 0.0 {
            -self
        } else {
            self.chain(self.v.abs(), Interval::new(-1.0, 1.0), ZERO).kinked()
        }
    }
    fn min(self, o: Self) -> Self {
        if self.v.hi <= o.v.lo {
            self
        } else if o.v.hi <= self.v.lo {
            o
        } else {
            Self {
                v: self.v.min(o.v),
                g: [0, 1, 2].map(|i| self.g[i].hull(&o.g[i])),
                h: [ZERO; 6],
            }
            .kinked()
        }
    }
    fn max(self, o: Self) -> Self {
        if self.v.lo >= o.v.hi {
            self
        } else if o.v.lo >= self.v.hi {
            o
        } else {
            Self {
                v: self.v.max(o.v),
                g: [0, 1, 2].map(|i| self.g[i].hull(&o.g[i])),
                h: [ZERO; 6],
            }
            .kinked()
        }
    }
    fn sin(self) -> Self {
        let (s, c) = (self.v.sin(), self.v.cos());
        self.chain(s, c, -s)
    }
    fn cos(self) -> Self {
        let (s, c) = (self.v.sin(), self.v.cos());
        self.chain(c, -s, -c)
    }
    fn exp(self) -> Self {
        let e = self.v.exp();
        self.chain(e, e, e)
    }
    fn ln(self) -> Self {
        let inv = Interval::cst(1.0) / self.v;
        self.chain(self.v.ln(), inv, -(inv * inv))
    }
    fn powi(self, n: i32) -> Self {
        let d1 = Interval::cst(n as f64) * self.v.powi(n - 1);
        let d2 = Interval::cst((n * (n - 1)) as f64) * self.v.powi(n - 2);
        self.chain(self.v.powi(n), d1, d2)
    }
    fn powf(self, y: Self) -> Self {
        (y * self.ln()).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f<T: Real>(x: T, y: T, z: T) -> T {
        (x * y + T::cst(1.0)).sin() * (x * x).exp() + (z * z + T::cst(2.0)).sqrt() / (y * y + T::cst(1.0))
            - (x + T::cst(3.0)).ln()
            + z.powi(3)
    }

    /// A random box (corner, edges) in [−1, 1]³ and F's ranges over it.
    fn random_box(rng: &mut crate::sampling::Rng) -> ([f64; 3], [f64; 3], IntervalHessian) {
        let lo = [0, 1, 2].map(|_| rng.uniform() as f64 * 2.0 - 1.0);
        let w = [0, 1, 2].map(|_| 0.05 + rng.uniform() as f64 * 0.5);
        let b = f(
            IntervalHessian::var(lo[0], lo[0] + w[0], 0),
            IntervalHessian::var(lo[1], lo[1] + w[1], 1),
            IntervalHessian::var(lo[2], lo[2] + w[2], 2),
        );
        (lo, w, b)
    }

    /// Central second differences of F stay inside the Hessian ranges over random boxes.
    #[test]
    fn hessian_ranges_contain_sampled_second_derivatives() {
        let mut rng = crate::sampling::Rng::new(21, 3);
        let e = |x: f64, y: f64, z: f64| f(x as f32, y as f32, z as f32) as f64;
        for _ in 0..100 {
            let (lo, w, b) = random_box(&mut rng);
            let m = b.hessian_bound();
            for _ in 0..20 {
                let p = [0, 1, 2].map(|i| lo[i] + w[i] * (0.1 + 0.8 * rng.uniform() as f64));
                let h = 1e-2;
                let at = |dx: f64, dy: f64, dz: f64| e(p[0] + dx, p[1] + dy, p[2] + dz);
                let fxx = (at(h, 0.0, 0.0) - 2.0 * at(0.0, 0.0, 0.0) + at(-h, 0.0, 0.0)) / (h * h);
                let fxy = (at(h, h, 0.0) - at(h, -h, 0.0) - at(-h, h, 0.0) + at(-h, -h, 0.0)) / (4.0 * h * h);
                let fzz = (at(0.0, 0.0, h) - 2.0 * at(0.0, 0.0, 0.0) + at(0.0, 0.0, -h)) / (h * h);
                let slack = 0.05;
                assert!(
                    b.h[0].lo - slack <= fxx && fxx <= b.h[0].hi + slack,
                    "fxx {fxx} ∉ {:?}",
                    b.h[0]
                );
                assert!(
                    b.h[1].lo - slack <= fxy && fxy <= b.h[1].hi + slack,
                    "fxy {fxy} ∉ {:?}",
                    b.h[1]
                );
                assert!(
                    b.h[5].lo - slack <= fzz && fzz <= b.h[5].hi + slack,
                    "fzz {fzz} ∉ {:?}",
                    b.h[5]
                );
                assert!(fxx.abs().max(fzz.abs()) <= m + slack);
            }
        }
    }

    #[test]
    fn the_sphere_has_hessian_2i() {
        let s = |x: IntervalHessian, y, z| x.powi(2) + y * y + (z * z) - IntervalHessian::cst(1.0);
        let b = s(
            IntervalHessian::var(-1.0, 1.0, 0),
            IntervalHessian::var(0.0, 1.0, 1),
            IntervalHessian::var(0.5, 1.0, 2),
        );
        assert!((b.hessian_bound() - 2.0).abs() < 1e-9, "{}", b.hessian_bound());
        let (lo, hi) = b.curvature();
        assert!((lo - 2.0).abs() < 1e-9 && (hi - 2.0).abs() < 1e-9, "{lo} {hi}");
    }

    /// Directional second differences uᵀ∇²F u along random unit directions lie in the curvature
    /// range, and a saddle x² − y² has the range [−2, 2] (not convex).
    #[test]
    fn curvature_ranges_contain_directional_second_derivatives() {
        let mut rng = crate::sampling::Rng::new(5, 9);
        let e = |p: [f64; 3]| f(p[0] as f32, p[1] as f32, p[2] as f32) as f64;
        for _ in 0..100 {
            let (lo, w, b) = random_box(&mut rng);
            let (klo, khi) = b.curvature();
            assert!(klo <= khi && khi <= b.hessian_bound() && -klo <= b.hessian_bound());
            for _ in 0..20 {
                let p = [0, 1, 2].map(|i| lo[i] + w[i] * (0.1 + 0.8 * rng.uniform() as f64));
                let u = crate::sampling::square_to_uniform_sphere(crate::math::Vec2::new(rng.uniform(), rng.uniform()));
                let h = 1e-2;
                let at = |s: f64| e([0, 1, 2].map(|i| p[i] + s * u[i] as f64));
                let k = (at(h) - 2.0 * at(0.0) + at(-h)) / (h * h);
                assert!(klo - 0.05 <= k && k <= khi + 0.05, "{k} ∉ [{klo}, {khi}]");
            }
        }
        let saddle = IntervalHessian::var(-1.0, 1.0, 0).powi(2) - IntervalHessian::var(0.0, 1.0, 1).powi(2);
        let (lo, hi) = saddle.curvature();
        assert!((lo + 2.0).abs() < 1e-9 && (hi - 2.0).abs() < 1e-9, "{lo} {hi}");
    }
}
