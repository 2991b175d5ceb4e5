//! Scenes written for other renderers: Mitsuba 3 XML (`mitsuba/`) and pbrt-v4 (`pbrt/`).
//!
//! An importer translates the file into lancer's own scene text (TOML), which then goes
//! through the one parser and loader that every scene takes: the same validation, the same
//! defaults, and `lancer convert` writes exactly that text. Meshes that were inline in the
//! original (pbrt `trianglemesh`, Mitsuba `serialized`) travel beside the text as
//! [`TriangleMesh`]es under virtual file names, and `convert` writes them as PLY files.
//!
//! What an importer could not map exactly is a [`Note`] with the original file, line and
//! column; `strict` turns every note into an error. Errors found in the generated text are
//! mapped back to the element of the original file they came from.

pub mod mitsuba;
pub mod pbrt;
pub mod toml_out;
pub mod xform;

use super::error::{SceneError, SpanError};
use crate::mesh::TriangleMesh;
use std::ops::Range;
use std::path::{Component, Path, PathBuf};
use toml_out::Origin;

/// The scene formats lancer reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// lancer's own TOML.
    Toml,
    /// Mitsuba 3 (or 0.6/2) XML.
    Mitsuba,
    /// pbrt-v4 (or v3) scene description.
    Pbrt,
}

impl Format {
    /// The format a file name's extension names (`.toml`, `.xml`, `.pbrt`, any case).
    pub fn from_extension(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "toml" => Some(Format::Toml),
            "xml" => Some(Format::Mitsuba),
            "pbrt" => Some(Format::Pbrt),
            _ => None,
        }
    }

    /// The format's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Toml => "lancer TOML",
            Format::Mitsuba => "Mitsuba XML",
            Format::Pbrt => "pbrt",
        }
    }

    /// A guess from the text itself, to check the extension against: XML starts with `<`,
    /// pbrt with a directive, TOML with a key or a table.
    pub fn sniff(text: &str) -> Option<Format> {
        let mut rest = text.trim_start_matches('\u{feff}');
        loop {
            rest = rest.trim_start();
            if let Some(r) = rest.strip_prefix('#') {
                rest = r.split_once('\n').map_or("", |(_, r)| r);
                continue;
            }
            break;
        }
        if rest.is_empty() {
            return None;
        }
        if rest.starts_with('<') {
            return Some(Format::Mitsuba);
        }
        if rest.starts_with('[') {
            return Some(Format::Toml);
        }
        let word: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        let after = rest[word.len()..].trim_start_matches([' ', '\t']);
        if word.chars().next().is_some_and(|c| c.is_ascii_uppercase())
            && pbrt::DIRECTIVES.contains(&word.as_str())
            && !after.starts_with('=')
        {
            return Some(Format::Pbrt);
        }
        if after.starts_with('=') || after.starts_with('.') {
            return Some(Format::Toml);
        }
        None
    }
}

/// How to import.
#[derive(Clone, Debug, Default)]
pub struct ImportOptions {
    /// Every note (approximation, ignored parameter) becomes an error.
    pub strict: bool,
    /// The folder the generated TOML is meant to live in: file names in it are written
    /// relative to this folder (default: the scene file's own folder).
    pub base: Option<PathBuf>,
}

/// A source file of an imported scene (the scene and the files it includes).
#[derive(Clone, Debug)]
pub struct Source {
    /// The file.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
}

/// Something an importer approximated, ignored or skipped.
#[derive(Clone, Debug, PartialEq)]
pub struct Note {
    /// Where in the original.
    pub origin: Origin,
    /// What lancer did instead.
    pub message: String,
}

