//! The wgpu pipeline: the seed's two passes (docs/gpu.md).
//!
//! [`GpuMesh`] is resident; [`pass1::Pass1Output`] holds one view's records;
//! [`pass2::Renderer::render`] turns them into an image for a TF and method, so a TF
//! change redraws without pass 1 and without rebuilding the Ψ table.

pub mod adapters;
pub mod api;
pub mod bind;
pub mod compact;
pub mod context;
pub mod coverage_probe;
pub mod cull;
pub mod error;
pub mod floor;
pub mod headless;
pub mod layout;
pub mod pass1;
pub mod pass2;
pub mod pipelines;
pub mod raster_state;
pub mod readback;
pub mod scratch;
pub mod shaders;
pub mod sort;
pub mod tables;
pub mod upload;

pub use adapters::AdapterSummary;
pub use context::{GpuDevice, TargetFormat};
pub use error::{GpuError, NoAdapter, Result};
pub use layout::TetRecordGpu;
pub use pass1::{OrderSource, Pass1, Pass1Output};
pub use pass2::{DrawOptions, Pass2Times, Renderer};
pub use pipelines::{GpuContext, Pipelines};
pub use scratch::Pass2Scratch;
pub use sort::SortBackend;
pub use tables::{preint_table, tf_tables, tf_tables_with, PreintTable, TfTable};
pub use upload::GpuMesh;

use ptkit_reference::{Camera, Image, Method, TetMesh, TransferFunction};
use std::time::Instant;

#[derive(Clone, Debug)]
pub struct GpuRenderOptions {
    /// Texels of the TF table.
    pub tf_texels: usize,
    /// Use this visibility order (tet ids, back to front) instead of the centroid sort.
    pub order: Option<Vec<u32>>,
    /// Side of the Ψ table (the oracle's `PsiTable::build(psi_size)`).
    pub psi_size: usize,
    /// A pre-integration table built by the caller (`tables::preint_for`), so a caller
    /// that also hands it to the oracle builds it once; `None` builds it here.
    pub preint: Option<std::sync::Arc<ptkit_reference::preint::PreIntTable>>,
    /// Exact empty-space culling ([`cull`]): tets that see τ = 0 only are left out of
    /// pass 1 and pass 2. Changes no pixel.
    pub cull_empty: bool,
    /// How pass 2 sends triangles: by default only those each fan needs, minus the
    /// tets outside the viewport. Changes no pixel.
    pub draw: DrawOptions,
    /// Where the centroid sort runs when `order` is `None` (docs/orders.md).
    pub sort: SortBackend,
    /// Return the order in [`GpuRender::order`], read back where the GPU sorted it
    /// (`check` replays it in the oracle); `false` leaves that empty (a GPU-sorted order
    /// stays on the device), so that a caller holding many frames (`ptkit bench`) does
    /// not hold their orders, 4 B per tet each.
    pub keep_order: bool,
    /// Draw pass 2's floor instead of pass 2 (`ptkit bench --floor`; the compacted draw
    /// only): the image is then no volume rendering.
    pub floor: Option<floor::Floor>,
    /// Tets of the drawn order that go through pass 1 and pass 2 before the next ones
    /// do ([`Scene::render`]); `None`: [`WINDOW_TETS`], or one pass-1 chunk
    /// ([`Pass1::chunk_tets`]) where that is smaller. Any window gives the same image.
    pub window_tets: Option<u32>,
}

impl Default for GpuRenderOptions {
    fn default() -> Self {
        GpuRenderOptions {
            tf_texels: tables::TF_TEXELS,
            order: None,
            psi_size: tables::PSI_SIDE,
            preint: None,
            cull_empty: true,
            draw: DrawOptions::default(),
            sort: SortBackend::Auto,
            keep_order: true,
            floor: None,
            window_tets: None,
        }
    }
}

/// Wall-clock seconds per stage, each ended by a queue wait (so GPU work is counted
/// where it was submitted).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct StageTimings {
    pub upload: f64,
    pub sort: f64,
    pub pass1: f64,
    /// TF table (and pre-integration table) creation: what a TF change costs besides
    /// pass 2 and read-back.
    pub tables: f64,
    pub pass2: f64,
    /// Pass 2 on the device's clock (timestamp queries), where the device has them.
    pub pass2_gpu: Option<f64>,
    /// Pass 1 (gather + classify) on the device's clock, where it has timestamps.
    pub pass1_gpu: Option<f64>,
    /// Pass 2's compaction compute pass on the device's clock (compacted draw only;
    /// included in `pass2`, not in `pass2_gpu`).
    pub compact_gpu: Option<f64>,
    /// Triangles pass 2 sent to the rasterizer.
    pub triangles: u64,
    /// GPU buffers, textures and query sets this frame created outside the resident
    /// mesh (0 for a repeated frame of a [`Scene`]).
    pub allocations: usize,
    pub readback: f64,
    /// Persistent bytes per tet of the resident mesh.
    pub resident_bytes_per_tet: f64,
    /// Pass-1 chunks the view needed.
    pub chunks: usize,
    /// Empty-space cull on the host (included in neither sort nor pass 1).
    pub cull: f64,
    /// Tets in the mesh, and those drawn after the cull.
    pub tets: usize,
    pub drawn: usize,
    /// The centroid order came from the GPU radix sort (`sort` is then its time).
    pub gpu_sort: bool,
}

