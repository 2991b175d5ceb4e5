//! The expression language of `function = "…"`: a recursive-descent parser into a tree, with
//! constant folding. Grammar (usual precedence; `^` binds tighter than unary minus and is
//! right-associative, so `-x^2 = -(x^2)` and `2^3^2 = 2^9`):
//!
//! ```text
//! expr  := term (('+' | '-') term)*
//! term  := unary (('*' | '/') unary)*
//! unary := '-' unary | '+' unary | power
//! power := atom ('^' unary)?
//! atom  := number | name | name '(' expr (',' expr)* ')' | '(' expr ')'
//! ```
//! Names are the variables `x`, `y`, `z`, the constants `pi` and `e`, and the shape's named
//! `params`. Functions: `sqrt abs sin cos exp log` (one argument), `min max` (two or more),
//! `pow` (two).

use std::collections::HashMap;
use std::fmt;

/// A parse error: what was expected, at which character of the expression.
#[derive(Clone, Debug, PartialEq)]
pub struct ExprError {
    /// 0-based character offset into the expression.
    pub pos: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ExprError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (at character {})", self.message, self.pos + 1)
    }
}

/// One-argument functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func1 {
    /// √x.
    Sqrt,
    /// |x|.
    Abs,
    /// sin x.
    Sin,
    /// cos x.
    Cos,
    /// eˣ.
    Exp,
    /// ln x.
    Log,
}

/// Two-argument operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func2 {
    /// a + b.
    Add,
    /// a − b.
    Sub,
    /// a · b.
    Mul,
    /// a / b.
    Div,
    /// aᵇ.
    Pow,
    /// min(a, b).
    Min,
    /// max(a, b).
    Max,
}

/// An expression tree.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A constant.
    Num(f64),
    /// Variable 0, 1 or 2 (x, y, z).
    Var(u8),
    /// −a.
    Neg(Box<Expr>),
    /// A one-argument function.
    Call1(Func1, Box<Expr>),
    /// A binary operation.
    Call2(Func2, Box<Expr>, Box<Expr>),
    /// aⁿ for a constant integer n (differentiated and bounded exactly).
    Powi(Box<Expr>, i32),
}

/// Most nested sub-expressions [`parse`] accepts (a parenthesis counts twice), which keeps the
/// recursive parser shallow; scenes check their own, user-raisable limit
/// ([`crate::scene::Limit::ExpressionDepth`]).
pub const MAX_DEPTH: usize = 128;

/// The deepest nesting any expression may have (the parser recurses once per level).
pub const HARD_MAX_DEPTH: usize = 1024;

struct Parser<'a> {
    chars: Vec<char>,
    pos: usize,
    params: &'a HashMap<String, f64>,
    depth: usize,
    max_depth: usize,
}

/// Parses `src` with the named parameters `params`, nested at most [`MAX_DEPTH`] levels.
pub fn parse(src: &str, params: &HashMap<String, f64>) -> Result<Expr, ExprError> {
    parse_with_depth(src, params, MAX_DEPTH)
}

/// [`parse`], nested at most `max_depth` levels (and never more than [`HARD_MAX_DEPTH`]).
pub fn parse_with_depth(src: &str, params: &HashMap<String, f64>, max_depth: usize) -> Result<Expr, ExprError> {
    let mut p = Parser {
        chars: src.chars().collect(),
        pos: 0,
        params,
        depth: 0,
        max_depth: max_depth.min(HARD_MAX_DEPTH),
    };
    p.skip_ws();
    if p.pos == p.chars.len() {
        return Err(p.error("the function is empty: expected an expression in x, y, z"));
    }
    let e = p.expr()?;
    p.skip_ws();
    if p.pos < p.chars.len() {
        return Err(p.error(&format!(
            "expected an operator (+ - * / ^) or the end of the expression, found `{}`",
            p.chars[p.pos]
        )));
    }
    Ok(e)
}

