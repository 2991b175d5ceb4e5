//! The lancer TOML that an importer writes: tables of `key = value` lines, each remembering
//! the element of the original file it came from, so that an error found later in the
//! generated text points at the original file's line.

use std::fmt::Write;
use std::ops::Range;

/// Where a piece of an imported scene came from: a source file (index into
/// [`super::Imported::sources`]) and a byte range in it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Origin {
    /// Index of the source file.
    pub source: usize,
    /// Byte range in that file.
    pub span: Range<usize>,
}

/// One TOML table being written: its header (`[camera]`, `[[shapes]]`, `[materials."x"]`) and
/// its lines.
#[derive(Clone, Debug)]
pub struct Table {
    /// Where it came from.
    pub origin: Origin,
    /// `key = value` pairs, in order; values are TOML text.
    pub entries: Vec<(String, String)>,
}

impl Table {
    /// An empty table.
    pub fn new(origin: Origin) -> Self {
        Self {
            origin,
            entries: Vec::new(),
        }
    }

    /// Sets `key` to the TOML text `value` (replacing an earlier value of the same key).
    pub fn set(&mut self, key: &str, value: impl Into<String>) {
        let value = value.into();
        match self.entries.iter_mut().find(|(k, _)| k == key) {
            Some(e) => e.1 = value,
            None => self.entries.push((key.to_string(), value)),
        }
    }

    /// Whether `key` has been set.
    pub fn has(&self, key: &str) -> bool {
        self.entries.iter().any(|(k, _)| k == key)
    }

    /// Removes `key` if it was set.
    pub fn remove(&mut self, key: &str) {
        self.entries.retain(|(k, _)| k != key);
    }
}

/// A whole lancer scene being written, section by section.
#[derive(Clone, Debug, Default)]
pub struct SceneOut {
    /// `[camera]`.
    pub camera: Option<Table>,
    /// `[film]`.
    pub film: Option<Table>,
    /// `[integrator]`.
    pub integrator: Option<Table>,
    /// `[sampler]`.
    pub sampler: Option<Table>,
    /// `[materials.NAME]`, in order.
    pub materials: Vec<(String, Table)>,
    /// `[[shapes]]`, in order.
    pub shapes: Vec<Table>,
    /// `[[lights]]`, in order.
    pub lights: Vec<Table>,
}

impl SceneOut {
    /// The TOML text, a header comment first, and the byte range of every table with its origin.
    pub fn render(&self, header: &str) -> (String, Vec<(Range<usize>, Origin)>) {
        let mut s = String::new();
        for line in header.lines() {
            let _ = writeln!(s, "# {line}");
        }
        let mut origins = Vec::new();
        let mut table = |s: &mut String, head: &str, t: &Table| {
            s.push('\n');
            let start = s.len();
            let _ = writeln!(s, "{head}");
            for (k, v) in &t.entries {
                let _ = writeln!(s, "{k} = {v}");
            }
            origins.push((start..s.len(), t.origin.clone()));
        };
        for (head, t) in [
            ("[camera]", &self.camera),
            ("[film]", &self.film),
            ("[integrator]", &self.integrator),
            ("[sampler]", &self.sampler),
        ] {
            if let Some(t) = t {
                table(&mut s, head, t);
            }
        }
        for (name, t) in &self.materials {
            table(&mut s, &format!("[materials.{}]", string(name)), t);
        }
        for t in &self.shapes {
            table(&mut s, "[[shapes]]", t);
        }
        for t in &self.lights {
            table(&mut s, "[[lights]]", t);
        }
        (s, origins)
    }
}

/// A number as TOML: the shortest text that reads back as the same `f64`.
pub fn num(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e15 {
        format!("{x:.1}")
    } else {
        format!("{x:?}")
    }
}

/// An integer as TOML.
pub fn int(x: i64) -> String {
    x.to_string()
}

/// `[a, b, c, …]`.
pub fn arr(xs: &[f64]) -> String {
    let parts: Vec<String> = xs.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(", "))
}

/// A TOML basic string, escaped.
pub fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// An inline table `{ k = v, … }` from TOML texts.
pub fn inline(entries: &[(&str, String)]) -> String {
    let parts: Vec<String> = entries.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    format!("{{ {} }}", parts.join(", "))
}

/// `to_world = { matrix = … }` value for a row-major affine 4 × 4 matrix.
pub fn matrix_step(m: &[[f64; 4]; 4]) -> String {
    let rows: Vec<String> = m.iter().map(|r| arr(r)).collect();
    inline(&[("matrix", format!("[{}]", rows.join(", ")))])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly() {
        for x in [0.0, 1.0, -2.0, 0.1, 1e-30, 3.0e20, 1.0 / 3.0, 123456.789] {
            let t = num(x);
            let v: toml::Value = toml::from_str(&format!("x = {t}")).unwrap();
            assert_eq!(v["x"].as_float(), Some(x), "{t}");
        }
    }

    #[test]
    fn strings_escape() {
        let s = string("a \"b\" \\ c\n\u{1}");
        let v: toml::Value = toml::from_str(&format!("x = {s}")).unwrap();
        assert_eq!(v["x"].as_str(), Some("a \"b\" \\ c\n\u{1}"));
    }

    #[test]
    fn tables_record_their_origins() {
        let mut out = SceneOut::default();
        let mut t = Table::new(Origin { source: 0, span: 5..9 });
        t.set("type", string("sphere"));
        t.set("radius", num(2.0));
        out.shapes.push(t);
        let (text, origins) = out.render("from x.xml");
        assert!(text.starts_with("# from x.xml\n"));
        assert_eq!(origins.len(), 1);
        assert!(text[origins[0].0.clone()].contains("radius = 2.0"));
        let v: toml::Value = toml::from_str(&text).unwrap();
        assert_eq!(v["shapes"][0]["radius"].as_float(), Some(2.0));
    }
}
