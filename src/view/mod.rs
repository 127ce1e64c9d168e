//! `ptkit view`: the seed's interactive renderer (docs/viewer.md). A winit window with
//! egui controls shows the GPU pipeline's image live; the GPU work runs on a render
//! thread, the oracle on another, the window thread only draws.

pub mod app;
pub mod camera;
pub mod capture;
pub mod display;
pub mod oracle_worker;
pub mod render_worker;
pub mod script;
pub mod tf_editor;
pub mod tf_file;

use crate::order::Order;
use crate::{Method, TetMesh, TransferFunction};
use std::path::PathBuf;

/// No window can be opened: the CLI maps this to exit code 2, as for a missing GPU.
#[derive(Debug, thiserror::Error)]
#[error("cannot open a window: {detail}. `ptkit view` needs an X11 display (DISPLAY); on a machine without one run it under Xvfb: `apt-get install -y xvfb`, then `Xvfb :99 & DISPLAY=:99 ptkit view ...`")]
pub struct NoDisplay {
    pub detail: String,
}

/// The viewer's error: the typed error of the stage that failed (`transparent`), or
/// the window, the script, a file or a screenshot with what went wrong. A cause's text
/// is part of the message rather than a `source()` (as in `io::MeshIoError`), so `{e}`
/// and the CLI's `{e:#}` print one line.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// No window (the CLI's exit code 2, see [`ViewError::no_device`]).
    #[error(transparent)]
    NoDisplay(#[from] NoDisplay),
    /// The render context's GPU, or the presenting adapter ([`crate::gpu::NoAdapter`]
    /// inside [`crate::gpu::GpuError::NoAdapter`]).
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Order(#[from] crate::order::OrderError),
    /// A TF spec that cannot be loaded (`tf-load`, the editor's Load button).
    #[error(transparent)]
    TfFile(#[from] crate::tf_io::TfError),
    /// Control points that make no TF, or a TF that cannot be sampled into a table.
    #[error(transparent)]
    Tf(#[from] crate::reference::TfError),
    #[error(transparent)]
    Oracle(#[from] crate::reference::raycast::RenderError),
    #[error(transparent)]
    Compare(#[from] crate::compare::CompareError),

    /// A script line that does not parse; `message` says what was expected. Text, not
    /// a type: the step parser's messages are about the user's words (`` `rotate` takes
    /// 2 numbers ``, `` unknown step `spin` ``), one per rule, and nothing matches on
    /// them.
    #[error("{}:{line}: {message}", file.display())]
    Script {
        file: PathBuf,
        line: usize,
        message: String,
    },
    /// A script step that failed when it ran.
    #[error("script line {line}: {cause}")]
    ScriptStep { line: usize, cause: Box<ViewError> },
    /// `tf-point` for a point past the end of the TF.
    #[error("TF point {index} does not exist (the TF has {points} points)")]
    NoSuchPoint { index: usize, points: usize },
    /// A `tf-point` edit that breaks the TF's rules.
    #[error("TF point {index}: {cause}")]
    BadPoint {
        index: usize,
        cause: crate::reference::TfError,
    },
    /// A file (script, screenshot) cannot be read, or one (TF, screenshot sidecar)
    /// cannot be written or encoded.
    #[error(transparent)]
    File(#[from] crate::file_error::FileError),

    /// winit could not open the window.
    #[error("creating the window: {cause}")]
    Window { cause: winit::error::OsError },
    /// The window's event loop failed.
    #[error("the window's event loop: {cause}")]
    EventLoop { cause: winit::error::EventLoopError },
    /// wgpu could not make a surface for the window.
    #[error("creating a wgpu surface for the window: {cause}")]
    Surface { cause: wgpu::CreateSurfaceError },
    /// The presenting adapter has no device for the window.
    #[error("the presenting adapter refused a device: {cause}")]
    DisplayDevice { cause: wgpu::RequestDeviceError },
    /// The surface lists no texture format.
    #[error("the window surface offers no formats")]
    NoSurfaceFormat,
    /// `get_current_texture` reported a validation error.
    #[error("wgpu validation error while acquiring the window's frame")]
    AcquireFrame,
    /// The render or oracle thread could not be started.
    #[error("cannot start the {thread} thread: {cause}")]
    Thread {
        thread: &'static str,
        cause: std::io::Error,
    },
    /// The render thread could not make the mesh resident.
    #[error("uploading the mesh: {cause}")]
    Upload { cause: crate::gpu::GpuError },
    /// A frame the render thread could not draw (request `serial`; 0: before any).
    #[error("render {serial}: {cause}")]
    Render { serial: u64, cause: Box<ViewError> },
    /// The oracle job failed (in a scripted session, where that ends the viewer).
    #[error("oracle: {cause}")]
    OracleJob { cause: Box<ViewError> },

    /// A broken invariant of the viewer's own (a bug, reported rather than a panic).
    #[error("internal: {what}")]
    Internal { what: &'static str },

    /// `screenshot` before anything was drawn.
    #[error("screenshot before the first frame")]
    ScreenshotTooEarly,
    /// `xwd` cannot be run.
    #[error("running xwd (apt-get install -y x11-apps): {cause}")]
    XwdSpawn { cause: std::io::Error },
    /// `xwd` ran and failed.
    #[error("xwd failed ({status}): {stderr}")]
    XwdFailed {
        status: std::process::ExitStatus,
        stderr: String,
    },
    /// A dump shorter than its header.
    #[error("{what}: {bytes} bytes, shorter than an XWD header (100)")]
    XwdShort { what: String, bytes: usize },
    /// A dump of another version or pixmap format.
    #[error(
        "{what}: XWD version {version}, pixmap format {format}; expected version 7, ZPixmap (2)"
    )]
    XwdVersion {
        what: String,
        version: u32,
        format: u32,
    },
    /// A dump with other than 24 or 32 bits per pixel.
    #[error("{what}: {bpp} bits per pixel; expected 24 or 32")]
    XwdDepth { what: String, bpp: u32 },
    /// A dump whose channel masks are not 8 bits each.
    #[error("{what}: channel masks {masks:08x?} are not 8-bit")]
    XwdMasks { what: String, masks: [u32; 3] },
    /// A dump shorter than its header says, or with rows narrower than its width.
    #[error("{what}: truncated or inconsistent: {bytes} bytes, expected {need} ({width}x{height}, {bytes_per_line} bytes per line)")]
    XwdTruncated {
        what: String,
        bytes: usize,
        need: usize,
        width: u32,
        height: u32,
        bytes_per_line: usize,
    },
}

pub type Result<T, E = ViewError> = std::result::Result<T, E>;

impl ViewError {
    /// No GPU adapter or no window: the CLI's exit code 2.
    pub fn no_device(&self) -> bool {
        match self {
            ViewError::NoDisplay(_) => true,
            ViewError::Gpu(e) => e.no_adapter().is_some(),
            ViewError::Upload { cause } => cause.no_adapter().is_some(),
            ViewError::ScriptStep { cause, .. }
            | ViewError::Render { cause, .. }
            | ViewError::OracleJob { cause } => cause.no_device(),
            _ => false,
        }
    }
}

/// Everything the viewer starts from.
pub struct ViewOptions {
    pub mesh: TetMesh,
    pub source: String,
    pub tf: TransferFunction,
    /// `--unit-distance`, if given (TF loads in the editor follow `ptkit render --tf`).
    pub unit_distance: Option<f64>,
    pub tf_texels: usize,
    pub method: Method,
    /// Order when the camera is still (the seed: an exact-as-possible sort).
    pub still_order: Order,
    /// Order while the camera moves (the seed: the O(n) slab sort).
    pub moving_order: Order,
    /// Fixed image size; `None` follows the window.
    pub size: Option<(u32, u32)>,
    pub azimuth: f64,
    pub elevation: f64,
    pub zoom: f64,
    pub perspective: bool,
    pub script: Option<Vec<script::Line>>,
}

/// Opens the window and runs until it closes or the script quits.
pub fn run(opts: ViewOptions) -> Result<()> {
    app::run(opts)
}