/// An imported scene: lancer TOML text and what goes with it.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The original format.
    pub format: Format,
    /// The lancer scene text.
    pub toml: String,
    /// The original files: `sources[0]` is the scene, then its includes.
    pub sources: Vec<Source>,
    /// Byte ranges of the generated tables and the elements they came from.
    pub origins: Vec<(Range<usize>, Origin)>,
    /// What was approximated or ignored, in file order.
    pub notes: Vec<Note>,
    /// Inline meshes, by the virtual file name the TOML gives them (`NAME.ply`).
    pub meshes: Vec<(String, TriangleMesh)>,
}

impl Imported {
    /// `file:line:column` of an origin.
    pub fn location(&self, o: &Origin) -> String {
        let src = &self.sources[o.source];
        let (line, col) = line_col(&src.text, o.span.start);
        format!("{}:{line}:{col}", src.path.display())
    }

    /// A note as one line: `file:line:column: message`.
    pub fn note_line(&self, n: &Note) -> String {
        format!("{}: {}", self.location(&n.origin), n.message)
    }

    /// An error in the generated text, reported at the original element it came from (with
    /// the generated line quoted, since the original may say it differently).
    pub fn map_error(&self, e: SpanError) -> SceneError {
        let found = self
            .origins
            .iter()
            .filter(|(r, _)| r.start <= e.span.start && e.span.start < r.end.max(r.start + 1))
            .min_by_key(|(r, _)| r.end - r.start);
        let generated = {
            let s = e.span.start.min(self.toml.len());
            let a = self.toml[..s].rfind('\n').map_or(0, |i| i + 1);
            let b = self.toml[s..].find('\n').map_or(self.toml.len(), |i| s + i);
            self.toml[a..b].trim().to_string()
        };
        match found {
            Some((_, o)) => {
                let src = &self.sources[o.source];
                let message = if generated.is_empty() || generated.starts_with('[') {
                    e.message
                } else {
                    format!("{} (in lancer's terms: `{generated}`)", e.message)
                };
                SceneError::at(&src.path, &src.text, o.span.clone(), message)
            }
            None => e.in_file(self.sources[0].path.with_extension("toml (converted)"), &self.toml),
        }
    }
}

/// An importer's error at an origin, before the file's text is attached.
#[derive(Debug)]
pub(crate) struct Err {
    /// Where in the original files.
    pub origin: Origin,
    /// What was wrong and what was expected.
    pub message: String,
}

/// Results inside the importers.
pub(crate) type R<T> = Result<T, Err>;

/// Shorthand for an error at `origin`.
pub(crate) fn err<T>(origin: &Origin, message: impl Into<String>) -> R<T> {
    Err(Err {
        origin: origin.clone(),
        message: message.into(),
    })
}

/// 1-based line and column (in characters) of byte `at` in `text`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let at = (0..=at).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (
        text[..at].matches('\n').count() + 1,
        text[line_start..at].chars().count() + 1,
    )
}

/// The longest chain of includes (a file including a file including …).
pub const MAX_INCLUDE_DEPTH: usize = 32;
/// The most files one scene may consist of.
pub const MAX_INCLUDED_FILES: usize = 4096;

/// Reads the file an include names (`file`, relative to `dir`) into `sources`, refusing a
/// cycle (the file is in `chain`, the includes being read), a chain deeper than
/// [`MAX_INCLUDE_DEPTH`] and more than [`MAX_INCLUDED_FILES`] files. Returns the new source's
/// index and the file's canonical path (to push on `chain` while it is read), or the message.
pub(crate) fn read_include(
    dir: &Path,
    file: &str,
    chain: &[PathBuf],
    sources: &mut Vec<Source>,
) -> Result<(usize, PathBuf), String> {
    let path = dir.join(file);
    let canon = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
    if chain.contains(&canon) {
        let c: Vec<String> = chain.iter().chain([&canon]).map(|p| p.display().to_string()).collect();
        return Err(format!("the include makes a cycle: {}", c.join(" → ")));
    }
    if chain.len() >= MAX_INCLUDE_DEPTH {
        return Err(format!("includes nest deeper than {MAX_INCLUDE_DEPTH} files"));
    }
    if sources.len() >= MAX_INCLUDED_FILES {
        return Err(format!("the scene includes more than {MAX_INCLUDED_FILES} files"));
    }
    let text = read_text(&path).map_err(|e| format!("cannot include {file}: {}", e.message()))?;
    sources.push(Source { path, text });
    Ok((sources.len() - 1, canon))
}

