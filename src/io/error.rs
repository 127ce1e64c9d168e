//! The mesh readers' and writers' error: which file (or spec), where in it, and what
//! was expected (DESIGN.md "Errors"). A leaf: every reader builds these.
//!
//! The messages carry their cause's text themselves (`cannot read: No such file…`)
//! rather than as a `source()`, so `{e}` and the CLI's alternate `{e:#}` print the same
//! one line they printed before the error was typed.

use std::fmt;

/// Where in a file a problem is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// The file as a whole (or an element the message names).
    File,
    /// A text line, 1-based.
    Line(usize),
    /// A byte offset of a binary file.
    Byte(usize),
}

#[derive(Debug, thiserror::Error)]
pub enum MeshIoError {
    /// The file cannot be read or written.
    #[error(transparent)]
    File(#[from] crate::file_error::FileError),
    /// The content is not what its format says (or names something out of range).
    #[error("{file}{place}: {message}")]
    Format {
        file: String,
        place: PlaceText,
        message: String,
    },
    /// The data parse but do not make a valid mesh (`TetMesh::new`'s checks).
    #[error("{what}: {cause}")]
    Mesh {
        what: String,
        cause: ptkit_reference::MeshError,
    },
    /// A spec or parameter that names no mesh (unknown built-in, format, data set).
    #[error("{0}")]
    Spec(String),
}

/// [`Place`] as the messages print it after the file name: `:LINE`, `: byte N`, or
/// nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlaceText(pub Place);

impl fmt::Display for PlaceText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Place::File => Ok(()),
            Place::Line(l) => write!(f, ":{l}"),
            Place::Byte(b) => write!(f, ": byte {b}"),
        }
    }
}

pub type Result<T, E = MeshIoError> = std::result::Result<T, E>;

impl MeshIoError {
    fn format(file: impl fmt::Display, place: Place, message: impl fmt::Display) -> Self {
        MeshIoError::Format {
            file: file.to_string(),
            place: PlaceText(place),
            message: message.to_string(),
        }
    }

    /// A problem at a text line of `file`.
    pub fn at_line(file: impl fmt::Display, line: usize, message: impl fmt::Display) -> Self {
        Self::format(file, Place::Line(line), message)
    }

    /// A problem at a byte offset of `file`.
    pub fn at_byte(file: impl fmt::Display, byte: usize, message: impl fmt::Display) -> Self {
        Self::format(file, Place::Byte(byte), message)
    }

    /// A problem with `file` (or an element of it that the message names).
    pub fn in_file(file: impl fmt::Display, message: impl fmt::Display) -> Self {
        Self::format(file, Place::File, message)
    }

    /// Where the problem is, for a format error.
    pub fn place(&self) -> Option<Place> {
        match self {
            MeshIoError::Format { place, .. } => Some(place.0),
            _ => None,
        }
    }
}
