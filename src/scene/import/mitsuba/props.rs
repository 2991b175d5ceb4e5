//! The properties of one Mitsuba plugin element (`<float name=… value=…/>` and friends),
//! read by name with defaults; what was never read is reported as ignored.

use super::{err, Elem, R};
use crate::scene::import::toml_out::Origin;
use crate::scene::import::Notes;
use std::cell::Cell;

/// Tags that give a plugin a named value.
const VALUE_TAGS: [&str; 12] = [
    "float",
    "integer",
    "boolean",
    "string",
    "rgb",
    "srgb",
    "spectrum",
    "point",
    "vector",
    "transform",
    "color",
    "animation",
];

/// Tags of nested plugins.
pub(crate) const OBJECT_TAGS: [&str; 11] = [
    "bsdf", "texture", "emitter", "shape", "sensor", "film", "sampler", "rfilter", "medium", "phase", "volume",
];

/// A plugin element and its properties.
pub(crate) struct Props<'a> {
    /// The element itself.
    pub e: &'a Elem,
    /// Named values (and named nested textures or refs), with whether they were read.
    items: Vec<(String, &'a Elem, Cell<bool>)>,
    /// Nested plugins without a `name` (and `<ref>`s without one), in order.
    pub nested: Vec<&'a Elem>,
}

/// Mitsuba 0.x names are camelCase (`toWorld`, `intIOR`); 2.x and 3 use snake_case.
pub(crate) fn snake(name: &str) -> String {
    let mut out = String::new();
    let mut prev_lower = false;
    for c in name.chars() {
        if c.is_ascii_uppercase() {
            if prev_lower {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
            prev_lower = false;
        } else {
            out.push(c);
            prev_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
        }
    }
    out
}

impl<'a> Props<'a> {
    /// Sorts the children of `e` into named values and nested plugins.
    pub fn new(e: &'a Elem, major: u32) -> R<Self> {
        let mut items: Vec<(String, &'a Elem, Cell<bool>)> = Vec::new();
        let mut nested = Vec::new();
        for c in &e.children {
            let name = c.attr("name");
            let is_value = VALUE_TAGS.contains(&c.tag.as_str());
            let is_object = OBJECT_TAGS.contains(&c.tag.as_str()) || c.tag == "ref";
            // A nested plugin may carry a `name` (exporters write `<film name="film">`,
            // `<ref id="m" name="bsdf"/>`): textures and refs are then also named values
            // (`reflectance`), every other plugin stays a nested plugin.
            if is_object && name.is_some() && c.tag != "texture" {
                nested.push(c);
                if c.tag != "ref" {
                    continue;
                }
            }
            match (is_value, is_object, name) {
                (true, _, None) => return err(&c.origin, format!("<{}> needs a `name`", c.tag)),
                (true, _, Some(n)) | (_, true, Some(n)) => {
                    let n = if major < 2 { snake(n) } else { n.to_string() };
                    if items.iter().any(|(k, _, _)| *k == n) {
                        return err(&c.origin, format!("the property `{n}` is given twice"));
                    }
                    items.push((n, c, Cell::new(false)));
                }
                (false, true, None) => nested.push(c),
                _ => {
                    return err(
                        &c.origin,
                        format!(
                            "unexpected <{}> inside <{} type=\"{}\">",
                            c.tag,
                            e.tag,
                            e.attr("type").unwrap_or("")
                        ),
                    )
                }
            }
        }
        Ok(Self { e, items, nested })
    }

    /// Where the element is.
    pub fn origin(&self) -> &Origin {
        &self.e.origin
    }

    /// The plugin type (`type` attribute).
    pub fn kind(&self) -> &str {
        self.e.attr("type").unwrap_or("")
    }

    /// The element of property `name`, marked as read.
    pub fn get(&self, name: &str) -> Option<&'a Elem> {
        self.items.iter().find(|(k, _, _)| k == name).map(|(_, e, used)| {
            used.set(true);
            *e
        })
    }

    /// Whether property `name` is given (without marking it read).
    pub fn has(&self, name: &str) -> bool {
        self.items.iter().any(|(k, _, _)| k == name)
    }

    /// A number (`<float>` or `<integer>`), or `default`.
    pub fn float(&self, name: &str, default: f64) -> R<f64> {
        Ok(self.float_opt(name)?.unwrap_or(default))
    }

    /// A number, if given.
    pub fn float_opt(&self, name: &str) -> R<Option<f64>> {
        let Some(e) = self.get(name) else { return Ok(None) };
        match e.tag.as_str() {
            "float" | "integer" => value_f64(e).map(Some),
            t => err(&e.origin, format!("`{name}` must be a <float>, found <{t}>")),
        }
    }

    /// An integer, or `default`.
    pub fn int(&self, name: &str, default: i64) -> R<i64> {
        let Some(e) = self.get(name) else { return Ok(default) };
        let v = value(e)?;
        match (e.tag.as_str(), v.trim().parse::<i64>()) {
            ("integer", Ok(i)) => Ok(i),
            ("float", _) => match v.trim().parse::<f64>() {
                Ok(f) if f == f.trunc() && f.abs() < 9e15 => Ok(f as i64),
                _ => err(&e.origin, format!("`{name}` must be an integer, found \"{v}\"")),
            },
            _ => err(&e.origin, format!("`{name}` must be an <integer>, found \"{v}\"")),
        }
    }

    /// A boolean, or `default`.
    pub fn bool(&self, name: &str, default: bool) -> R<bool> {
        let Some(e) = self.get(name) else { return Ok(default) };
        match value(e)?.trim() {
            "true" | "True" | "1" => Ok(true),
            "false" | "False" | "0" => Ok(false),
            v => err(&e.origin, format!("`{name}` must be true or false, found \"{v}\"")),
        }
    }

    /// A string, if given.
    pub fn string(&self, name: &str) -> R<Option<(String, &'a Elem)>> {
        let Some(e) = self.get(name) else { return Ok(None) };
        Ok(Some((value(e)?.to_string(), e)))
    }

    /// A point or vector (`x`/`y`/`z` attributes or `value="x, y, z"`), if given.
    pub fn point(&self, name: &str) -> R<Option<[f64; 3]>> {
        let Some(e) = self.get(name) else { return Ok(None) };
        xyz(e, 0.0).map(Some)
    }

    /// Notes every property that was never read, as ignored.
    pub fn finish(&self, notes: &mut Notes) {
        for (k, e, used) in &self.items {
            // A named <ref> is also a nested plugin, used as such.
            if !used.get() && e.tag != "ref" {
                notes.note(
                    e.origin.clone(),
                    format!(
                        "`{k}` of <{} type=\"{}\"> is not used by lancer and was ignored",
                        self.e.tag,
                        self.kind()
                    ),
                );
            }
        }
    }
}

/// The `value` attribute.
pub(crate) fn value(e: &Elem) -> R<&str> {
    match e.attr("value") {
        Some(v) => Ok(v),
        None => err(&e.origin, format!("<{}> needs a `value`", e.tag)),
    }
}

/// The `value` attribute as a number.
pub(crate) fn value_f64(e: &Elem) -> R<f64> {
    let v = value(e)?;
    parse_f64(v.trim(), &e.origin)
}

/// A finite number.
pub(crate) fn parse_f64(v: &str, o: &Origin) -> R<f64> {
    match v.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => err(o, format!("expected a finite number, found \"{v}\"")),
    }
}

