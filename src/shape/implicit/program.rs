//! A parsed expression compiled to a postfix program for a small stack machine, evaluated in
//! any [`Real`] number type: `f32` while marching, [`Dual`] for the analytic gradient,
//! [`Interval`] and [`IntervalDual`] for the bounds over a box. The stack lives in a fixed array
//! on the caller's stack, so evaluation never allocates.

use super::expr::{Expr, Func1, Func2};
use super::real::{Dual, Interval, IntervalDual, Real};
use crate::math::{Aabb, Vec3A};

/// Deepest evaluation stack a program may need (checked at compile time).
pub const MAX_STACK: usize = 32;
/// Stack of the fast path (programs that need more use the generic evaluator).
const FAST_STACK: usize = 16;
/// Longest program [`Program::compile`] accepts; scenes check their own, user-raisable limit
/// ([`crate::scene::Limit::ExpressionOps`]).
pub const MAX_OPS: usize = 4096;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Num(f64),
    Var(u8),
    Neg,
    Call1(Func1),
    Call2(Func2),
    Powi(i32),
}

/// The f32 fast path: each operation names the stack slot `d` it writes (known at compile
/// time, so the loop keeps no stack pointer and needs no bounds checks), with fused forms for
/// the commonest patterns (x², a + c, a·c).
#[derive(Clone, Copy, Debug, PartialEq)]
enum FastOp {
    Num(u8, f32),
    Var(u8, u8),
    VarSq(u8, u8),
    Neg(u8),
    Sq(u8),
    Powi(u8, i32),
    AddC(u8, f32),
    MulC(u8, f32),
    Call1(u8, Func1),
    Call2(u8, Func2),
}

/// A compiled expression F(x, y, z).
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    ops: Vec<Op>,
    fast: Vec<FastOp>,
    depth: usize,
}

impl Program {
    /// Compiles a tree; `Err` names the limit it exceeds.
    pub fn compile(e: &Expr) -> Result<Program, String> {
        Self::compile_with(e, MAX_OPS)
    }

    /// [`Program::compile`] with at most `max_ops` operations instead of [`MAX_OPS`]. The
    /// evaluation stack's depth, [`MAX_STACK`], is fixed (a format limit).
    pub fn compile_with(e: &Expr, max_ops: usize) -> Result<Program, String> {
        let mut ops = Vec::new();
        let depth = emit(e, &mut ops);
        if depth > MAX_STACK {
            return Err(format!(
                "the expression needs an evaluation stack of {depth} values; at most {MAX_STACK} are supported, a format limit that no option raises (split long sums with parentheses)"
            ));
        }
        if ops.len() > max_ops {
            let found = format!(
                "the expression has {} operations",
                crate::scene::grouped(ops.len() as u64)
            );
            return Err(crate::scene::Limit::ExpressionOps.exceeded(found, max_ops as u64));
        }
        let fast = fast_ops(&ops);
        Ok(Program { ops, fast, depth })
    }

    /// Number of operations (the cost of one evaluation).
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// True for an empty program (never produced by `compile`).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// F(x, y, z) in the number type `T`.
    #[inline]
    pub fn eval<T: Real>(&self, x: T, y: T, z: T) -> T {
        let mut st = [T::cst(0.0); MAX_STACK];
        let mut sp = 0usize;
        for op in &self.ops {
            match *op {
                Op::Num(c) => {
                    st[sp] = T::cst(c);
                    sp += 1;
                }
                Op::Var(i) => {
                    st[sp] = match i {
                        0 => x,
                        1 => y,
                        _ => z,
                    };
                    sp += 1;
                }
                Op::Neg => st[sp - 1] = -st[sp - 1],
                Op::Powi(n) => st[sp - 1] = st[sp - 1].powi(n),
                Op::Call1(f) => st[sp - 1] = apply1(f, st[sp - 1]),
                Op::Call2(f) => {
                    sp -= 1;
                    st[sp - 1] = apply2(f, st[sp - 1], st[sp]);
                }
            }
        }
        st[0]
    }

    /// F at a point (the fast path; equal to `eval::<f32>` up to the fused operations' rounding).
    #[inline(always)]
    pub fn value(&self, p: Vec3A) -> f32 {
        if self.depth <= FAST_STACK {
            self.fast([p.x, p.y, p.z])
        } else {
            self.eval(p.x, p.y, p.z)
        }
    }

    /// F and its exact gradient at a point (forward-mode differentiation).
    #[inline(always)]
    pub fn value_grad(&self, p: Vec3A) -> (f32, Vec3A) {
        let v = [
            Dual::var(p.x, Vec3A::X),
            Dual::var(p.y, Vec3A::Y),
            Dual::var(p.z, Vec3A::Z),
        ];
        let d = if self.depth <= FAST_STACK {
            self.fast(v)
        } else {
            self.eval(v[0], v[1], v[2])
        };
        (d.v, d.g)
    }

