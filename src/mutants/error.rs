//! `ptkit mutants`' error: the shaders or the classification cannot be read, or the
//! unmutated shaders do not pass the gate, so no mutant's verdict would mean anything
//! (leaf).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum MutantsError {
    /// `--shaders DIR` does not hold a valid shader set.
    #[error(transparent)]
    Shaders(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Io(#[from] std::io::Error),
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// DIR's `mutants-equivalent.json` does not parse.
    #[error("{}: {cause}", path.display())]
    Classification {
        path: PathBuf,
        cause: serde_json::Error,
    },
    #[error("the unmutated shaders fail the {stage} corpus ({failure}): the gate itself fails, so no mutant's verdict would mean anything")]
    BaselineFails {
        stage: &'static str,
        failure: String,
    },
    #[error("the unmutated shaders give no {stage} report: {why}")]
    BaselineNoReport { stage: &'static str, why: String },
    #[error("the unmutated shaders' {stage} run took over an hour")]
    BaselineTimeout { stage: &'static str },
}
