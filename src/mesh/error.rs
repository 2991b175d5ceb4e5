//! The one error type of mesh loading. Every message starts with the file, then the element
//! when there is one (`face 12`, `vertex 7`, `accessor 3`, `line 40`), then what was expected.

use std::fmt;

/// Why a mesh could not be loaded or validated.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file (or a file it refers to: an MTL library, a glTF buffer) could not be read.
    /// (The I/O error is part of the message, not a `source`, so that chains print it once.)
    #[error("{file}: cannot read the file: {error}")]
    Io {
        /// The file that could not be read, as given.
        file: String,
        /// The underlying I/O error.
        error: std::io::Error,
    },
    /// The extension is not one of `.obj`, `.ply`, `.gltf`, `.glb`.
    #[error("{file}: unknown mesh format (expected the extension .obj, .ply, .gltf or .glb)")]
    UnknownFormat {
        /// The file, as given.
        file: String,
    },
    /// The content is malformed or unsupported.
    #[error("{file}: {}{message}", Element(.element))]
    Invalid {
        /// The file, as given.
        file: String,
        /// Where in the file, when known: `line 40`, `vertex 7`, `accessor 3`, …
        element: Option<String>,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("{file}: {element}: vertex index {index} out of range ({scope} has {vertex_count} vertices)")]
    IndexOutOfRange {
        /// The file, as given.
        file: String,
        /// The face or triangle: `face 12`, `line 40`, `mesh 0 primitive 1 triangle 3`.
        element: String,
        /// The offending index (as stored in the file: OBJ indices count from 1).
        index: i64,
        /// How many vertices there are.
        vertex_count: usize,
        /// What holds the vertices: "the file", "the primitive", "the mesh".
        scope: &'static str,
    },
    /// A vertex position (or texture coordinate) is NaN or infinite.
    #[error("{file}: vertex {vertex}: {what} {value:?} is not finite")]
    NonFinite {
        /// The file, as given.
        file: String,
        /// Index of the vertex, counting from 0.
        vertex: usize,
        /// "position" or "texture coordinate".
        what: &'static str,
        /// The offending value.
        value: Vec<f32>,
    },
    /// The mesh is larger than its indices can address (a format limit, which no option
    /// raises); checked before allocating where the format declares its sizes up front.
    #[error("{file}: {what} ({count}) exceeds the format limit of {limit} (indices are 32-bit; no option raises it)")]
    TooLarge {
        /// The file, as given.
        file: String,
        /// What is too large: "triangles", "vertices".
        what: &'static str,
        /// How many the file has (or declares).
        count: u64,
        /// The largest accepted count.
        limit: u64,
    },
    /// The loader's caller refused the declared size before it was allocated (a scene's
    /// triangle limit or memory budget), saying which limit and how to raise it.
    #[error("{file}: {message}")]
    Refused {
        /// The file, as given.
        file: String,
        /// Which limit, the value found, and the option that raises it.
        message: String,
    },
}

impl MeshError {
    /// A malformed-content error with an element.
    pub(crate) fn at(file: &str, element: impl Into<String>, message: impl Into<String>) -> Self {
        MeshError::Invalid {
            file: file.to_string(),
            element: Some(element.into()),
            message: message.into(),
        }
    }

    /// A malformed-content error about the file as a whole.
    pub(crate) fn whole(file: &str, message: impl Into<String>) -> Self {
        MeshError::Invalid {
            file: file.to_string(),
            element: None,
            message: message.into(),
        }
    }

    /// An I/O error on `file`.
    pub(crate) fn io(file: &str, error: std::io::Error) -> Self {
        MeshError::Io {
            file: file.to_string(),
            error,
        }
    }
}

/// Formats `Some(element)` as `"element: "` and `None` as nothing.
struct Element<'a>(&'a Option<String>);

impl fmt::Display for Element<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(e) => write!(f, "{e}: "),
            None => Ok(()),
        }
    }
}
