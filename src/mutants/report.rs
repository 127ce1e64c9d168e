//! `mutants.json`: the run's catalogue counts, settings and every outcome.

use super::error::MutantsError;
use super::runner::Outcome;
use std::path::{Path, PathBuf};

/// Writes `out`/mutants.json and returns its path.
pub fn write_report(
    out: &Path,
    seconds: f64,
    valid: usize,
    invalid: usize,
    quick: bool,
    seed: u64,
    results: &[Outcome],
) -> Result<PathBuf, MutantsError> {
    let doc = serde_json::json!({
        "seconds": seconds,
        "catalogue": { "valid": valid, "invalid": invalid },
        "run": results.len(),
        "quick": quick,
        "seed": seed,
        "mutants": results,
    });
    let path = out.join("mutants.json");
    std::fs::write(&path, serde_json::to_string_pretty(&doc)?)?;
    Ok(path)
}