pub struct GpuRender {
    pub image: Image,
    /// The visibility order (tet ids, back to front) of all tets; the culled ones in it
    /// were left out of the draw (they would have changed no pixel). Empty with
    /// `keep_order: false`.
    pub order: Vec<u32>,
    pub timings: StageTimings,
    pub adapter: AdapterSummary,
}

/// The whole pipeline for one image: upload, sort, pass 1, pass 2, read-back.
pub fn render_gpu(
    ctx: &GpuContext,
    mesh: &TetMesh,
    cam: &Camera,
    tf: &TransferFunction,
    method: Method,
    opts: &GpuRenderOptions,
) -> Result<GpuRender> {
    let t = Instant::now();
    let mut scene = Scene::new(ctx, mesh)?;
    let upload = t.elapsed().as_secs_f64();
    let mut r = scene.render(cam, tf, method, opts)?;
    r.timings.upload = upload;
    Ok(r)
}

/// A mesh resident on the GPU with every per-frame buffer kept between frames (one
/// window's chunk order, gathered tets, records and compaction lists; target, read-back,
/// TF table),
/// for repeated frames (`ptkit bench`): a second frame of the same mesh, image size
/// and chunking creates no GPU buffer (`StageTimings::allocations` = 0).
pub struct Scene<'a> {
    ctx: &'a GpuContext,
    mesh: &'a TetMesh,
    pub gmesh: GpuMesh,
    pass1: Option<Pass1Output>,
    pass2: Pass2Scratch,
    tf_table: Option<TfTable>,
}

impl<'a> Scene<'a> {
    /// Uploads `mesh` (and waits for the upload).
    pub fn new(ctx: &'a GpuContext, mesh: &'a TetMesh) -> Result<Scene<'a>> {
        let gmesh = GpuMesh::upload(ctx, mesh)?;
        ctx.wait()?;
        Ok(Scene {
            ctx,
            mesh,
            gmesh,
            pass1: None,
            pass2: Pass2Scratch::default(),
            tf_table: None,
        })
    }

    /// One frame: sort, cull, tables, then pass 1 and pass 2 window by window of the
    /// drawn order ([`GpuRenderOptions::window_tets`]), read-back (`timings.upload` = 0).
    pub fn render(
        &mut self,
        cam: &Camera,
        tf: &TransferFunction,
        method: Method,
        opts: &GpuRenderOptions,
    ) -> Result<GpuRender> {
        render_in(self, cam, tf, method, opts)
    }

    /// GPU bytes held for frames besides the resident mesh.
    pub fn transient_bytes(&self) -> u64 {
        self.pass1.as_ref().map_or(0, |p| p.bytes()) + self.pass2.bytes()
    }
}

