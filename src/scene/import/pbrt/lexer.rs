//! pbrt's tokens (words, numbers, quoted strings, brackets; `#` comments) and parameter
//! lists (`"float radius" [ 2 ]`), each with its byte range for errors.

use crate::scene::import::toml_out::Origin;
use std::cell::Cell;
use std::ops::Range;

/// A token: its text (strings unquoted and unescaped) and where it is.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Token {
    /// What kind of token.
    pub kind: Kind,
    /// The text (for strings, without quotes, escapes resolved).
    pub text: String,
    /// Byte range in the source.
    pub span: Range<usize>,
}

/// Token kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A directive name or a bare word (`true`).
    Word,
    /// A number.
    Number,
    /// A quoted string.
    Str,
    /// `[`.
    Open,
    /// `]`.
    Close,
}

/// Splits `text` into tokens.
pub(crate) struct Lexer<'a> {
    text: &'a str,
    pos: usize,
    /// The source index (for origins).
    pub source: usize,
    peeked: Option<Token>,
}

impl<'a> Lexer<'a> {
    /// A lexer over source `source` whose text is `text`.
    pub fn new(text: &'a str, source: usize) -> Self {
        Self {
            text,
            pos: 0,
            source,
            peeked: None,
        }
    }

    /// The origin of a span in this source.
    pub fn origin(&self, span: Range<usize>) -> Origin {
        Origin {
            source: self.source,
            span,
        }
    }

    /// The next token without consuming it.
    pub fn peek(&mut self) -> Result<Option<&Token>, (Range<usize>, String)> {
        if self.peeked.is_none() {
            self.peeked = self.lex()?;
        }
        Ok(self.peeked.as_ref())
    }

    /// The next token.
    pub fn next_token(&mut self) -> Result<Option<Token>, (Range<usize>, String)> {
        if let Some(t) = self.peeked.take() {
            return Ok(Some(t));
        }
        self.lex()
    }

    fn lex(&mut self) -> Result<Option<Token>, (Range<usize>, String)> {
        let b = self.text.as_bytes();
        loop {
            while self.pos < b.len() && b[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            if self.pos < b.len() && b[self.pos] == b'#' {
                while self.pos < b.len() && b[self.pos] != b'\n' {
                    self.pos += 1;
                }
                continue;
            }
            break;
        }
        if self.pos >= b.len() {
            return Ok(None);
        }
        let start = self.pos;
        let c = b[start];
        let tok = |kind, text: String, end| Token {
            kind,
            text,
            span: start..end,
        };
        match c {
            b'[' => {
                self.pos += 1;
                Ok(Some(tok(Kind::Open, "[".into(), self.pos)))
            }
            b']' => {
                self.pos += 1;
                Ok(Some(tok(Kind::Close, "]".into(), self.pos)))
            }
            b'"' => {
                let mut s = String::new();
                let mut i = start + 1;
                loop {
                    let Some(ch) = self.text[i..].chars().next() else {
                        return Err((start..start + 1, "a string is not closed (missing \")".into()));
                    };
                    i += ch.len_utf8();
                    match ch {
                        '"' => break,
                        '\n' => return Err((start..i, "a string runs past the end of its line".into())),
                        '\\' => {
                            let Some(e) = self.text[i..].chars().next() else {
                                return Err((start..i, "a string is not closed (missing \")".into()));
                            };
                            i += e.len_utf8();
                            s.push(match e {
                                'n' => '\n',
                                't' => '\t',
                                'b' => '\u{8}',
                                'f' => '\u{c}',
                                'r' => '\r',
                                other => other,
                            });
                        }
                        ch => s.push(ch),
                    }
                }
                self.pos = i;
                Ok(Some(tok(Kind::Str, s, i)))
            }
            _ => {
                let mut i = start;
                while i < b.len() && !b[i].is_ascii_whitespace() && !matches!(b[i], b'[' | b']' | b'"' | b'#') {
                    i += 1;
                }
                while !self.text.is_char_boundary(i) {
                    i += 1;
                }
                self.pos = i;
                let text = self.text[start..i].to_string();
                let kind = if c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.') {
                    Kind::Number
                } else {
                    Kind::Word
                };
                Ok(Some(tok(kind, text, i)))
            }
        }
    }
}

/// A parameter value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value {
    /// A number.
    Num(f64),
    /// A string.
    Str(String),
    /// `true` / `false`.
    Bool(bool),
}

/// One `"type name" values` parameter.
#[derive(Clone, Debug)]
pub(crate) struct Param {
    /// The declared type (`float`, `rgb`, `texture`, …; pbrt-v3's `color` reads as `rgb`,
    /// `point` as `point3`, `normal` as `normal3`, `vector` as `vector3`).
    pub ty: String,
    /// The name.
    pub name: String,
    /// The values.
    pub values: Vec<Value>,
    /// Where it is (the declaration through the last value).
    pub origin: Origin,
    /// Whether the importer read it.
    pub used: Cell<bool>,
}

/// The most values one parameter may have (a 10⁸-triangle mesh has 3·10⁸ indices).
pub(crate) const MAX_VALUES: usize = 1 << 30;