impl Parser<'_> {
    fn error(&self, msg: &str) -> ExprError {
        ExprError {
            pos: self.pos,
            message: msg.to_string(),
        }
    }

    fn skip_ws(&mut self) {
        while self.pos < self.chars.len() && self.chars[self.pos].is_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_ws();
        self.chars.get(self.pos).copied()
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn nest(&mut self) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > self.max_depth {
            let found = "the expression is nested deeper";
            return Err(self.error(&crate::scene::Limit::ExpressionDepth.exceeded(found, self.max_depth as u64)));
        }
        Ok(())
    }

    fn expr(&mut self) -> Result<Expr, ExprError> {
        self.nest()?;
        let mut a = self.term()?;
        loop {
            let op = if self.eat('+') {
                Func2::Add
            } else if self.eat('-') {
                Func2::Sub
            } else {
                break;
            };
            let b = self.term()?;
            a = fold2(op, a, b);
        }
        self.depth -= 1;
        Ok(a)
    }

    fn term(&mut self) -> Result<Expr, ExprError> {
        let mut a = self.unary()?;
        loop {
            let op = if self.eat('*') {
                Func2::Mul
            } else if self.eat('/') {
                Func2::Div
            } else {
                break;
            };
            let b = self.unary()?;
            a = fold2(op, a, b);
        }
        Ok(a)
    }

    fn unary(&mut self) -> Result<Expr, ExprError> {
        self.nest()?;
        let e = if self.eat('-') {
            match self.unary()? {
                Expr::Num(v) => Expr::Num(-v),
                e => Expr::Neg(Box::new(e)),
            }
        } else if self.eat('+') {
            self.unary()?
        } else {
            self.power()?
        };
        self.depth -= 1;
        Ok(e)
    }

    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.atom()?;
        if self.eat('^') {
            let exp = self.unary()?;
            return Ok(fold2(Func2::Pow, base, exp));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Expr, ExprError> {
        let Some(c) = self.peek() else {
            return Err(self.error("unexpected end of the expression: expected a number, a name or `(`"));
        };
        if c.is_ascii_digit() || c == '.' {
            return self.number();
        }
        if c == '(' {
            self.pos += 1;
            let e = self.expr()?;
            if !self.eat(')') {
                return Err(self.error("expected `)`"));
            }
            return Ok(e);
        }
        if c.is_alphabetic() || c == '_' {
            let start = self.pos;
            while self.pos < self.chars.len() && (self.chars[self.pos].is_alphanumeric() || self.chars[self.pos] == '_')
            {
                self.pos += 1;
            }
            let name: String = self.chars[start..self.pos].iter().collect();
            if self.peek() == Some('(') {
                self.pos += 1;
                return self.call(&name, start);
            }
            return match name.as_str() {
                "x" => Ok(Expr::Var(0)),
                "y" => Ok(Expr::Var(1)),
                "z" => Ok(Expr::Var(2)),
                "pi" => Ok(Expr::Num(std::f64::consts::PI)),
                "e" => Ok(Expr::Num(std::f64::consts::E)),
                _ => match self.params.get(&name) {
                    Some(v) => Ok(Expr::Num(*v)),
                    None => {
                        let mut known: Vec<_> = self.params.keys().map(|k| format!("`{k}`")).collect();
                        known.sort();
                        let params = if known.is_empty() {
                            "no `params` are defined".to_string()
                        } else {
                            format!("params: {}", known.join(", "))
                        };
                        Err(ExprError {
                            pos: start,
                            message: format!(
                                "unknown name `{name}`: expected x, y, z, pi, e or a parameter ({params})"
                            ),
                        })
                    }
                },
            };
        }
        Err(self.error(&format!("expected a number, a name or `(`, found `{c}`")))
    }

    fn number(&mut self) -> Result<Expr, ExprError> {
        let start = self.pos;
        let digits = |p: &mut Self| {
            while p.pos < p.chars.len() && p.chars[p.pos].is_ascii_digit() {
                p.pos += 1;
            }
        };
        digits(self);
        if self.pos < self.chars.len() && self.chars[self.pos] == '.' {
            self.pos += 1;
            digits(self);
        }
        if self.pos < self.chars.len() && (self.chars[self.pos] == 'e' || self.chars[self.pos] == 'E') {
            let save = self.pos;
            self.pos += 1;
            if self.pos < self.chars.len() && (self.chars[self.pos] == '+' || self.chars[self.pos] == '-') {
                self.pos += 1;
            }
            if self.pos < self.chars.len() && self.chars[self.pos].is_ascii_digit() {
                digits(self);
            } else {
                self.pos = save;
            }
        }
        let text: String = self.chars[start..self.pos].iter().collect();
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Expr::Num(v)),
            _ => Err(ExprError {
                pos: start,
                message: format!("`{text}` is not a finite number"),
            }),
        }
    }

    fn call(&mut self, name: &str, start: usize) -> Result<Expr, ExprError> {
        let mut args = Vec::new();
        if !self.eat(')') {
            loop {
                args.push(self.expr()?);
                if self.eat(')') {
                    break;
                }
                if !self.eat(',') {
                    return Err(self.error("expected `,` or `)` in the argument list"));
                }
            }
        }
        let err = |m: String| ExprError { pos: start, message: m };
        let f1 = match name {
            "sqrt" => Some(Func1::Sqrt),
            "abs" => Some(Func1::Abs),
            "sin" => Some(Func1::Sin),
            "cos" => Some(Func1::Cos),
            "exp" => Some(Func1::Exp),
            "log" | "ln" => Some(Func1::Log),
            _ => None,
        };
        if let Some(f) = f1 {
            if args.len() != 1 {
                return Err(err(format!("{name}() takes one argument, found {}", args.len())));
            }
            let a = args.pop().expect("one argument");
            return Ok(match a {
                Expr::Num(v) => Expr::Num(eval_num1(f, v)),
                a => Expr::Call1(f, Box::new(a)),
            });
        }
        match name {
            "min" | "max" => {
                if args.len() < 2 {
                    return Err(err(format!(
                        "{name}() takes two or more arguments, found {}",
                        args.len()
                    )));
                }
                let op = if name == "min" { Func2::Min } else { Func2::Max };
                let mut it = args.into_iter();
                let first = it.next().expect("two arguments");
                Ok(it.fold(first, |a, b| fold2(op, a, b)))
            }
            "pow" => {
                if args.len() != 2 {
                    return Err(err(format!("pow() takes two arguments, found {}", args.len())));
                }
                let b = args.pop().expect("two");
                let a = args.pop().expect("two");
                Ok(fold2(Func2::Pow, a, b))
            }
            _ => Err(err(format!(
                "unknown function `{name}`: expected sqrt, abs, sin, cos, exp, log, min, max or pow"
            ))),
        }
    }
}