    /// The register-form evaluation in any number type, on the smallest stack of 4, 8 or
    /// [`FAST_STACK`] slots that the program needs (the stack is initialised on every call, which
    /// for a short program in dual numbers costs more than the program).
    #[inline(always)]
    fn fast<T: Real>(&self, v: [T; 3]) -> T {
        if self.depth <= 4 {
            self.fast_n::<T, 4>(v)
        } else if self.depth <= 8 {
            self.fast_n::<T, 8>(v)
        } else {
            self.fast_n::<T, FAST_STACK>(v)
        }
    }

    /// [`fast`](Self::fast) on a stack of `N` slots (a power of two ≥ the program's depth: slot
    /// indices are masked with N − 1, which keeps the loop free of bounds checks).
    #[inline(always)]
    fn fast_n<T: Real, const N: usize>(&self, v: [T; 3]) -> T {
        let m = N - 1;
        let mut st = [T::cst(0.0); N];
        for op in &self.fast {
            match *op {
                FastOp::Num(d, c) => st[d as usize & m] = T::cst(c as f64),
                FastOp::Var(d, i) => st[d as usize & m] = v[i as usize % 3],
                FastOp::VarSq(d, i) => {
                    let x = v[i as usize % 3];
                    st[d as usize & m] = x * x;
                }
                FastOp::Neg(d) => st[d as usize & m] = -st[d as usize & m],
                FastOp::Sq(d) => st[d as usize & m] = st[d as usize & m] * st[d as usize & m],
                FastOp::Powi(d, n) => st[d as usize & m] = st[d as usize & m].powi(n),
                FastOp::AddC(d, c) => st[d as usize & m] = st[d as usize & m].add_const(c),
                FastOp::MulC(d, c) => st[d as usize & m] = st[d as usize & m].mul_const(c),
                FastOp::Call1(d, f) => st[d as usize & m] = apply1(f, st[d as usize & m]),
                FastOp::Call2(d, f) => st[d as usize & m] = apply2(f, st[d as usize & m], st[(d as usize + 1) & m]),
            }
        }
        st[0]
    }

    /// A guaranteed range of F over a box.
    pub fn range(&self, b: &Aabb) -> Interval {
        let iv = |i: usize| Interval::new(b.min[i] as f64, b.max[i] as f64);
        self.eval(iv(0), iv(1), iv(2))
    }

    /// A guaranteed range of the curvature uᵀ∇²F u (unit u) over a box
    /// ([`IntervalHessian::curvature`](super::hessian::IntervalHessian::curvature); (−∞, ∞)
    /// across kinks and where the interval Hessian is unbounded).
    pub fn curvature(&self, b: &Aabb) -> (f64, f64) {
        let iv = |i: usize| super::hessian::IntervalHessian::var(b.min[i] as f64, b.max[i] as f64, i);
        self.eval(iv(0), iv(1), iv(2)).curvature()
    }

    /// A guaranteed upper bound of ‖∇F‖ over a box (infinite where the interval gradient is
    /// unbounded, e.g. √ at 0).
    pub fn gradient_bound(&self, b: &Aabb) -> f64 {
        let iv = |i: usize| IntervalDual::var(b.min[i] as f64, b.max[i] as f64, i);
        self.eval(iv(0), iv(1), iv(2)).gradient_bound()
    }
}

#[inline(always)]
fn apply1<T: Real>(f: Func1, a: T) -> T {
    match f {
        Func1::Sqrt => a.sqrt(),
        Func1::Abs => a.abs(),
        Func1::Sin => a.sin(),
        Func1::Cos => a.cos(),
        Func1::Exp => a.exp(),
        Func1::Log => a.ln(),
    }
}

#[inline(always)]
fn apply2<T: Real>(f: Func2, a: T, b: T) -> T {
    match f {
        Func2::Add => a + b,
        Func2::Sub => a - b,
        Func2::Mul => a * b,
        Func2::Div => a / b,
        Func2::Pow => a.powf(b),
        Func2::Min => a.min(b),
        Func2::Max => a.max(b),
    }
}

/// The register form of a postfix program: every operation's slot is the stack depth at that
/// point; a constant operand followed by + − · becomes one fused operation, x followed by ² too.
fn fast_ops(ops: &[Op]) -> Vec<FastOp> {
    let mut out: Vec<FastOp> = Vec::with_capacity(ops.len());
    let mut sp = 0u8;
    for op in ops {
        match *op {
            Op::Num(c) => {
                out.push(FastOp::Num(sp, c as f32));
                sp += 1;
            }
            Op::Var(i) => {
                out.push(FastOp::Var(sp, i));
                sp += 1;
            }
            Op::Neg => out.push(FastOp::Neg(sp - 1)),
            Op::Powi(2) => match out.last() {
                Some(&FastOp::Var(d, i)) if d == sp - 1 => *out.last_mut().expect("non-empty") = FastOp::VarSq(d, i),
                _ => out.push(FastOp::Sq(sp - 1)),
            },
            Op::Powi(n) => out.push(FastOp::Powi(sp - 1, n)),
            Op::Call1(f) => out.push(FastOp::Call1(sp - 1, f)),
            Op::Call2(f) => {
                sp -= 1;
                let d = sp - 1;
                match (f, out.last()) {
                    (Func2::Add, Some(&FastOp::Num(s, c))) if s == sp => {
                        *out.last_mut().expect("non-empty") = FastOp::AddC(d, c);
                    }
                    (Func2::Sub, Some(&FastOp::Num(s, c))) if s == sp => {
                        *out.last_mut().expect("non-empty") = FastOp::AddC(d, -c);
                    }
                    (Func2::Mul, Some(&FastOp::Num(s, c))) if s == sp => {
                        *out.last_mut().expect("non-empty") = FastOp::MulC(d, c);
                    }
                    _ => out.push(FastOp::Call2(d, f)),
                }
            }
        }
    }
    out
}

