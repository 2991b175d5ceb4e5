//! Reading a pbrt directive's parameters by name (what is never read is noted as ignored),
//! and the colour-like values they give.

use super::lexer::{Param, Value};
use super::{err, Parser, R};

/// Reading a directive's parameters by name; what is never read is noted as ignored.
pub(super) struct Ps<'a> {
    pub(super) list: &'a [Param],
    what: String,
}

impl<'a> Ps<'a> {
    pub(super) fn new(list: &'a [Param], what: impl Into<String>) -> Self {
        Self {
            list,
            what: what.into(),
        }
    }

    pub(super) fn get(&self, name: &str) -> Option<&'a Param> {
        self.list.iter().find(|p| p.name == name).inspect(|p| p.used.set(true))
    }

    pub(super) fn nums(&self, name: &str) -> Option<(Vec<f64>, &'a Param)> {
        let p = self.get(name)?;
        let v: Vec<f64> = p
            .values
            .iter()
            .filter_map(|v| match v {
                Value::Num(x) => Some(*x),
                _ => None,
            })
            .collect();
        (v.len() == p.values.len()).then_some((v, p))
    }

    pub(super) fn float(&self, name: &str, default: f64) -> R<f64> {
        match self.get(name) {
            None => Ok(default),
            Some(p) => match p.values.as_slice() {
                [Value::Num(x)] => Ok(*x),
                _ => err(&p.origin, format!("\"{name}\" needs one number")),
            },
        }
    }

    pub(super) fn int(&self, name: &str, default: i64) -> R<i64> {
        self.float(name, default as f64).map(|x| x as i64)
    }

    pub(super) fn bool(&self, name: &str, default: bool) -> R<bool> {
        match self.get(name) {
            None => Ok(default),
            Some(p) => match p.values.as_slice() {
                [Value::Bool(b)] => Ok(*b),
                _ => err(&p.origin, format!("\"{name}\" needs true or false")),
            },
        }
    }

    pub(super) fn string(&self, name: &str) -> R<Option<(String, &'a Param)>> {
        match self.get(name) {
            None => Ok(None),
            Some(p) => match p.values.as_slice() {
                [Value::Str(s)] => Ok(Some((s.clone(), p))),
                _ => err(&p.origin, format!("\"{name}\" needs one string")),
            },
        }
    }

    pub(super) fn finish(&self, parser: &mut Parser) {
        for p in self.list {
            if !p.used.get() {
                parser.notes.note(
                    p.origin.clone(),
                    format!(
                        "\"{} {}\" of {} is not used by lancer and was ignored",
                        p.ty, p.name, self.what
                    ),
                );
            }
        }
    }
}

/// A colour-like parameter's value.
pub(super) enum Col {
    /// Linear RGB.
    Rgb([f64; 3]),
    /// A TOML texture table, or a colour, from a named texture.
    Texture(String),
    /// A TOML emission spectrum table.
    Spectrum(String),
}
