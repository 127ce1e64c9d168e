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
    let path = dir.join(format!(
        "{}-{:016x}.json",
        r.case.family.name(),
        r.case.seed
    ));
    let text = serde_json::to_string_pretty(r)?;
    std::fs::write(&path, text + "\n")
        .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))?;
    Ok(path)
}

/// The reproducer files (`*.json`) directly in `dir`, sorted by name.
pub fn files_in(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    Ok(files)
}

/// Reads a reproducer file.
pub fn read(path: &Path) -> anyhow::Result<Reproducer> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    // JSON has no NaN or Inf: a non-finite case stores them as null, and is rebuilt
    // from its family and stream seed instead.
    if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
        let has_null = v["positions"].to_string().contains("null")
            || v["scalars"].to_string().contains("null");
        if has_null {
            let family: super::families::Family = serde_json::from_value(v["family"].clone())?;
            let seed = v["seed"].as_u64().ok_or_else(|| {
                anyhow::anyhow!("{}: `seed` is not an unsigned integer", path.display())
            })?;
            return Ok(Reproducer {
                case: super::families::generate_from_stream(family, seed),
                failure: v["failure"].as_str().unwrap_or_default().to_string(),
            });
        }
    }
    serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: line {}, column {}: {e}",
            path.display(),
            e.line(),
            e.column()
        )
    })
}
