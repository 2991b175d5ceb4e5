//! Mitsuba 3 XML scenes (and 0.6/2.x ones where they mean the same): the document is read with
//! `roxmltree` into an owned tree with `<include>`s expanded (cycles and depth checked) and
//! `$name` parameters substituted from `<default>`s, then `objects.rs` maps each plugin to
//! lancer's scene tables.
//!
//! Reference: the Mitsuba 3 documentation, "Scene format" and the plugin reference
//! (<https://mitsuba.readthedocs.io/en/stable/src/key_topics/scene_format.html>).

mod objects;
mod props;

use super::toml_out::Origin;
use super::{ImportOptions, Imported, Notes, Source};
use crate::scene::SceneError;
use std::path::{Path, PathBuf};

/// The most XML nodes one file may have (a 100 MB file of tiny elements stays well below).
const MAX_NODES: u32 = 50_000_000;

/// An XML element, owned, with the file and byte range it came from.
#[derive(Clone, Debug)]
pub(crate) struct Elem {
    /// The tag name.
    pub tag: String,
    /// Attributes in order, `$name` parameters already substituted.
    pub attrs: Vec<(String, String)>,
    /// Child elements in order (includes expanded).
    pub children: Vec<Elem>,
    /// Where it is.
    pub origin: Origin,
}

impl Elem {
    /// The value of attribute `name`.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }
}

pub(crate) use super::{err, R};

/// Reads the files: the scene and, recursively, what it includes.
struct Reader {
    sources: Vec<Source>,
    /// `<default name value>`s, in the order met.
    defaults: Vec<(String, String)>,
    /// Major version from `<scene version>`: 0 for 0.x files (camelCase names).
    major: u32,
    /// The folder relative paths are resolved against (the main scene's).
    dir: PathBuf,
}

/// Imports a Mitsuba XML scene whose text has been read.
pub fn import(path: &Path, text: String, opts: &ImportOptions) -> Result<Imported, SceneError> {
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut reader = Reader {
        sources: vec![Source {
            path: path.to_path_buf(),
            text,
        }],
        defaults: Vec::new(),
        major: 3,
        dir: dir.clone(),
    };
    let mut stack = vec![canonical(path)];
    let root = reader.read(0, &mut stack, true);
    let mut notes = Notes {
        strict: opts.strict,
        list: Vec::new(),
    };
    let converted = root.and_then(|root| {
        let mut conv = objects::Converter::new(&dir, opts.base.as_deref(), &mut notes, reader.major);
        conv.scene(&root)?;
        Ok(conv.finish())
    });
    let sources = reader.sources;
    let (out, meshes) = match converted {
        Ok(v) => v,
        Err(e) => {
            let src = &sources[e.origin.source];
            return Err(SceneError::at(&src.path, &src.text, e.origin.span, e.message));
        }
    };
    notes.check_strict(&sources)?;
    let header = format!(
        "Converted by lancer {} from the Mitsuba scene {}",
        env!("CARGO_PKG_VERSION"),
        path.display()
    );
    let (toml, origins) = out.render(&header);
    Ok(Imported {
        format: super::Format::Mitsuba,
        toml,
        sources,
        origins,
        notes: notes.list,
        meshes,
    })
}

fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

impl Reader {
    /// Parses source `index` and returns its `<scene>` element with includes expanded.
    fn read(&mut self, index: usize, stack: &mut Vec<PathBuf>, main: bool) -> R<Elem> {
        let text = self.sources[index].text.clone();
        let whole = Origin {
            source: index,
            span: 0..0,
        };
        let opts = roxmltree::ParsingOptions {
            allow_dtd: false,
            nodes_limit: MAX_NODES,
            ..Default::default()
        };
        let doc = match roxmltree::Document::parse_with_options(&text, opts) {
            Ok(d) => d,
            Err(e) => {
                let p = e.pos();
                let at = byte_at(&text, p.row as usize, p.col as usize);
                let message = match e {
                    roxmltree::Error::DtdDetected => "DTDs (<!DOCTYPE>) are not allowed in scene files".to_string(),
                    e => format!("invalid XML: {e}"),
                };
                return err(
                    &Origin {
                        source: index,
                        span: at..at + 1,
                    },
                    message,
                );
            }
        };
        let root = doc.root_element();
        let origin = Origin {
            source: index,
            span: root.range(),
        };
        if root.tag_name().name() != "scene" {
            return err(
                &origin,
                format!("expected a <scene> root element, found <{}>", root.tag_name().name()),
            );
        }
        if main {
            match root.attribute("version") {
                Some(v) => match v.split('.').next().and_then(|m| m.trim().parse::<u32>().ok()) {
                    Some(m) => self.major = m,
                    None => {
                        return err(
                            &origin,
                            format!("<scene version=\"{v}\">: expected a version such as 3.0.0"),
                        )
                    }
                },
                None => {
                    return err(
                        &whole,
                        "the <scene> element has no `version` (Mitsuba 3 files say version=\"3.0.0\")",
                    )
                }
            }
        }
        self.element(root, index, stack)
    }

