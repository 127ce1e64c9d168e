//! `ptkit view`: the interactive viewer (docs/viewer.md).

use super::common::SceneArgs;
use crate::order::Order;
use crate::Method;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub scene: SceneArgs,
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
    if args.scene.camera.camera.is_some() {
        anyhow::bail!("ptkit view orbits its own camera: use --azimuth, --elevation, --zoom, --perspective, --size");
    }
    let script = args
        .script
        .as_deref()
        .map(crate::view::script::load)
        .transpose()?;
    // Validates the view flags exactly as `ptkit render` does.
    let super::common::Scene { loaded, tf, .. } = args.scene.load()?;
    let mesh = loaded.mesh;
    crate::view::run(crate::view::ViewOptions {
        mesh,
        source: loaded.source,
        tf,
        unit_distance: args.scene.tf.unit_distance,
        tf_texels: args.scene.tf.tf_table_size,
        method: args.method,
        still_order: args.order,
        moving_order: args.moving_order,
        size: args.scene.camera.size.map(|s| (s.width, s.height)),
        azimuth: args.scene.camera.azimuth,
        elevation: args.scene.camera.elevation,
        zoom: args.scene.camera.zoom,
        perspective: args.scene.camera.perspective,
        script,
    })?;
    Ok(ExitCode::SUCCESS)
}