/// Reads the parameter list that follows a directive's arguments.
pub(crate) fn params(lx: &mut Lexer) -> Result<Vec<Param>, (Range<usize>, String)> {
    let mut out: Vec<Param> = Vec::new();
    while let Some(t) = lx.peek()? {
        if t.kind != Kind::Str {
            break;
        }
        let decl = lx.next_token()?.expect("peeked");
        let mut words = decl.text.split_whitespace();
        let (Some(ty), Some(name), None) = (words.next(), words.next(), words.next()) else {
            return Err((
                decl.span,
                format!(
                    "expected a parameter declaration \"type name\", found \"{}\"",
                    decl.text
                ),
            ));
        };
        let ty = match ty {
            "color" => "rgb",
            "point" => "point3",
            "normal" => "normal3",
            "vector" => "vector3",
            t => t,
        }
        .to_string();
        const TYPES: [&str; 14] = [
            "integer",
            "float",
            "point2",
            "vector2",
            "point3",
            "vector3",
            "normal3",
            "rgb",
            "spectrum",
            "blackbody",
            "bool",
            "string",
            "texture",
            "normal",
        ];
        if !TYPES.contains(&ty.as_str()) {
            return Err((
                decl.span,
                format!("unknown parameter type \"{ty}\" (expected one of {})", TYPES.join(", ")),
            ));
        }
        let mut values = Vec::new();
        let end;
        let value = |t: &Token, ty: &str| -> Result<Value, (Range<usize>, String)> {
            match t.kind {
                Kind::Number => match t.text.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(Value::Num(x)),
                    _ => Err((
                        t.span.clone(),
                        format!("expected a finite number, found \"{}\"", t.text),
                    )),
                },
                Kind::Str if ty == "bool" && (t.text == "true" || t.text == "false") => {
                    Ok(Value::Bool(t.text == "true"))
                }
                Kind::Str => Ok(Value::Str(t.text.clone())),
                Kind::Word if t.text == "true" || t.text == "false" => Ok(Value::Bool(t.text == "true")),
                _ => Err((
                    t.span.clone(),
                    format!("expected a value for \"{} {name}\", found `{}`", ty, t.text),
                )),
            }
        };
        match lx.next_token()? {
            Some(t) if t.kind == Kind::Open => loop {
                match lx.next_token()? {
                    Some(t) if t.kind == Kind::Close => {
                        end = t.span.end;
                        break;
                    }
                    Some(t) => {
                        if values.len() >= MAX_VALUES {
                            return Err((t.span, format!("more than {MAX_VALUES} values in one parameter")));
                        }
                        values.push(value(&t, &ty)?);
                    }
                    None => return Err((decl.span, "the value list is not closed (missing ])".into())),
                }
            },
            Some(t) => {
                end = t.span.end;
                values.push(value(&t, &ty)?);
            }
            None => return Err((decl.span, format!("\"{}\" has no value", decl.text))),
        }
        let check = |ok: bool, what: &str| {
            if ok {
                Ok(())
            } else {
                Err((decl.span.start..end, format!("\"{ty} {name}\" needs {what}")))
            }
        };
        let all_num = values.iter().all(|v| matches!(v, Value::Num(_)));
        match ty.as_str() {
            "integer" | "float" => check(all_num, "numbers")?,
            "point2" | "vector2" => check(all_num && values.len() % 2 == 0, "pairs of numbers")?,
            "point3" | "vector3" | "normal3" | "normal" | "rgb" => check(
                all_num && values.len() % 3 == 0 && !values.is_empty(),
                "triples of numbers",
            )?,
            "blackbody" => check(all_num && !values.is_empty(), "a temperature")?,
            "bool" => check(values.iter().all(|v| matches!(v, Value::Bool(_))), "true or false")?,
            "string" | "texture" => check(values.iter().all(|v| matches!(v, Value::Str(_))), "strings")?,
            _ => {}
        }
        if ty == "integer" {
            if let Some(Value::Num(x)) = values.iter().find(|v| matches!(v, Value::Num(x) if x.fract() != 0.0)) {
                return Err((
                    decl.span.start..end,
                    format!("\"integer {name}\" has the non-integer value {x}"),
                ));
            }
        }
        if out.iter().any(|p| p.name == name) {
            return Err((decl.span, format!("the parameter \"{name}\" is given twice")));
        }
        out.push(Param {
            ty,
            name: name.to_string(),
            values,
            origin: lx.origin(decl.span.start..end),
            used: Cell::new(false),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_and_params() {
        let src =
            "Shape \"sphere\" \"float radius\" 2 # c\n \"rgb L\" [1 .5 0] \"string s\" \"a\\\"b\" \"bool b\" true";
        let mut lx = Lexer::new(src, 0);
        assert_eq!(lx.next_token().unwrap().unwrap().text, "Shape");
        assert_eq!(lx.next_token().unwrap().unwrap().text, "sphere");
        let p = params(&mut lx).unwrap();
        assert_eq!(p.len(), 4);
        assert_eq!(p[0].values, vec![Value::Num(2.0)]);
        assert_eq!(p[1].values, vec![Value::Num(1.0), Value::Num(0.5), Value::Num(0.0)]);
        assert_eq!(p[2].values, vec![Value::Str("a\"b".into())]);
        assert_eq!(p[3].values, vec![Value::Bool(true)]);
        assert!(lx.next_token().unwrap().is_none());
    }

    #[test]
    fn broken_lists_are_located() {
        for (src, want) in [
            ("\"float r\" [ 1 2", "not closed"),
            ("\"rgb L\" [1 2]", "triples"),
            ("\"floot r\" 1", "unknown parameter type"),
            ("\"float\" 1", "declaration"),
            ("\"integer n\" 1.5", "non-integer"),
            ("\"float r\" [ nan ]", "found `nan`"),
            ("\"string s\" \"abc", "not closed"),
        ] {
            let mut lx = Lexer::new(src, 0);
            let e = params(&mut lx).unwrap_err();
            assert!(e.1.contains(want), "{src}: {}", e.1);
        }
    }
}
