//! Reproducer files: a failing case (shrunk) with the failure it showed, as JSON.

use super::families::Case;
use crate::file_error::FileError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A reproducer file that cannot be written or read: which file or folder, and why
/// (the cause's text is part of the message, as in `io::MeshIoError`).
#[derive(Debug, thiserror::Error)]
pub enum ReproError {
    /// The reproducer folder cannot be made.
    #[error("{}: cannot create: {cause}", dir.display())]
    CreateDir { dir: PathBuf, cause: std::io::Error },
    /// The reproducer folder cannot be listed.
    #[error("{}: {cause}", dir.display())]
    ListDir { dir: PathBuf, cause: std::io::Error },
    /// A reproducer cannot be written, read or encoded.
    #[error(transparent)]
    File(#[from] crate::file_error::FileError),
    /// A file that is not a reproducer (bad JSON, a missing field, an unknown family).
    #[error("{}: line {line}, column {column}: {cause}", path.display())]
    Json {
        path: PathBuf,
        line: usize,
        column: usize,
        cause: serde_json::Error,
    },
    /// A non-finite case (rebuilt from its stream) whose family is not one.
    #[error("{}: `family`: {cause}", path.display())]
    Family {
        path: PathBuf,
        cause: serde_json::Error,
    },
    /// A non-finite case (rebuilt from its stream) whose seed is not a `u64`.
    #[error("{}: `seed` is not an unsigned integer", path.display())]
    Seed { path: PathBuf },
}

/// One reproducer: the case's data (positions, scalars, camera, TF, family, seed) and
/// the failure message it produced when it was found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reproducer {
    #[serde(flatten)]
    pub case: Case,
    pub failure: String,
}

/// Writes `r` to `dir/<family>-<seed as hex>.json`; returns the path.
pub fn write(dir: &Path, r: &Reproducer) -> Result<PathBuf, ReproError> {
    std::fs::create_dir_all(dir).map_err(|cause| ReproError::CreateDir {
        dir: dir.to_path_buf(),
        cause,
    })?;
    let path = dir.join(format!(
        "{}-{:016x}.json",
        r.case.family.name(),
        r.case.seed
    ));
    let text = match serde_json::to_string_pretty(r) {
        Ok(t) => t,
        Err(cause) => return Err(FileError::Encode { path, cause }.into()),
    };
    if let Err(cause) = std::fs::write(&path, text + "\n") {
        return Err(FileError::Write { path, cause }.into());
    }
    Ok(path)
}

/// The reproducer files (`*.json`) directly in `dir`, sorted by name.
pub fn files_in(dir: &Path) -> Result<Vec<PathBuf>, ReproError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|cause| ReproError::ListDir {
            dir: dir.to_path_buf(),
            cause,
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    Ok(files)
}

/// Reads a reproducer file.
pub fn read(path: &Path) -> Result<Reproducer, ReproError> {
    let text = std::fs::read_to_string(path).map_err(|cause| FileError::Read {
        path: path.to_path_buf(),
        cause,
    })?;
    // JSON has no NaN or Inf: a non-finite case stores them as null, and is rebuilt
    // from its family and stream seed instead.
    if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
        let has_null = v["positions"].to_string().contains("null")
            || v["scalars"].to_string().contains("null");
        if has_null {
            let family: super::families::Family = serde_json::from_value(v["family"].clone())
                .map_err(|cause| ReproError::Family {
                    path: path.to_path_buf(),
                    cause,
                })?;
            let seed = v["seed"].as_u64().ok_or_else(|| ReproError::Seed {
                path: path.to_path_buf(),
            })?;
            return Ok(Reproducer {
                case: super::families::generate_from_stream(family, seed),
                failure: v["failure"].as_str().unwrap_or_default().to_string(),
            });
        }
    }
    serde_json::from_str(&text).map_err(|cause| ReproError::Json {
        path: path.to_path_buf(),
        line: cause.line(),
        column: cause.column(),
        cause,
    })
}