/// Reads a scene's text (regular files only, UTF-8).
pub(crate) fn read_text(path: &Path) -> Result<String, SceneError> {
    let bytes = crate::files::read_regular(path).map_err(|error| SceneError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let src = String::from_utf8_lossy(e.as_bytes()).into_owned();
        SceneError::at(path, &src, valid..valid + 1, "the file is not valid UTF-8 text")
    })
}

/// Imports a Mitsuba or pbrt scene file (chosen by its extension, checked against the text).
pub fn import_file(path: &Path, opts: &ImportOptions) -> Result<Imported, SceneError> {
    let text = read_text(path)?;
    let format = check_format(path, &text)?;
    match format {
        Format::Mitsuba => mitsuba::import(path, text, opts),
        Format::Pbrt => pbrt::import(path, text, opts),
        Format::Toml => Err(SceneError::at(
            path,
            &text,
            0..0,
            "this is a lancer TOML scene: it needs no import",
        )),
    }
}

/// Loads a scene file of any format lancer reads: TOML directly, `.xml` and `.pbrt` through
/// their importer (returned too, for its notes). Errors in the generated text are reported at
/// the original file's element.
pub fn load_any(
    path: &Path,
    opts: &super::LoadOptions,
    import: &ImportOptions,
) -> Result<(super::Scene, Option<Imported>), SceneError> {
    match Format::from_extension(path) {
        Some(Format::Mitsuba) | Some(Format::Pbrt) => {
            let mut imp = import_file(path, import)?;
            let meshes = std::mem::take(&mut imp.meshes);
            let scene = super::load::load_imported(&imp.toml, path, meshes, opts).map_err(|e| imp.map_error(e))?;
            Ok((scene, Some(imp)))
        }
        _ => Ok((super::load_file_with(path, opts)?, None)),
    }
}

/// The format of `path`: its extension's, refused when the text plainly is another format.
pub fn check_format(path: &Path, text: &str) -> Result<Format, SceneError> {
    let Some(by_name) = Format::from_extension(path) else {
        let msg = match Format::sniff(text) {
            Some(f) => format!(
                "unknown scene file extension (expected .toml, .xml or .pbrt); the text looks like {}",
                f.name()
            ),
            None => "unknown scene file extension: expected .toml (lancer), .xml (Mitsuba) or .pbrt (pbrt)".into(),
        };
        return Err(SceneError::at(path, text, 0..0, msg));
    };
    match Format::sniff(text) {
        Some(by_text) if by_text != by_name => Err(SceneError::at(
            path,
            text,
            0..0,
            format!(
                "the file is named as {} but its text looks like {}",
                by_name.name(),
                by_text.name()
            ),
        )),
        _ => Ok(by_name),
    }
}

/// The linear sRGB colour of a tabulated reflectance spectrum (its CIE XYZ under D65, as
/// lancer's RGB → spectrum upsampling inverts), clamped to [0, 1]; `None` for a table that is
/// not one (unequal lengths, wavelengths not increasing, values not finite).
pub(crate) fn reflectance_rgb(wavelengths: &[f64], values: &[f64]) -> Option<[f64; 3]> {
    let t = crate::spectrum::metals::IndexTable::new(
        wavelengths.iter().map(|&w| w as f32).collect(),
        values.iter().map(|&v| v as f32).collect(),
    )
    .ok()?;
    Some(t.rgb().map(|c| (c as f64).clamp(0.0, 1.0)))
}

