//! `ptkit render`: one image of a mesh, by the GPU pipeline or by the oracle.

use super::common::SceneArgs;
use crate::reference::integrate::PsiSource;
use crate::reference::psi::{PsiLookup, PsiTable};
use crate::reference::raycast::{self, RayOrder, RenderSettings};
use crate::{Image, Method};
use anyhow::Context;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The wgpu pipeline (pass 1, sort, pass 2).
    Gpu,
    /// The f64 oracle's ray caster.
    Cpu,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OrderArg {
    /// Each pixel's segments sorted by depth (the oracle only).
    Exact,
    /// Tets sorted by centroid depth, back to front (the seed's sort).
    Centroid,
    /// The seed's layer sort: centroid depth in `--slabs` slabs, unsorted inside one.
    Slab,
    /// MPVO topological sort of the face adjacency, centroid fallback (docs/orders.md).
    Mpvonc,
    /// Power distance to each tet's circumsphere (exact for Delaunay meshes).
    Power,
}

impl OrderArg {
    /// The global order, `None` for the oracle's per-ray `exact`.
    fn global(self) -> Option<crate::order::Order> {
        use crate::order::Order;
        match self {
            OrderArg::Exact => None,
            OrderArg::Centroid => Some(Order::Centroid),
            OrderArg::Slab => Some(Order::Slab),
            OrderArg::Mpvonc => Some(Order::Mpvonc),
            OrderArg::Power => Some(Order::Power),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PsiArg {
    /// Closed-form Ψ in f64 (the oracle only).
    Exact,
    /// The γ-indexed Ψ table, bilinear (what the GPU reads).
    Table,
    /// The Ψ table with VTK's floor lookup.
    TableFloor,
}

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

/// The flags of `ptkit render` that choose how the image is made (the mesh, camera and
/// TF come separately), so that library callers render exactly as the CLI does.
#[derive(Clone, Debug)]
pub struct RenderRequest {
    pub backend: Backend,
    pub method: Method,
    /// `None`: centroid for the GPU, exact for the oracle.
    pub order: Option<OrderArg>,
    pub slabs: usize,
    pub sort: crate::gpu::SortBackend,
    pub psi: PsiArg,
    pub psi_size: usize,
    pub tf_table_size: usize,
    pub tf_control_points: bool,
    /// GPU: also write the pass-1 records here (JSON lines).
    pub dump_records: Option<PathBuf>,
}

/// One image as `ptkit render` makes it, and the summary its `--json` prints (tets,
/// method, size, order, adapter, timings). `gpu` is called only for the GPU backend,
/// after the request is validated, so callers may create or reuse a context there.
pub fn render_image(
    mesh: &crate::TetMesh,
    cam: &crate::Camera,
    tf: &crate::TransferFunction,
    req: &RenderRequest,
    gpu: &dyn Fn() -> anyhow::Result<std::sync::Arc<crate::gpu::GpuContext>>,
) -> anyhow::Result<(Image, serde_json::Value)> {
    let texels = req.tf_table_size;
    if texels < 2 {
        anyhow::bail!("--tf-table-size {texels} is too small (need at least 2)");
    }
    let mut summary = serde_json::json!({
        "tets": mesh.num_tets(),
        "method": req.method.name(),
        "width": cam.width,
        "height": cam.height,
    });
    let image: Image = match req.backend {
        Backend::Gpu => {
            if req.method == Method::Exact {
                anyhow::bail!("--method exact is the oracle's; use --backend cpu");
            }
            if req.order == Some(OrderArg::Exact) {
                anyhow::bail!("--order exact is the oracle's per-ray order; the GPU draws a global order (centroid, slab, mpvonc, power)");
            }
            let order = req
                .order
                .and_then(OrderArg::global)
                .filter(|o| *o != crate::order::Order::Centroid)
                .map(|o| global_order(o, mesh, cam, req.slabs, &mut summary))
                .transpose()?;
            let ctx = gpu()?;
            let opts = crate::gpu::GpuRenderOptions {
                tf_texels: texels,
                psi_size: req.psi_size,
                order,
                sort: req.sort,
                ..Default::default()
            };
            let r = crate::gpu::render_gpu(&ctx, mesh, cam, tf, req.method, &opts)?;
            if let Some(path) = &req.dump_records {
                let records = crate::gpu::dump_records(&ctx, mesh, cam)?;
                write_records(path, &records)?;
            }
            summary["adapter"] = serde_json::to_value(&r.adapter)?;
            summary["timings"] = serde_json::to_value(r.timings)?;
            r.image
        }
        Backend::Cpu => {
            if req.dump_records.is_some() {
                anyhow::bail!("--dump-records reads the GPU's pass-1 records; use --backend gpu");
            }
            let seen_tf = if req.tf_control_points {
                tf.clone()
            } else {
                req.method.seen_tf(tf, texels)?
            };
            let psi_table;
            let psi = match req.psi {
                PsiArg::Exact => PsiSource::Exact,
                PsiArg::Table | PsiArg::TableFloor => {
                    psi_table = PsiTable::build(req.psi_size);
                    let mode = if req.psi == PsiArg::Table {
                        PsiLookup::Bilinear
                    } else {
                        PsiLookup::Floor
                    };
                    PsiSource::Table(&psi_table, mode)
                }
            };
            let preint = (req.method == Method::PreIntegrated)
                .then(|| crate::gpu::tables::preint_for(&seen_tf, texels, mesh));
            let order_vec;
            let order = match req.order.unwrap_or(OrderArg::Exact).global() {
                None => RayOrder::Exact,
                Some(o) => {
                    order_vec = global_order(o, mesh, cam, req.slabs, &mut summary)?;
                    RayOrder::Given(&order_vec)
                }
            };
            let settings = RenderSettings {
                method: req.method,
                psi,
                preint: preint.as_ref(),
                order,
            };
            let bar = super::progress_bar("oracle tiles", 0);
            let progress = |done: usize, total: usize| {
                bar.set_length(total as u64);
                bar.set_position(done as u64);
            };
            let img = raycast::render(mesh, cam, &seen_tf, &settings, Some(&progress))?;
            bar.finish_and_clear();
            img
        }
    };
    Ok((image, summary))
}

/// Computes a global visibility order and notes its name, cost and cycles in `summary`.
fn global_order(
    order: crate::order::Order,
    mesh: &crate::TetMesh,
    cam: &crate::Camera,
    slabs: usize,
    summary: &mut serde_json::Value,
) -> anyhow::Result<Vec<u32>> {
    let opts = crate::order::OrderOptions { slabs };
    let r = crate::order::visibility_order(order, mesh, cam, &opts)?;
    if r.cycles > 0 {
        eprintln!(
            "{order}: {} tets forced out of order (cycles or non-convex gaps)",
            r.cycles
        );
    }
    summary["order"] = serde_json::json!({
        "name": order.name(), "seconds": r.seconds, "cycles": r.cycles,
    });
    Ok(r.order)
}

fn write_records(
    path: &std::path::Path,
    records: &[crate::gpu::TetRecordGpu],
) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::BufWriter::new(
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?,
    );
    for (tet, r) in records.iter().enumerate() {
        writeln!(
            out,
            "{}",
            serde_json::json!({
                "tet": tet, "row": r.row, "class": r.class_id, "fan": r.fan,
                "thick_vertex": r.thick_vertex, "s_front": r.s_front, "s_back": r.s_back,
                "thickness": r.thickness, "depth_key": r.depth_key,
            })
        )?;
    }
    Ok(())
}