fn render_in(
    scene: &mut Scene,
    cam: &Camera,
    tf: &TransferFunction,
    method: Method,
    opts: &GpuRenderOptions,
) -> Result<GpuRender> {
    let ctx = scene.ctx;
    let mut timings = StageTimings {
        resident_bytes_per_tet: scene.gmesh.bytes_per_tet(),
        tets: scene.mesh.tets.len(),
        ..Default::default()
    };
    let visible = visible_order(scene, cam, tf, method, opts, &mut timings)?;
    let allocations_before = scene.pass2.allocations;

    let t = Instant::now();
    let table = match scene.tf_table.take() {
        Some(mut t) if t.texels() == opts.tf_texels => {
            t.update(ctx, tf)?;
            t
        }
        _ => {
            scene.pass2.allocations += 1;
            TfTable::new(ctx, tf, opts.tf_texels)?
        }
    };
    let preint = preint_table(
        ctx,
        &scene.gmesh,
        tf,
        method,
        opts.tf_texels,
        opts.preint.as_deref(),
    )?;
    timings.tables = t.elapsed().as_secs_f64();

    let other_psi;
    let renderer = if opts.psi_size == tables::PSI_SIDE {
        &ctx.pipelines().renderer
    } else {
        other_psi =
            Renderer::with_psi_table(ctx, &tables::psi_table(opts.psi_size), opts.psi_size)?;
        &other_psi
    };
    let frame = pass2::Pass2Frame {
        mesh: &scene.gmesh,
        tf: &table,
        method,
        preint: preint.as_ref(),
        draw: opts.draw,
        floor: opts.floor,
    };
    let drawn = visible.drawn();
    let pass1 = &ctx.pipelines().pass1;
    // Pass 1 and pass 2 window by window of the drawn order, so that the records and
    // the draw's lists held at once are one window's, whatever the mesh's size; the
    // windows are consecutive slices of the back-to-front order and each blends over
    // the last, so the image is that of one pass over the whole order.
    let window = opts
        .window_tets
        .unwrap_or(WINDOW_TETS.min(pass1.chunk_tets))
        .max(1);
    let windows = drawn.len().div_ceil(window).max(1);
    let (mut pass1_gpu, mut pass2_gpu, mut compact_gpu) = (Some(0.0), Some(0.0), Some(0.0));
    let mut allocations = 0;
    for wi in 0..windows {
        let first = wi * window;
        let n = window.min(drawn.len() - first);
        let t = Instant::now();
        let records = pass1.run_reusing(
            ctx,
            &scene.gmesh,
            cam,
            drawn.window(first, n),
            scene.pass1.take(),
        )?;
        timings.pass1 += t.elapsed().as_secs_f64();
        pass1_gpu = add_seconds(pass1_gpu, records.gpu_seconds);
        timings.chunks += records.chunks.len();
        allocations += records.allocations;
        let t2 = renderer.draw(ctx, &frame, &records, &mut scene.pass2, wi == 0)?;
        timings.pass2 += t2.wall;
        pass2_gpu = add_seconds(pass2_gpu, t2.gpu);
        compact_gpu = add_seconds(compact_gpu, t2.compact_gpu);
        timings.triangles += t2.triangles;
        scene.pass1 = Some(records);
    }
    let (image, readback) = renderer.read_image(ctx, &scene.pass2, cam)?;
    timings.readback = readback;
    timings.pass1_gpu = pass1_gpu;
    timings.pass2_gpu = pass2_gpu;
    timings.compact_gpu = compact_gpu;
    timings.allocations = allocations + scene.pass2.allocations - allocations_before;
    let order = visible.into_order(ctx, opts.keep_order)?;
    scene.tf_table = Some(table);
    Ok(GpuRender {
        image,
        order,
        timings,
        adapter: ctx.adapter.clone(),
    })
}

/// Tets per window of a frame by default: 2¹⁸, so that the window's records, draw hints
/// and compaction lists hold ≈ 32 MB. Measured on lavapipe (ML-127, 10 M tets, 512²):
/// windows of 2²⁰ tets 866 MB peak RSS, 2¹⁸ 796 MB in the same frame time, 2¹⁶ 717 MB
/// but 38 % slower (each window waits for its pass 1 and its pass 2).
const WINDOW_TETS: u32 = 1 << 18;

/// The sum of two device-clock figures, `None` where either is unknown.
fn add_seconds(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? + b?)
}

/// A frame's visibility order: of all tets, and of the drawn ones where pass 1 reads
/// them (host memory, or the GPU sort's buffer).
struct Visible {
    /// All tets, back to front (host sort or a caller's order; empty for a GPU sort).
    order: Vec<u32>,
    /// The drawn tets of `order` where the cull left some out.
    culled: Option<Vec<u32>>,
    /// The GPU sort's order (drawn tets first).
    sorted: Option<sort::SortedOrder>,
}

impl Visible {
    fn drawn(&self) -> OrderSource<'_> {
        match &self.sorted {
            Some(s) => OrderSource::Device {
                buffer: s.drawn_buffer(),
                offset: 0,
                count: s.drawn,
            },
            None => OrderSource::Host(self.culled.as_deref().unwrap_or(&self.order)),
        }
    }

    /// The order of all tets (read back from a GPU sort) where `keep`, else empty.
    fn into_order(self, ctx: &GpuDevice, keep: bool) -> Result<Vec<u32>> {
        match self.sorted {
            _ if !keep => Ok(Vec::new()),
            Some(s) => s.read_order(ctx),
            None => Ok(self.order),
        }
    }
}

