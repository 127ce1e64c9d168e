//! `ptkit render`: one image of a mesh, by the GPU pipeline or by the oracle
//! ([`crate::render`]), written as EXR (and PNG).

use super::common::SceneArgs;
pub use crate::render::{Backend, OrderArg, PsiArg, RenderRequest};
use crate::Method;
use anyhow::Context;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Which renderer.
    #[arg(long, value_enum, default_value_t = Backend::Gpu)]
    pub backend: Backend,
    /// Integration method: average-colour, average-scalar, partial-pre, pre-integrated,
    /// split-partial-pre (partial pre-integration split at every TF control point inside
    /// each segment, Moreland & Angel's own scheme: integrates the control points, not
    /// the table, exact up to Ψ's table error), exact (the oracle only).
    #[arg(long, default_value = "partial-pre")]
    pub method: Method,
    /// Visibility order. Default: centroid for the GPU, exact for the oracle.
    #[arg(long, value_enum)]
    pub order: Option<OrderArg>,
    /// Slab count of `--order slab` (0: one slab per 1000 tets).
    #[arg(long, default_value_t = 256)]
    pub slabs: usize,
    /// Where the centroid sort runs: cpu (rayon, then uploaded), gpu (WGSL radix sort,
    /// the order stays on the device) or auto (cpu on software adapters, gpu on
    /// hardware ones; docs/orders.md).
    #[arg(long, value_enum, default_value_t = crate::gpu::SortBackend::Auto)]
    pub sort: crate::gpu::SortBackend,
    /// Where partial pre-integration gets Ψ (oracle). The GPU always reads the table.
    /// Default: exact for the oracle.
    #[arg(long, value_enum, default_value_t = PsiArg::Exact)]
    pub psi: PsiArg,
    /// Ψ table size per axis.
    #[arg(long, default_value_t = 512)]
    pub psi_size: usize,
    /// Oracle: integrate the TF's control points instead of the N-texel table the GPU
    /// sees (DESIGN.md: the table is the default, so errors are the integration's).
    /// Always so for split-partial-pre, which integrates the control points on the GPU.
    #[arg(long)]
    pub tf_control_points: bool,
    /// Output image, linear premultiplied RGBA f32 EXR.
    #[arg(long, default_value = "render.exr")]
    pub out: PathBuf,
    /// Also write a PNG for people (composited over black, sRGB).
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// GPU: also write the pass-1 per-tet records (tet-id order) as JSON lines.
    #[arg(long)]
    pub dump_records: Option<PathBuf>,
    /// Print one JSON document (timings, adapter, files) on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scene = args.scene.load()?;
    let (loaded, mesh) = (&scene.loaded, &scene.loaded.mesh);
    let request = RenderRequest {
        backend: args.backend,
        method: args.method,
        order: args.order,
        slabs: args.slabs,
        sort: args.sort,
        psi: args.psi,
        psi_size: args.psi_size,
        tf_table_size: args.scene.tf.tf_table_size,
        tf_control_points: args.tf_control_points,
        dump_records: args.dump_records.clone(),
    };
    let t0 = Instant::now();
    let new_context = || -> anyhow::Result<std::sync::Arc<crate::gpu::GpuContext>> {
        let ctx = crate::gpu::GpuContext::new()?;
        eprintln!("adapter: {}", ctx.adapter);
        Ok(std::sync::Arc::new(ctx))
    };
    let (image, mut summary) =
        render_image(mesh, &scene.camera, &scene.tf, &request, &new_context)?;
    summary["mesh"] = serde_json::json!(loaded.source);
    summary["seconds"] = serde_json::json!(t0.elapsed().as_secs_f64());
    crate::image_io::write_exr(&args.out, &image)
        .with_context(|| format!("writing {}", args.out.display()))?;
    summary["out"] = serde_json::json!(args.out);
    if let Some(png) = &args.png {
        crate::image_io::write_png(png, &image, crate::image_io::Background::Black)?;
        summary["png"] = serde_json::json!(png);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        eprintln!(
            "rendered {} ({} tets) with {} in {:.3} s -> {}",
            loaded.source,
            mesh.num_tets(),
            args.method,
            t0.elapsed().as_secs_f64(),
            args.out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// [`crate::render::render_image`] with a progress bar over the oracle's tiles on
/// stderr (the CLI's, and the Python package's through `cli::embed`).
pub fn render_image(
    mesh: &crate::TetMesh,
    cam: &crate::Camera,
    tf: &crate::TransferFunction,
    req: &RenderRequest,
    gpu: &dyn Fn() -> anyhow::Result<std::sync::Arc<crate::gpu::GpuContext>>,
) -> anyhow::Result<(crate::Image, serde_json::Value)> {
    let bar = (req.backend == Backend::Cpu).then(|| super::progress_bar("oracle tiles", 0));
    let progress = |done: usize, total: usize| {
        if let Some(bar) = &bar {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    };
    let r = crate::render::render_image(mesh, cam, tf, req, gpu, Some(&progress));
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    r
}
