//! The GPU pipeline's errors: [`NoAdapter`] (what opening the device fails with) and
//! [`GpuError`] (no adapter, shaders that cannot be read or do not fit the pipelines,
//! inputs past the adapter's limits, a failed read-back). A leaf: every pass returns
//! them.
//!
//! As in `io::MeshIoError`, a cause's text is part of the message rather than a
//! `source()`, so `{e}` and the CLI's alternate `{e:#}` print the same one line they
//! printed before the error was typed. [`NoAdapter`] and the oracle's `TfError` pass
//! through unchanged (`transparent`).

use std::path::PathBuf;

/// No usable GPU adapter: the CLI maps this to exit code 2. A Dawn adapter's detail
/// says what to install; a wgpu one gets Mesa's driver as the hint.
#[derive(Debug, thiserror::Error)]
#[error("no GPU adapter found ({detail}){}", if detail.starts_with("dawn:") || detail.contains("Dawn") { "" } else { ". On Debian/Ubuntu without a GPU, install Mesa's software Vulkan driver: `apt-get install -y mesa-vulkan-drivers libvulkan1`" })]
pub struct NoAdapter {
    pub detail: String,
}

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No usable adapter (the CLI's exit code 2; see [`GpuError::no_adapter`]).
    #[error(transparent)]
    NoAdapter(#[from] NoAdapter),

    /// `--shaders DIR` names no folder.
    #[error("{}: not a directory of WGSL shaders", dir.display())]
    NotAShaderDir { dir: PathBuf },
    /// A shader file of `--shaders DIR` cannot be read.
    #[error("{}: {cause}", path.display())]
    ShaderRead {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// naga refused a shader of `--shaders DIR`; `message` names the file and carries
    /// naga's diagnostic.
    #[error("{} ({message})", dir.display())]
    ShaderInvalid { dir: PathBuf, message: String },
    /// Valid WGSL from `--shaders DIR` that does not match ptkit's bind group layouts
    /// or override constants; `message` is wgpu's validation error (its chain of causes
    /// already listed: `wgpu::Error` is not `Sync`, so it is kept as text).
    #[error("{}: the shaders do not fit ptkit's pipelines: {message}", dir.display())]
    PipelineMismatch { dir: PathBuf, message: String },

    /// The mesh's vertices do not fit one storage binding.
    #[error("mesh has {vertices} vertices ({bytes} bytes as vec4<f32>), more than one storage binding of adapter {adapter} holds ({max} bytes)")]
    VerticesOverBinding {
        vertices: usize,
        bytes: u64,
        adapter: String,
        max: u64,
    },
    /// The mesh's tets do not fit the largest buffer.
    #[error("mesh has {tets} tets ({bytes} bytes), more than the largest buffer of adapter {adapter} ({max} bytes)")]
    TetsOverBuffer {
        tets: usize,
        bytes: u64,
        adapter: String,
        max: u64,
    },
    /// More tets than the 31-bit ids of the records hold.
    #[error("mesh has {tets} tets; at most 2^31 are supported")]
    TooManyTets { tets: usize },
    /// The image is larger than the adapter's 2-D textures (or empty).
    #[error("image size {width}x{height} is outside 1..={max} (adapter {adapter})")]
    ImageSize {
        width: u32,
        height: u32,
        max: u32,
        adapter: String,
    },
    /// The TF table is wider than the adapter's 1-D textures.
    #[error("TF table of {texels} texels: this adapter's 1-D textures hold at most {max}")]
    TfTableTooWide { texels: usize, max: usize },
    /// A Ψ table of the wrong size.
    #[error("Ψ table has {entries} entries, expected {n}×{n} with n ≥ 2")]
    PsiTableSize { entries: usize, n: usize },
    /// A pre-integration table of the wrong size.
    #[error(
        "pre-integration table has {entries} entries, expected {ns}×{ns}×{nl} with both sizes ≥ 2"
    )]
    PreintTableSize {
        entries: usize,
        ns: usize,
        nl: usize,
    },
    /// The GPU sort cannot take this mesh on this adapter (`why` says which limit).
    #[error("GPU sort: {why}")]
    SortUnsupported { why: String },

    /// `--method exact` asked of the GPU.
    #[error("method 'exact' is oracle-only; the GPU implements {:?}", ptkit_reference::Method::GPU.map(|m| m.name()))]
    OracleOnlyMethod,
    /// Pre-integration without its table.
    #[error("method pre-integrated needs a pre-integration table")]
    MissingPreintTable,
    /// Split-partial-pre cannot draw this TF (too many control points, or two that
    /// round to one f32 scalar); `why` is `TfNodes`' reason.
    #[error("{why}")]
    SplitUnusable { why: String },
    /// A caller's visibility order of the wrong length.
    #[error("visibility order has {entries} entries, mesh has {tets} tets")]
    OrderLength { entries: usize, tets: usize },
    /// A caller's visibility order that names a tet twice or one the mesh lacks.
    #[error("visibility order entry {index}: tet {tet} is out of range or repeated")]
    OrderEntry { index: usize, tet: u32 },

    /// The device raised errors (validation, shader compilation, out of memory).
    #[error("adapter {adapter}: {}", messages.join("; "))]
    Device {
        adapter: String,
        messages: Vec<String>,
    },
    /// The executor failed: a child process died, hung or broke the protocol.
    #[error("adapter {adapter}: {message}")]
    Runtime { adapter: String, message: String },

    /// The TF cannot be sampled into a table (the oracle's error, unchanged).
    #[error(transparent)]
    Tf(#[from] ptkit_reference::TfError),
}

pub type Result<T, E = GpuError> = std::result::Result<T, E>;

impl GpuError {
    /// An executor's failure on `adapter`.
    pub fn from_exec(adapter: &str, e: super::api::ExecError) -> GpuError {
        let adapter = adapter.to_string();
        match e {
            super::api::ExecError::Raised(messages) => GpuError::Device { adapter, messages },
            super::api::ExecError::Runtime(message) => GpuError::Runtime { adapter, message },
        }
    }

    /// The [`NoAdapter`] inside, if that is what this is (the CLI's exit code 2).
    pub fn no_adapter(&self) -> Option<&NoAdapter> {
        match self {
            GpuError::NoAdapter(e) => Some(e),
            _ => None,
        }
    }
}
