//! A file that cannot be read, written or encoded: the one error every module's error
//! type wraps for it (transparently), so such messages read alike everywhere and are
//! written once. A leaf.
//!
//! As in `io::MeshIoError`, the cause's text is part of the message rather than a
//! `source()`, so `{e}` and the CLI's alternate `{e:#}` print the same one line.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("{}: cannot read: {cause}", path.display())]
    Read {
        path: PathBuf,
        cause: std::io::Error,
    },
    #[error("{}: cannot write: {cause}", path.display())]
    Write {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// What was to be written cannot be turned into JSON.
    #[error("{}: cannot encode as JSON: {cause}", path.display())]
    Encode {
        path: PathBuf,
        cause: serde_json::Error,
    },
}