    /// Converts a node, expanding `<include>` and recording `<default>`.
    fn element(&mut self, node: roxmltree::Node, index: usize, stack: &mut Vec<PathBuf>) -> R<Elem> {
        let origin = Origin {
            source: index,
            span: node.range(),
        };
        let mut attrs = Vec::new();
        for a in node.attributes() {
            let v = if a.name() == "name" && node.tag_name().name() == "default" {
                a.value().to_string()
            } else {
                self.substitute(a.value(), &origin)?
            };
            attrs.push((a.name().to_string(), v));
        }
        let mut children = Vec::new();
        for child in node.children().filter(|n| n.is_element()) {
            match child.tag_name().name() {
                "default" => {
                    let o = Origin {
                        source: index,
                        span: child.range(),
                    };
                    let (Some(name), Some(value)) = (child.attribute("name"), child.attribute("value")) else {
                        return err(&o, "<default> needs `name` and `value`");
                    };
                    // A default given earlier (or on the command line) wins, as in Mitsuba.
                    if !self.defaults.iter().any(|(k, _)| k == name) {
                        let value = self.substitute(value, &o)?;
                        self.defaults.push((name.to_string(), value));
                    }
                }
                "include" => {
                    let o = Origin {
                        source: index,
                        span: child.range(),
                    };
                    let Some(file) = child.attribute("filename") else {
                        return err(&o, "<include> needs a `filename`");
                    };
                    let file = self.substitute(file, &o)?;
                    let included = self.include(&file, &o, stack)?;
                    children.extend(included.children);
                }
                _ => children.push(self.element(child, index, stack)?),
            }
        }
        Ok(Elem {
            tag: node.tag_name().name().to_string(),
            attrs,
            children,
            origin,
        })
    }

    /// Reads an included file, refusing cycles, deep chains and too many files.
    fn include(&mut self, file: &str, o: &Origin, stack: &mut Vec<PathBuf>) -> R<Elem> {
        let (index, canon) = match super::read_include(&self.dir, file, stack, &mut self.sources) {
            Ok(v) => v,
            Err(m) => return err(o, m),
        };
        stack.push(canon);
        let r = self.read(index, stack, false);
        stack.pop();
        r
    }

    /// Replaces `$name` (and `${name}`) by the value of `<default name>`.
    fn substitute(&self, v: &str, o: &Origin) -> R<String> {
        if !v.contains('$') {
            return Ok(v.to_string());
        }
        let mut out = String::new();
        let mut rest = v;
        while let Some(i) = rest.find('$') {
            out.push_str(&rest[..i]);
            let after = &rest[i + 1..];
            let (name, tail) = if let Some(b) = after.strip_prefix('{') {
                match b.find('}') {
                    Some(j) => (&b[..j], &b[j + 1..]),
                    None => return err(o, format!("unclosed `${{` in \"{v}\"")),
                }
            } else {
                let n = after
                    .char_indices()
                    .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_'))
                    .map_or(after.len(), |(j, _)| j);
                (&after[..n], &after[n..])
            };
            if name.is_empty() {
                return err(o, format!("a `$` without a parameter name in \"{v}\""));
            }
            match self.defaults.iter().find(|(k, _)| k == name) {
                Some((_, value)) => out.push_str(value),
                None => {
                    return err(
                        o,
                        format!("the parameter ${name} has no <default name=\"{name}\" …> before it"),
                    )
                }
            }
            rest = tail;
        }
        out.push_str(rest);
        Ok(out)
    }
}

/// The byte offset of 1-based `row`, `col` (characters) in `text`.
fn byte_at(text: &str, row: usize, col: usize) -> usize {
    let mut start = 0;
    for _ in 1..row.max(1) {
        match text[start..].find('\n') {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    text[start..]
        .char_indices()
        .nth(col.saturating_sub(1))
        .map_or(text.len(), |(i, _)| start + i)
}
