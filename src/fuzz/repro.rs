//! Reproducer files: a failing case (shrunk) with the failure it showed, as JSON.

use super::families::Case;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One reproducer: the case's data (positions, scalars, camera, TF, family, seed) and
/// the failure message it produced when it was found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reproducer {
    #[serde(flatten)]
    pub case: Case,
    pub failure: String,
}

/// Writes `r` to `dir/<family>-<seed as hex>.json`; returns the path.
pub fn write(dir: &Path, r: &Reproducer) -> anyhow::Result<PathBuf> {
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", dir.display()))?;
    let path = dir.join(format!("{}-{:016x}.json", r.case.family.name(), r.case.seed));
    let text = serde_json::to_string_pretty(r)?;
    std::fs::write(&path, text + "\n")
        .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))?;
    Ok(path)
}

/// Reads a reproducer file.
pub fn read(path: &Path) -> anyhow::Result<Reproducer> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: line {}, column {}: {e}",
            path.display(),
            e.line(),
            e.column()
        )
    })
}
