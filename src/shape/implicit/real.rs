//! The number types a field is evaluated in: `f32` (marching), [`Dual`] (value and exact
//! gradient by forward-mode differentiation), [`Interval`] (a guaranteed range over a box, for
//! skipping empty space) and [`IntervalDual`] (a guaranteed range of the gradient over a box,
//! which gives the Lipschitz bound max ‖∇F‖).
//!
//! Interval arithmetic follows Moore (1966); every interval result is widened outwards by a
//! few ulps so that rounding never makes a bound too tight. Differentiation follows the chain
//! rule of each operation (Griewank & Walther, *Evaluating Derivatives*, ch. 3).

// The product and quotient rules use + and − inside Mul and Div.
#![allow(clippy::suspicious_arithmetic_impl)]

use crate::math::Vec3A;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The operations an expression may use, implemented by every number type.
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// A constant.
    fn cst(c: f64) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// min(x, y).
    fn min(self, o: Self) -> Self;
    /// max(x, y).
    fn max(self, o: Self) -> Self;
    /// sin x.
    fn sin(self) -> Self;
    /// cos x.
    fn cos(self) -> Self;
    /// eˣ.
    fn exp(self) -> Self;
    /// ln x.
    fn ln(self) -> Self;
    /// xⁿ for an integer n.
    fn powi(self, n: i32) -> Self;
    /// xʸ for a real y (x > 0).
    fn powf(self, y: Self) -> Self;
    /// x + c for a constant c.
    #[inline(always)]
    fn add_const(self, c: f32) -> Self {
        self + Self::cst(c as f64)
    }
    /// x · c for a constant c.
    #[inline(always)]
    fn mul_const(self, c: f32) -> Self {
        self * Self::cst(c as f64)
    }
}

impl Real for f32 {
    #[inline]
    fn cst(c: f64) -> Self {
        c as f32
    }
    #[inline]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        f32::min(self, o)
    }
    #[inline]
    fn max(self, o: Self) -> Self {
        f32::max(self, o)
    }
    #[inline]
    fn sin(self) -> Self {
        f32::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        f32::cos(self)
    }
    #[inline]
    fn exp(self) -> Self {
        f32::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f32::ln(self)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        match n {
            2 => self * self,
            3 => self * self * self,
            4 => {
                let s = self * self;
                s * s
            }
            _ => f32::powi(self, n),
        }
    }
    #[inline]
    fn powf(self, y: Self) -> Self {
        f32::powf(self, y)
    }
}

/// A value with its gradient with respect to (x, y, z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual {
    /// The value.
    pub v: f32,
    /// Its gradient.
    pub g: Vec3A,
}

impl Dual {
    /// The variable with gradient `g` (a unit axis for x, y or z).
    pub fn var(v: f32, g: Vec3A) -> Self {
        Self { v, g }
    }
}

impl Add for Dual {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Dual {
            v: self.v + o.v,
            g: self.g + o.g,
        }
    }
}
impl Sub for Dual {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Dual {
            v: self.v - o.v,
            g: self.g - o.g,
        }
    }
}
impl Mul for Dual {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Dual {
            v: self.v * o.v,
            g: self.g * o.v + o.g * self.v,
        }
    }
}
impl Div for Dual {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let v = self.v / o.v;
        Dual {
            v,
            g: (self.g - o.g * v) / o.v,
        }
    }
}
impl Neg for Dual {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Dual { v: -self.v, g: -self.g }
    }
}

impl Real for Dual {
    #[inline]
    fn cst(c: f64) -> Self {
        Dual {
            v: c as f32,
            g: Vec3A::ZERO,
        }
    }
    #[inline]
    fn sqrt(self) -> Self {
        let v = self.v.sqrt();
        Dual {
            v,
            g: self.g * (0.5 / v),
        }
    }
    #[inline]
    fn abs(self) -> Self {
        if self.v < 0.0 {
            -self
        } else {
            self
        }
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        if o.v < self.v {
            o
        } else {
            self
        }
    }
    #[inline]
    fn max(self, o: Self) -> Self {
        if o.v > self.v {
            o
        } else {
            self
        }
    }
    #[inline]
    fn sin(self) -> Self {
        Dual {
            v: self.v.sin(),
            g: self.g * self.v.cos(),
        }
    }
    #[inline]
    fn cos(self) -> Self {
        Dual {
            v: self.v.cos(),
            g: self.g * -self.v.sin(),
        }
    }
    #[inline]
    fn exp(self) -> Self {
        let v = self.v.exp();
        Dual { v, g: self.g * v }
    }
    #[inline]
    fn ln(self) -> Self {
        Dual {
            v: self.v.ln(),
            g: self.g / self.v,
        }
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        let p = Real::powi(self.v, n - 1);
        Dual {
            v: p * self.v,
            g: self.g * (n as f32 * p),
        }
    }
    #[inline]
    fn powf(self, y: Self) -> Self {
        let v = self.v.powf(y.v);
        // d(xʸ) = xʸ·(y'·ln x + y·x'/x); the ln term only when the exponent varies.
        let mut g = self.g * (y.v * v / self.v);
        if y.g != Vec3A::ZERO {
            g += y.g * (v * self.v.ln());
        }
        Dual { v, g }
    }
}

