//! One image as `ptkit render` makes it: the request (backend, method, order, Ψ, table
//! sizes), its checks, the GPU pipeline or the oracle, and the summary `--json` prints.
//! `cli::render` parses the request from flags; `cli::embed` hands it to the Python
//! package, so both render exactly alike.

use crate::reference::integrate::PsiSource;
use crate::reference::psi::{PsiLookup, PsiTable};
use crate::reference::raycast::{self, RayOrder, RenderSettings};
use crate::{Image, Method};
use anyhow::Context;
use std::path::PathBuf;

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
/// after the request is validated, so callers may create or reuse a context there;
/// `progress(done, total)` follows the oracle's tiles.
pub fn render_image(
    mesh: &crate::TetMesh,
    cam: &crate::Camera,
    tf: &crate::TransferFunction,
    req: &RenderRequest,
    gpu: &dyn Fn() -> anyhow::Result<std::sync::Arc<crate::gpu::GpuContext>>,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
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
            raycast::render(mesh, cam, &seen_tf, &settings, progress)?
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
