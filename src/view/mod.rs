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

/// No window can be opened: the CLI maps this to exit code 2, as for a missing GPU.
#[derive(Debug, thiserror::Error)]
#[error("cannot open a window: {detail}. `ptkit view` needs an X11 display (DISPLAY); on a machine without one run it under Xvfb: `apt-get install -y xvfb`, then `Xvfb :99 & DISPLAY=:99 ptkit view ...`")]
pub struct NoDisplay {
    pub detail: String,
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
pub fn run(opts: ViewOptions) -> anyhow::Result<()> {
    app::run(opts)
}