/// A closed interval [lo, hi] of reals that is guaranteed to contain the true value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// Relative outward widening applied to every result (a few ulps of f64).
const WIDEN: f64 = 4.0 * f64::EPSILON;

impl Interval {
    /// The interval [lo, hi].
    pub fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    /// The whole real line (the result of a possible division by zero).
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// [lo, hi] widened outwards by a few ulps; NaN bounds become infinite.
    #[inline]
    fn out(lo: f64, hi: f64) -> Self {
        let lo = if lo.is_nan() {
            f64::NEG_INFINITY
        } else {
            lo - lo.abs() * WIDEN - f64::MIN_POSITIVE
        };
        let hi = if hi.is_nan() {
            f64::INFINITY
        } else {
            hi + hi.abs() * WIDEN + f64::MIN_POSITIVE
        };
        Self { lo, hi }
    }

    /// True when 0 lies in the interval.
    pub fn contains_zero(&self) -> bool {
        self.lo <= 0.0 && self.hi >= 0.0
    }

    /// max(|lo|, |hi|).
    pub fn mag(&self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// The smallest interval containing both.
    pub fn hull(&self, o: &Interval) -> Interval {
        Interval {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// x·y where 0·∞ counts as 0 (the limit-set convention of interval arithmetic).
    #[inline]
    fn mul_end(a: f64, b: f64) -> f64 {
        if a == 0.0 || b == 0.0 {
            0.0
        } else {
            a * b
        }
    }
}

impl Add for Interval {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Interval::out(self.lo + o.lo, self.hi + o.hi)
    }
}
impl Sub for Interval {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Interval::out(self.lo - o.hi, self.hi - o.lo)
    }
}
impl Mul for Interval {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let p = [
            Interval::mul_end(self.lo, o.lo),
            Interval::mul_end(self.lo, o.hi),
            Interval::mul_end(self.hi, o.lo),
            Interval::mul_end(self.hi, o.hi),
        ];
        Interval::out(
            p.iter().copied().fold(f64::INFINITY, f64::min),
            p.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    }
}
impl Div for Interval {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        if o.contains_zero() {
            if self.lo == 0.0 && self.hi == 0.0 {
                return Interval::new(0.0, 0.0);
            }
            return Interval::ENTIRE;
        }
        self * Interval::out(1.0 / o.hi, 1.0 / o.lo)
    }
}
impl Neg for Interval {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

/// True when the interval holds some x with x ≡ r (mod 2π).
fn holds_angle(i: &Interval, r: f64) -> bool {
    let tau = std::f64::consts::TAU;
    let k = ((i.lo - r) / tau).ceil();
    r + k * tau <= i.hi
}

impl Real for Interval {
    fn cst(c: f64) -> Self {
        Interval { lo: c, hi: c }
    }
    fn sqrt(self) -> Self {
        // The part of the interval inside the domain; an interval wholly outside it gives [0, 0]
        // widened (the f32 evaluation gives NaN there, which never counts as a surface).
        Interval::out(self.lo.max(0.0).sqrt(), self.hi.max(0.0).sqrt())
    }
    fn abs(self) -> Self {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            -self
        } else {
            Interval {
                lo: 0.0,
                hi: self.mag(),
            }
        }
    }
    fn min(self, o: Self) -> Self {
        Interval {
            lo: self.lo.min(o.lo),
            hi: self.hi.min(o.hi),
        }
    }
    fn max(self, o: Self) -> Self {
        Interval {
            lo: self.lo.max(o.lo),
            hi: self.hi.max(o.hi),
        }
    }
    fn sin(self) -> Self {
        if self.hi - self.lo >= std::f64::consts::TAU || self.hi.is_nan() || self.lo.is_nan() {
            return Interval::new(-1.0, 1.0);
        }
        let (a, b) = (self.lo.sin(), self.hi.sin());
        let hi = if holds_angle(&self, std::f64::consts::FRAC_PI_2) {
            1.0
        } else {
            a.max(b)
        };
        let lo = if holds_angle(&self, -std::f64::consts::FRAC_PI_2) {
            -1.0
        } else {
            a.min(b)
        };
        Interval::out(lo, hi)
    }
    fn cos(self) -> Self {
        if self.hi - self.lo >= std::f64::consts::TAU || self.hi.is_nan() || self.lo.is_nan() {
            return Interval::new(-1.0, 1.0);
        }
        let (a, b) = (self.lo.cos(), self.hi.cos());
        let hi = if holds_angle(&self, 0.0) { 1.0 } else { a.max(b) };
        let lo = if holds_angle(&self, std::f64::consts::PI) {
            -1.0
        } else {
            a.min(b)
        };
        Interval::out(lo, hi)
    }
    fn exp(self) -> Self {
        Interval::out(self.lo.exp(), self.hi.exp())
    }
    fn ln(self) -> Self {
        let lo = if self.lo <= 0.0 {
            f64::NEG_INFINITY
        } else {
            self.lo.ln()
        };
        let hi = if self.hi <= 0.0 {
            f64::NEG_INFINITY
        } else {
            self.hi.ln()
        };
        Interval::out(lo, hi)
    }
    fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Interval::cst(1.0);
        }
        if n < 0 {
            return Interval::cst(1.0) / self.powi(-n);
        }
        let (a, b) = (self.lo.powi(n), self.hi.powi(n));
        if n % 2 == 1 {
            Interval::out(a, b)
        } else if self.contains_zero() {
            Interval::out(0.0, a.max(b))
        } else {
            Interval::out(a.min(b), a.max(b))
        }
    }
    fn powf(self, y: Self) -> Self {
        (y * self.ln()).exp()
    }
}

