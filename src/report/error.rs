//! The report's error: which file or which part of the report, and why (a leaf).
//!
//! Causes from the other modules are kept as they are (`transparent`: their own
//! message), so the CLI's `{e:#}` prints the line it printed before.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or folder of the output (or its cache) cannot be made, written or read.
    #[error("{}: {what}: {cause}", path.display())]
    File {
        path: PathBuf,
        /// "cannot create", "cannot write", "cannot read", …
        what: &'static str,
        cause: std::io::Error,
    },
    /// A mesh of the plan cannot be read.
    #[error("report: mesh `{spec}`: {cause}")]
    Mesh {
        spec: String,
        cause: crate::io::MeshIoError,
    },
    /// A plan that cannot be measured (no mesh, a variant without its table size, …).
    #[error("{0}")]
    Plan(String),
    /// plotters could not draw a chart.
    #[error("chart: {0}")]
    Chart(String),
    #[error("TF table of {texels} texels: {cause}")]
    TfTable {
        texels: usize,
        cause: crate::reference::TfError,
    },
    #[error(transparent)]
    Tf(#[from] crate::reference::TfError),
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),
    #[error(transparent)]
    Image(#[from] crate::image_io::ImageIoError),
    #[error(transparent)]
    Oracle(#[from] crate::reference::raycast::RenderError),
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A thumbnail's source PNG cannot be decoded.
    #[error("{}: cannot read: {cause}", path.display())]
    Decode {
        path: PathBuf,
        cause: image::ImageError,
    },
    /// A TF spec of the plan that cannot be loaded.
    #[error(transparent)]
    TfFile(#[from] crate::tf_io::TfError),
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Order(#[from] crate::order::OrderError),
    #[error(transparent)]
    Check(#[from] crate::check::CheckError),
}

pub type Result<T, E = ReportError> = std::result::Result<T, E>;

impl ReportError {
    /// `cause` for the file or folder at `path`.
    pub fn file(path: &Path, what: &'static str) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.to_path_buf();
        move |cause| ReportError::File { path, what, cause }
    }
}
