//! `ptkit check`: the GPU pipeline against the oracle on levels L1 (per-tet records)
//! and L2 (images with the same method, the GPU's order and the same tables) of
//! DESIGN.md's verification ladder. Tolerances: docs/tolerances.md.

pub mod budget;
pub mod corpus;
pub mod f32_bounds;
pub mod l1;
pub mod l2;
pub mod l3;
pub mod l4;

pub mod capture;
mod draw;
mod run;
pub mod session;
mod sort;

use crate::reference::preint::PreIntTable;
use crate::reference::Image;
use crate::Method;
use crate::TransferFunction;
pub use corpus::Case;
pub use run::run_case;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;

/// `check`'s error (the levels, L3, L4, a whole run): the typed error of the stage that
/// failed, unchanged (`transparent`), the output folder that could not be made, or what
/// a run was asked that it cannot do.
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Order(#[from] crate::order::OrderError),
    /// A TF the oracle cannot sample into a table.
    #[error(transparent)]
    Tf(#[from] crate::reference::TfError),
    #[error(transparent)]
    Oracle(#[from] crate::reference::raycast::RenderError),
    #[error(transparent)]
    Integrate(#[from] crate::reference::integrate::IntegrateError),
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),
    #[error(transparent)]
    ErrorMaps(#[from] crate::compare::ErrorMapsError),
    #[error(transparent)]
    Image(#[from] crate::image_io::ImageIoError),
    /// The folder for failing cases' images cannot be made.
    #[error("{}: cannot create: {cause}", path.display())]
    OutDir {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// A case of a run failed: its name, then its error.
    #[error("case {name}")]
    Case {
        name: String,
        #[source]
        source: Box<CheckError>,
    },
    /// A method a run was asked to gate has no GPU implementation.
    #[error("method {method} has no GPU implementation; choose from {:?}", Method::GPU.map(|m| m.name()))]
    NotGpuMethod { method: Method },
    /// A run's `only` text is in no case's name.
    #[error("--only {only}: no case of the corpus has that in its name")]
    NoCaseMatches { only: String },
    /// The corpus cannot be built, or a named mesh cannot be read.
    #[error(transparent)]
    Corpus(#[from] corpus::CorpusError),
    /// A named mesh's camera cannot be made.
    #[error(transparent)]
    View(session::ViewError),
    /// A run's `check.json` (or its folder) cannot be written.
    #[error(transparent)]
    Report(std::io::Error),
}

pub type Result<T, E = CheckError> = std::result::Result<T, E>;

impl CheckError {
    /// The [`crate::gpu::NoAdapter`] inside, if that is what this is.
    pub fn no_adapter(&self) -> Option<&crate::gpu::NoAdapter> {
        match self {
            CheckError::Gpu(e) => e.no_adapter(),
            CheckError::Case { source, .. } => source.no_adapter(),
            _ => None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct CheckOptions {
    pub methods: Vec<Method>,
    pub psi_size: usize,
    pub tf_texels: usize,
    /// Where failing cases leave their images and error maps.
    pub out_dir: PathBuf,
    /// Every L2 comparison leaves its maps there, not only the failing ones.
    pub all_maps: bool,
    /// The visibility order the GPU draws (and the oracle reproduces for L2).
    pub order: crate::order::Order,
    /// Where the GPU's centroid sort runs (the oracle replays the order it produced).
    pub sort: crate::gpu::SortBackend,
    /// The adapter's rasterizer for the L2 budget (`gpu::coverage_probe`), or
    /// `RasterProperties::CONFORMANT`.
    pub raster: crate::raster_rule::RasterProperties,
}

/// One line of the gate's table.
#[derive(Clone, Debug, Serialize)]
pub struct LevelResult {
    pub case: String,
    pub level: &'static str,
    pub method: Option<Method>,
    /// L1: worst conditioned ulps (or class failures); L2: worst error / tolerance.
    pub worst: f64,
    pub tolerance: f64,
    pub pass: bool,
    pub detail: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l1: Option<l1::L1Outcome>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l2: Option<l2::L2Outcome>,
}

/// Pre-integration tables already built, by (seen TF, l_max): the single-tet corpus
/// shares one.
#[derive(Default)]
pub struct PreintCache(Vec<(TransferFunction, u64, Arc<PreIntTable>)>);

impl PreintCache {
    pub(crate) fn get(
        &mut self,
        seen_tf: &TransferFunction,
        tf_texels: usize,
        case: &Case,
    ) -> Arc<PreIntTable> {
        let l_max = case
            .preint_l_max
            .unwrap_or_else(|| crate::gpu::tables::max_edge(&case.mesh));
        if let Some((_, _, t)) = self
            .0
            .iter()
            .find(|(tf, l, _)| tf == seen_tf && *l == l_max.to_bits())
        {
            return t.clone();
        }
        let t = Arc::new(crate::gpu::tables::preint_with_l_max_cached(
            seen_tf, tf_texels, l_max,
        ));
        self.0.push((seen_tf.clone(), l_max.to_bits(), t.clone()));
        t
    }
}

/// One method's renders of a case: the method, the TF it sees, the GPU's render, the
/// oracle's image in the GPU's order, and the oracle's integrator.
pub(crate) type MethodRun<'t> = (
    Method,
    TransferFunction,
    crate::gpu::GpuRender,
    Image,
    crate::reference::integrate::Integrator<'t>,
);