/// The text of a file name for the generated TOML: `file` (as the original wrote it,
/// relative to `scene_dir`) made relative to `base` when the two folders differ.
pub fn relative_to(scene_dir: &Path, file: &str, base: Option<&Path>) -> String {
    let p = Path::new(file);
    let Some(base) = base else {
        return file.to_string();
    };
    let full = if p.is_absolute() {
        p.to_path_buf()
    } else {
        scene_dir.join(p)
    };
    let abs = |q: &Path| -> PathBuf {
        let q = if q.is_absolute() {
            q.to_path_buf()
        } else {
            std::env::current_dir().unwrap_or_default().join(q)
        };
        let mut out = PathBuf::new();
        for c in q.components() {
            match c {
                Component::ParentDir => {
                    out.pop();
                }
                Component::CurDir => {}
                c => out.push(c),
            }
        }
        out
    };
    let (full, base) = (abs(&full), abs(base));
    if abs(scene_dir) == base && !p.is_absolute() {
        return file.to_string();
    }
    let fc: Vec<_> = full.components().collect();
    let bc: Vec<_> = base.components().collect();
    let common = fc.iter().zip(&bc).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return full.display().to_string();
    }
    let mut rel = PathBuf::new();
    for _ in common..bc.len() {
        rel.push("..");
    }
    for c in &fc[common..] {
        rel.push(c);
    }
    rel.to_string_lossy().replace('\\', "/")
}

/// Collects notes and applies `strict`.
#[derive(Debug, Default)]
pub(crate) struct Notes {
    pub(crate) strict: bool,
    pub(crate) list: Vec<Note>,
}

impl Notes {
    /// Records that something was approximated or ignored at `origin`.
    pub(crate) fn note(&mut self, origin: Origin, message: impl Into<String>) {
        self.list.push(Note {
            origin,
            message: message.into(),
        });
    }

    /// With `strict`, the first note as an error.
    pub(crate) fn check_strict(&self, sources: &[Source]) -> Result<(), SceneError> {
        if let (true, Some(n)) = (self.strict, self.list.first()) {
            let src = &sources[n.origin.source];
            return Err(SceneError::at(
                &src.path,
                &src.text,
                n.origin.span.clone(),
                format!("{} (--strict: lancer cannot render this exactly)", n.message),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension_and_text() {
        assert_eq!(Format::from_extension(Path::new("a/b.XML")), Some(Format::Mitsuba));
        assert_eq!(Format::from_extension(Path::new("b.pbrt")), Some(Format::Pbrt));
        assert_eq!(Format::sniff("<?xml version='1.0'?>\n<scene/>"), Some(Format::Mitsuba));
        assert_eq!(Format::sniff("# c\nLookAt 0 0 0  0 0 1  0 1 0\n"), Some(Format::Pbrt));
        assert_eq!(Format::sniff("[camera]\ntype = \"perspective\""), Some(Format::Toml));
        assert_eq!(Format::sniff("# only\n"), None);
        let e = check_format(Path::new("x.pbrt"), "<scene version='3.0.0'/>").unwrap_err();
        assert!(e.to_string().contains("looks like Mitsuba XML"), "{e}");
        let e = check_format(Path::new("x.obj"), "v 0 0 0").unwrap_err();
        assert!(e.to_string().contains("unknown scene file extension"), "{e}");
    }

    #[test]
    fn relative_paths_follow_the_output_folder() {
        assert_eq!(relative_to(Path::new("/s"), "m/a.ply", None), "m/a.ply");
        assert_eq!(
            relative_to(Path::new("/s"), "m/a.ply", Some(Path::new("/s"))),
            "m/a.ply"
        );
        assert_eq!(
            relative_to(Path::new("/s/x"), "m/a.ply", Some(Path::new("/s/y"))),
            "../x/m/a.ply"
        );
        assert_eq!(
            relative_to(Path::new("/s"), "/abs/a.ply", Some(Path::new("/t"))),
            "../abs/a.ply"
        );
    }
}