/// Appends the postfix code of `e`; returns the stack depth it needs.
fn emit(e: &Expr, ops: &mut Vec<Op>) -> usize {
    match e {
        Expr::Num(v) => {
            ops.push(Op::Num(*v));
            1
        }
        Expr::Var(i) => {
            ops.push(Op::Var(*i));
            1
        }
        Expr::Neg(a) => {
            let d = emit(a, ops);
            ops.push(Op::Neg);
            d
        }
        Expr::Call1(f, a) => {
            let d = emit(a, ops);
            ops.push(Op::Call1(*f));
            d
        }
        Expr::Powi(a, n) => {
            let d = emit(a, ops);
            ops.push(Op::Powi(*n));
            d
        }
        Expr::Call2(f, a, b) => {
            let da = emit(a, ops);
            let db = emit(b, ops);
            ops.push(Op::Call2(*f));
            da.max(db + 1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::expr::parse;
    use super::*;
    use std::collections::HashMap;

    fn prog(s: &str) -> Program {
        Program::compile(&parse(s, &HashMap::new()).unwrap()).unwrap()
    }

    #[test]
    fn evaluates_like_the_formula() {
        let p = prog("x^2 + y^2 + z^2 - 1");
        assert_eq!(p.value(Vec3A::new(1.0, 2.0, 3.0)), 13.0);
        let (v, g) = p.value_grad(Vec3A::new(1.0, 2.0, 3.0));
        assert_eq!((v, g), (13.0, Vec3A::new(2.0, 4.0, 6.0)));
        let p = prog("sin(x) * exp(y) / max(1, abs(z)) + pow(2, x) - log(sqrt(4))");
        let (x, y, z) = (0.4f32, -0.3f32, -2.5f32);
        let want = x.sin() * y.exp() / 2.5 + 2f32.powf(x) - 2f32.ln();
        assert!((p.value(Vec3A::new(x, y, z)) - want).abs() < 1e-6);
    }

    #[test]
    fn fast_path_matches_the_generic_evaluator() {
        let mut rng = crate::sampling::Rng::new(9, 9);
        for src in [
            "x^2 + y^2 + z^2 - 1",
            "(sqrt(x^2 + z^2) - 0.7)^2 + y^2 - 0.25^2",
            "2 - x*3 + min(y, z)^3 / (1 + x^2) - exp(-y) * cos(z) + abs(x - 0.5)^0.5",
            "-(x - 1)^2 * 4 + sin(x * y * z) - log(2 + y)",
        ] {
            let p = prog(src);
            assert!(p.fast.len() <= p.ops.len());
            for _ in 0..100 {
                let q = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - Vec3A::splat(1.0);
                let (a, b) = (p.value(q), p.eval(q.x, q.y, q.z));
                assert!((a - b).abs() <= 1e-5 * (1.0 + b.abs()), "{src} at {q}: {a} vs {b}");
            }
        }
        assert_eq!(prog("x^2 + y^2 + z^2 - 1").fast.len(), 6);
    }

    #[test]
    fn sphere_bounds_are_the_textbook_ones() {
        // ‖∇F‖ = 2‖p‖ ≤ 2·1.2·√3 over [-1.2, 1.2]³, the example bound.
        let p = prog("x^2 + y^2 + z^2 - 1");
        let b = Aabb::from_points(Vec3A::splat(-1.2), Vec3A::splat(1.2));
        let l = p.gradient_bound(&b);
        assert!((l - 2.0 * 1.2 * 3f64.sqrt()).abs() < 1e-5, "{l}");
        let r = p.range(&b);
        assert!(r.lo <= -1.0 && r.lo > -1.0001 && r.hi >= 3.32 && r.hi < 3.3201, "{r:?}");
        let small = Aabb::from_points(Vec3A::new(2.0, 0.0, 0.0), Vec3A::new(2.5, 0.5, 0.5));
        assert!(!p.range(&small).contains_zero());
    }

    #[test]
    fn stack_limit_is_checked() {
        // A right-leaning sum needs one stack slot per term.
        let s = (0..40).map(|i| format!("x*{i} + (")).collect::<String>() + "x" + &")".repeat(40);
        let e = Program::compile(&parse(&s, &HashMap::new()).unwrap()).unwrap_err();
        assert!(e.contains("stack"), "{e}");
    }
}