fn eval_num1(f: Func1, v: f64) -> f64 {
    match f {
        Func1::Sqrt => v.sqrt(),
        Func1::Abs => v.abs(),
        Func1::Sin => v.sin(),
        Func1::Cos => v.cos(),
        Func1::Exp => v.exp(),
        Func1::Log => v.ln(),
    }
}

/// Builds a binary node, folding constants and turning constant integer powers into `Powi`.
fn fold2(op: Func2, a: Expr, b: Expr) -> Expr {
    match (op, &a, &b) {
        (_, Expr::Num(x), Expr::Num(y)) => Expr::Num(match op {
            Func2::Add => x + y,
            Func2::Sub => x - y,
            Func2::Mul => x * y,
            Func2::Div => x / y,
            Func2::Pow => x.powf(*y),
            Func2::Min => x.min(*y),
            Func2::Max => x.max(*y),
        }),
        (Func2::Pow, _, Expr::Num(n)) if n.fract() == 0.0 && n.abs() <= 64.0 => match *n as i32 {
            0 => Expr::Num(1.0),
            1 => a,
            n => Expr::Powi(Box::new(a), n),
        },
        _ => Expr::Call2(op, Box::new(a), Box::new(b)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> Result<Expr, ExprError> {
        parse(s, &HashMap::from([("r".to_string(), 0.5)]))
    }

    #[test]
    fn precedence_and_folding() {
        assert_eq!(p("2^3^2").unwrap(), Expr::Num(512.0));
        assert_eq!(p("-2^2").unwrap(), Expr::Num(-4.0));
        assert_eq!(p("1 + 2 * 3 - 4 / 2").unwrap(), Expr::Num(5.0));
        assert_eq!(p("x^2").unwrap(), Expr::Powi(Box::new(Expr::Var(0)), 2));
        assert_eq!(p("r * 2").unwrap(), Expr::Num(1.0));
        assert_eq!(p("min(1, 2, -3)").unwrap(), Expr::Num(-3.0));
        assert_eq!(p("2e-1 + .5").unwrap(), Expr::Num(0.7));
        assert!(matches!(p("-x^2").unwrap(), Expr::Neg(_)));
        assert!(matches!(p("x e").unwrap_err(), ExprError { pos: 2, .. }));
    }

    #[test]
    fn errors_say_what_and_where() {
        let e = p("x^2 + y^2 +* z").unwrap_err();
        assert_eq!(e.pos, 11);
        assert!(e.message.contains("expected a number"), "{e}");
        let e = p("x + w").unwrap_err();
        assert_eq!(e.pos, 4);
        assert!(
            e.message.contains("unknown name `w`") && e.message.contains("`r`"),
            "{e}"
        );
        assert!(p("foo(x)").unwrap_err().message.contains("unknown function `foo`"));
        assert!(p("sqrt(x, y)").unwrap_err().message.contains("one argument"));
        assert!(p("(x + 1").unwrap_err().message.contains("expected `)`"));
        assert!(p("").unwrap_err().message.contains("empty"));
        assert!(p("1e999").unwrap_err().message.contains("not a finite number"));
        let deep = "(".repeat(200) + "x" + &")".repeat(200);
        assert!(p(&deep).unwrap_err().message.contains("nested"));
    }
}