/// What the empty-space cull of a render with these options tests each tet against:
/// `None` where it culls nothing (`cull_empty` off, or a TF without τ = 0 anywhere).
pub fn empty_space(
    tf: &TransferFunction,
    method: Method,
    opts: &GpuRenderOptions,
) -> Result<Option<cull::EmptySpace>> {
    if !opts.cull_empty {
        return Ok(None);
    }
    let grid = (method == Method::PreIntegrated).then(|| cull::PreintGrid {
        n_s: opts.preint.as_ref().map_or_else(
            || opts.tf_texels.clamp(2, tables::PREINT_SCALARS),
            |p| p.n_s,
        ),
    });
    let space = if method.reads_control_points() {
        cull::EmptySpace::for_control_points(tf)
    } else {
        cull::EmptySpace::for_tf(tf, opts.tf_texels, grid)?
    };
    Ok(Some(space).filter(|s| !s.culls_nothing()))
}

/// The empty-space cull and the visibility order (host or device). Fills the cull and
/// sort fields of `timings`.
fn visible_order(
    scene: &Scene,
    cam: &Camera,
    tf: &TransferFunction,
    method: Method,
    opts: &GpuRenderOptions,
    timings: &mut StageTimings,
) -> Result<Visible> {
    let (ctx, mesh) = (scene.ctx, scene.mesh);
    let gmesh = &scene.gmesh;
    let t = Instant::now();
    let space = empty_space(tf, method, opts)?;
    let space_seconds = t.elapsed().as_secs_f64();
    // `auto` falls back on the CPU for a mesh the GPU sort cannot hold; `gpu` says why.
    let gpu_sort = opts.order.is_none()
        && match opts.sort {
            SortBackend::Gpu => true,
            SortBackend::Cpu => false,
            SortBackend::Auto => {
                opts.sort.resolve(&ctx.adapter) == SortBackend::Gpu
                    && sort::GpuSort::unsupported(ctx, gmesh.n_tets).is_none()
            }
        };
    if gpu_sort {
        let t = Instant::now();
        let culled = space.as_ref().map(|s| sort::culled_mask(mesh, s));
        timings.cull = space_seconds + t.elapsed().as_secs_f64();
        let t = Instant::now();
        let key = crate::order::CentroidKey::new(mesh, cam);
        let sorted = ctx.pipelines().gpu_sort(ctx).centroid_order(
            ctx,
            gmesh,
            &key,
            culled.as_ref().map(|(m, d)| (&m[..], *d)),
        )?;
        timings.sort = t.elapsed().as_secs_f64();
        timings.gpu_sort = true;
        timings.drawn = sorted.drawn as usize;
        return Ok(Visible {
            order: Vec::new(),
            culled: None,
            sorted: Some(sorted),
        });
    }
    let t = Instant::now();
    let order = match &opts.order {
        Some(o) => {
            check_order(o, mesh.tets.len())?;
            o.clone()
        }
        None => crate::order::centroid_order(mesh, cam),
    };
    timings.sort = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let culled = space.map(|space| cull::cull_order(mesh, &order, &space));
    timings.drawn = culled.as_ref().map_or(order.len(), Vec::len);
    timings.cull = space_seconds + t.elapsed().as_secs_f64();
    Ok(Visible {
        order,
        culled,
        sorted: None,
    })
}

fn check_order(order: &[u32], n: usize) -> Result<()> {
    if order.len() != n {
        return Err(GpuError::OrderLength {
            entries: order.len(),
            tets: n,
        });
    }
    let mut seen = vec![false; n];
    for (i, &t) in order.iter().enumerate() {
        match seen.get_mut(t as usize) {
            Some(s) if !*s => *s = true,
            _ => return Err(GpuError::OrderEntry { index: i, tet: t }),
        }
    }
    Ok(())
}

/// Pass-1 records in tet-id order (pass 1 run over the identity order): the L1 check's
/// input.
pub fn dump_records(ctx: &GpuContext, mesh: &TetMesh, cam: &Camera) -> Result<Vec<TetRecordGpu>> {
    let gmesh = GpuMesh::upload(ctx, mesh)?;
    let identity: Vec<u32> = (0..mesh.tets.len() as u32).collect();
    read_records(
        ctx,
        &ctx.pipelines().pass1.run(ctx, &gmesh, cam, &identity)?,
    )
}

/// All records of a pass-1 output, in its order.
pub fn read_records(ctx: &GpuDevice, out: &Pass1Output) -> Result<Vec<TetRecordGpu>> {
    let mut all = Vec::new();
    for c in &out.chunks {
        // Reused buffers may hold more than this view's `count` records.
        let size = c.count as u64 * std::mem::size_of::<TetRecordGpu>() as u64;
        let bytes = readback::read_buffer_range(ctx, &c.records, size)?;
        all.extend_from_slice(&bytemuck::pod_collect_to_vec::<u8, TetRecordGpu>(&bytes));
    }
    Ok(all)
}
