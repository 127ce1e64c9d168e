//! `ptkit view`: the interactive viewer (docs/viewer.md).

use super::common::{CameraArgs, MeshArgs, TfArgs};
use crate::order::Order;
use crate::Method;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub mesh: MeshArgs,
    #[command(flatten)]
    pub tf: TfArgs,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Integration method (the GPU's five: average-colour, average-scalar, partial-pre,
    /// pre-integrated, split-partial-pre).
    #[arg(long, default_value = "partial-pre")]
    pub method: Method,
    /// Visibility order while the camera is still.
    #[arg(long, value_enum, default_value_t = Order::Centroid)]
    pub order: Order,
    /// Visibility order while the camera moves (the seed: the O(n) slab sort).
    #[arg(long, value_enum, default_value_t = Order::Slab)]
    pub moving_order: Order,
    /// Run the steps of FILE (see docs/viewer.md), e.g. for tests and timings.
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.method == Method::Exact {
        anyhow::bail!("--method exact is the oracle's; the viewer's oracle key (O) shows it");
    }
    if args.camera.camera.is_some() {
        anyhow::bail!("ptkit view orbits its own camera: use --azimuth, --elevation, --zoom, --perspective, --size");
    }
    let script = args
        .script
        .as_deref()
        .map(crate::view::script::load)
        .transpose()?;
    let loaded = args.mesh.load()?;
    let mesh = loaded.mesh;
    let bounds = mesh.bounds();
    // Validates the view flags exactly as `ptkit render` does.
    args.camera.camera(bounds)?;
    let tf = args.tf.load(mesh.scalar_range(), bounds)?;
    crate::view::run(crate::view::ViewOptions {
        mesh,
        source: loaded.source,
        tf,
        unit_distance: args.tf.unit_distance,
        tf_texels: args.tf.tf_table_size,
        method: args.method,
        still_order: args.order,
        moving_order: args.moving_order,
        size: args.camera.size.map(|s| (s.width, s.height)),
        azimuth: args.camera.azimuth,
        elevation: args.camera.elevation,
        zoom: args.camera.zoom,
        perspective: args.camera.perspective,
        script,
    })?;
    Ok(ExitCode::SUCCESS)
}