/// An interval value with interval partial derivatives: bounds of F and ∇F over a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalDual {
    /// Range of the value.
    pub v: Interval,
    /// Ranges of ∂/∂x, ∂/∂y, ∂/∂z.
    pub g: [Interval; 3],
}

impl IntervalDual {
    /// Variable `axis` ranging over [lo, hi].
    pub fn var(lo: f64, hi: f64, axis: usize) -> Self {
        let mut g = [Interval::cst(0.0); 3];
        g[axis] = Interval::cst(1.0);
        Self {
            v: Interval::new(lo, hi),
            g,
        }
    }

    /// The Lipschitz bound the gradient ranges give: √Σ max|∂ᵢF|² (infinite when unbounded).
    pub fn gradient_bound(&self) -> f64 {
        let s: f64 = self.g.iter().map(|g| g.mag() * g.mag()).sum();
        if s.is_nan() {
            f64::INFINITY
        } else {
            s.sqrt() * (1.0 + WIDEN)
        }
    }

    #[inline]
    fn chain(self, v: Interval, dv: Interval) -> Self {
        IntervalDual {
            v,
            g: self.g.map(|g| g * dv),
        }
    }
}

impl Add for IntervalDual {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        IntervalDual {
            v: self.v + o.v,
            g: [0, 1, 2].map(|i| self.g[i] + o.g[i]),
        }
    }
}
impl Sub for IntervalDual {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        IntervalDual {
            v: self.v - o.v,
            g: [0, 1, 2].map(|i| self.g[i] - o.g[i]),
        }
    }
}
impl Mul for IntervalDual {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        IntervalDual {
            v: self.v * o.v,
            g: [0, 1, 2].map(|i| self.g[i] * o.v + o.g[i] * self.v),
        }
    }
}
impl Div for IntervalDual {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let v = self.v / o.v;
        IntervalDual {
            v,
            g: [0, 1, 2].map(|i| (self.g[i] - o.g[i] * v) / o.v),
        }
    }
}
impl Neg for IntervalDual {
    type Output = Self;
    fn neg(self) -> Self {
        IntervalDual {
            v: -self.v,
            g: self.g.map(|g| -g),
        }
    }
}

