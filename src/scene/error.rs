//! Scene errors that say what went wrong and where: file, line, column, and the source line.

use std::ops::Range;
use std::path::PathBuf;

/// A problem with a scene, found while reading, parsing or loading it.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read. (The OS error is part of the message, not a `source`:
    /// `{:#}` chains would print it twice.)
    #[error("cannot read {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        error: std::io::Error,
    },
    /// Invalid text or value at a known place.
    #[error("{path}:{line}:{column}: {message}\n{excerpt}")]
    At {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters).
        column: usize,
        /// What was wrong and what was expected.
        message: String,
        /// The source line with a caret under the problem.
        excerpt: String,
    },
}

impl SceneError {
    /// An error at byte range `span` of `src`, read from `path`.
    pub fn at(path: impl Into<PathBuf>, src: &str, span: Range<usize>, message: impl Into<String>) -> Self {
        let start = span.start.min(src.len());
        let start = (0..=start).rev().find(|&i| src.is_char_boundary(i)).unwrap_or(0);
        let line_start = src[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = src[start..].find('\n').map_or(src.len(), |i| start + i);
        let line = src[..start].matches('\n').count() + 1;
        let column = src[line_start..start].chars().count() + 1;
        let text = src[line_start..line_end].trim_end_matches('\r');
        let end = span.end.clamp(start, line_end);
        let width = src.get(start..end).map_or(1, |s| s.chars().count()).max(1);
        let gutter = line.to_string().len();
        let excerpt = format!(
            "{:gutter$} |\n{line} | {text}\n{:gutter$} | {}{}",
            "",
            "",
            " ".repeat(column - 1),
            "^".repeat(width.min(text.chars().count().saturating_sub(column - 1).max(1)))
        );
        SceneError::At {
            path: path.into(),
            line,
            column,
            message: message.into(),
            excerpt,
        }
    }

    /// The 1-based line of the error, when it has one.
    pub fn line(&self) -> Option<usize> {
        match self {
            SceneError::At { line, .. } => Some(*line),
            SceneError::Io { .. } => None,
        }
    }

    /// The message without location.
    pub fn message(&self) -> String {
        match self {
            SceneError::At { message, .. } => message.clone(),
            SceneError::Io { error, .. } => error.to_string(),
        }
    }
}

/// An error with a byte span, before the file name is attached.
#[derive(Clone, Debug, PartialEq)]
pub struct SpanError {
    /// Byte range in the source.
    pub span: Range<usize>,
    /// Message.
    pub message: String,
}

impl SpanError {
    /// A new error at `span`.
    pub fn new(span: Range<usize>, message: impl Into<String>) -> Self {
        Self {
            span,
            message: message.into(),
        }
    }

    /// Converts a TOML error, using `fallback` when it carries no span.
    pub fn from_toml(e: toml::de::Error, fallback: Range<usize>) -> Self {
        Self {
            span: e.span().unwrap_or(fallback),
            message: e.message().trim_end().to_string(),
        }
    }

    /// Attaches the file.
    pub fn in_file(self, path: impl Into<PathBuf>, src: &str) -> SceneError {
        SceneError::at(path, src, self.span, self.message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_from_span() {
        let src = "a = 1\nradus = 2\n";
        let e = SceneError::at("s.toml", src, 6..11, "unknown field `radus`");
        let text = e.to_string();
        assert_eq!(e.line(), Some(2));
        assert!(text.starts_with("s.toml:2:1: unknown field `radus`"), "{text}");
        assert!(text.contains("2 | radus = 2") && text.contains("^^^^^"), "{text}");
    }
}