/// Numbers separated by commas and/or spaces.
pub(crate) fn numbers(v: &str, o: &Origin) -> R<Vec<f64>> {
    v.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|s| parse_f64(s, o))
        .collect()
}

/// Three numbers from `x`, `y`, `z` attributes (missing ones are `default`) or from `value`
/// (one number for all three, or three).
pub(crate) fn xyz(e: &Elem, default: f64) -> R<[f64; 3]> {
    if let Some(v) = e.attr("value") {
        let n = numbers(v, &e.origin)?;
        return match n.as_slice() {
            [a] => Ok([*a; 3]),
            [a, b, c] => Ok([*a, *b, *c]),
            _ => err(&e.origin, format!("expected one or three numbers, found \"{v}\"")),
        };
    }
    let mut out = [default; 3];
    for (i, k) in ["x", "y", "z"].iter().enumerate() {
        if let Some(v) = e.attr(k) {
            out[i] = parse_f64(v.trim(), &e.origin)?;
        }
    }
    Ok(out)
}

/// A comma-separated triple attribute (`origin="0, 0, 5"`).
pub(crate) fn triple(e: &Elem, attr: &str) -> R<Option<[f64; 3]>> {
    let Some(v) = e.attr(attr) else { return Ok(None) };
    match numbers(v, &e.origin)?.as_slice() {
        [a, b, c] => Ok(Some([*a, *b, *c])),
        _ => err(&e.origin, format!("`{attr}` needs three numbers, found \"{v}\"")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camel_case_names_become_snake_case() {
        assert_eq!(snake("toWorld"), "to_world");
        assert_eq!(snake("intIOR"), "int_ior");
        assert_eq!(snake("sampleCount"), "sample_count");
        assert_eq!(snake("max_depth"), "max_depth");
        assert_eq!(snake("fov"), "fov");
    }
}