impl Real for IntervalDual {
    fn cst(c: f64) -> Self {
        IntervalDual {
            v: Interval::cst(c),
            g: [Interval::cst(0.0); 3],
        }
    }
    fn sqrt(self) -> Self {
        let v = self.v.sqrt();
        self.chain(v, Interval::cst(0.5) / v)
    }
    fn abs(self) -> Self {
        let d = if self.v.lo >= 0.0 {
            Interval::cst(1.0)
        } else if self.v.hi <= 0.0 {
            Interval::cst(-1.0)
        } else {
            Interval::new(-1.0, 1.0)
        };
        self.chain(self.v.abs(), d)
    }
    fn min(self, o: Self) -> Self {
        if self.v.hi <= o.v.lo {
            self
        } else if o.v.hi <= self.v.lo {
            o
        } else {
            IntervalDual {
                v: self.v.min(o.v),
                g: [0, 1, 2].map(|i| self.g[i].hull(&o.g[i])),
            }
        }
    }
    fn max(self, o: Self) -> Self {
        if self.v.lo >= o.v.hi {
            self
        } else if o.v.lo >= self.v.hi {
            o
        } else {
            IntervalDual {
                v: self.v.max(o.v),
                g: [0, 1, 2].map(|i| self.g[i].hull(&o.g[i])),
            }
        }
    }
    fn sin(self) -> Self {
        self.chain(self.v.sin(), self.v.cos())
    }
    fn cos(self) -> Self {
        self.chain(self.v.cos(), -self.v.sin())
    }
    fn exp(self) -> Self {
        let v = self.v.exp();
        self.chain(v, v)
    }
    fn ln(self) -> Self {
        self.chain(self.v.ln(), Interval::cst(1.0) / self.v)
    }
    fn powi(self, n: i32) -> Self {
        self.chain(self.v.powi(n), Interval::cst(n as f64) * self.v.powi(n - 1))
    }
    fn powf(self, y: Self) -> Self {
        (y * self.ln()).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f<T: Real>(x: T, y: T) -> T {
        (x * y + T::cst(1.0)).sin() * (x * x).exp() - (y.abs() + T::cst(2.0)).ln() + x.powi(3) / (y * y + T::cst(1.0))
    }

    #[test]
    fn dual_gradient_matches_finite_differences() {
        let (x, y) = (0.3f32, -0.7f32);
        let d = f(Dual::var(x, Vec3A::X), Dual::var(y, Vec3A::Y));
        let h = 1e-3;
        let fx = (f(x + h, y) - f(x - h, y)) / (2.0 * h);
        let fy = (f(x, y + h) - f(x, y - h)) / (2.0 * h);
        assert!((d.v - f(x, y)).abs() < 1e-6);
        assert!(
            (d.g.x - fx).abs() < 1e-3 && (d.g.y - fy).abs() < 1e-3,
            "{:?} vs {fx} {fy}",
            d.g
        );
    }

    #[test]
    fn intervals_contain_every_sample_of_value_and_gradient() {
        let mut rng = crate::sampling::Rng::new(7, 0);
        for _ in 0..200 {
            let (x0, y0) = (rng.uniform() as f64 * 4.0 - 2.0, rng.uniform() as f64 * 4.0 - 2.0);
            let (w, h) = (rng.uniform() as f64 * 1.5, rng.uniform() as f64 * 1.5);
            let box_ = f(IntervalDual::var(x0, x0 + w, 0), IntervalDual::var(y0, y0 + h, 1));
            for _ in 0..50 {
                let x = (x0 + w * rng.uniform() as f64) as f32;
                let y = (y0 + h * rng.uniform() as f64) as f32;
                let d = f(Dual::var(x, Vec3A::X), Dual::var(y, Vec3A::Y));
                let tol = 1e-4;
                assert!(box_.v.lo - tol <= d.v as f64 && d.v as f64 <= box_.v.hi + tol);
                assert!(box_.g[0].lo - tol <= d.g.x as f64 && d.g.x as f64 <= box_.g[0].hi + tol);
                assert!(box_.g[1].lo - tol <= d.g.y as f64 && d.g.y as f64 <= box_.g[1].hi + tol);
            }
        }
    }

    #[test]
    fn interval_trigonometry_finds_extrema() {
        let s = Interval::new(1.0, 2.0).sin();
        assert!(s.hi >= 1.0 && s.lo <= 1f64.sin() && s.lo > 0.8);
        let c = Interval::new(3.0, 3.5).cos();
        assert!(c.lo <= -1.0 && c.hi >= 3f64.cos());
        let w = Interval::new(0.0, 10.0).cos();
        assert_eq!((w.lo, w.hi), (-1.0, 1.0));
        let sq = Interval::new(-1.0, 2.0).powi(2);
        assert!(sq.lo <= 0.0 && sq.lo > -1e-9 && sq.hi >= 4.0);
        assert_eq!(Interval::new(1.0, 2.0) / Interval::new(-1.0, 1.0), Interval::ENTIRE);
    }
}
