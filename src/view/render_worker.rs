//! The GPU render thread: owns the headless [`GpuContext`] and the resident mesh, draws
//! the latest request, and keeps pass 1's records so that a TF or method change redraws
//! with pass 2 only (the Ψ table is built once per context: partial pre-integration's
//! point is that a TF edit changes the 1-D TF table and nothing else; with
//! split-partial-pre it changes the control-point buffer and nothing else).

use super::{Result, ViewError};
use crate::gpu::{self, GpuContext, GpuMesh, Pass1Output};
use crate::order::{Order, OrderOptions};
use crate::{Camera, Image, Method, TetMesh, TransferFunction};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::Arc;
use std::time::Instant;

/// What to draw.
#[derive(Clone, Debug)]
pub struct RenderRequest {
    pub serial: u64,
    pub camera: Camera,
    pub tf: TransferFunction,
    pub method: Method,
    pub order: Order,
    pub tf_texels: usize,
}

/// Wall seconds of one frame's stages (each ended by a queue wait, as in `render_gpu`).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct FrameTimes {
    pub sort: f64,
    pub pass1: f64,
    pub tables: f64,
    pub pass2: f64,
    pub readback: f64,
    pub total: f64,
    /// Pass 1 was reused (same camera and order): a TF or method edit.
    pub pass1_reused: bool,
}

/// One drawn image and what it was drawn from.
pub struct Frame {
    pub request: RenderRequest,
    pub image: Image,
    /// The order pass 2 drew (every tet, back to front): the oracle's L2 reference
    /// composites in this order.
    pub order: Arc<Vec<u32>>,
    /// The pre-integration table the GPU read (method pre-integrated), shared with the
    /// oracle so that L2 compares against the same table.
    pub preint: Option<Arc<ptkit_reference::preint::PreIntTable>>,
    pub times: FrameTimes,
    pub tets: usize,
}

pub enum RenderEvent {
    Frame(Box<Frame>),
    /// A frame that could not be drawn (serial 0: the mesh could not be uploaded).
    Error {
        serial: u64,
        error: ViewError,
    },
}

struct Pass1Cache {
    camera: Camera,
    order_kind: Order,
    order: Arc<Vec<u32>>,
    records: Pass1Output,
}

/// Runs until `requests` closes. `notify` is called after every event is sent (the
/// window wakes up on it).
pub fn run(
    ctx: GpuContext,
    mesh: Arc<TetMesh>,
    requests: Receiver<RenderRequest>,
    events: Sender<RenderEvent>,
    notify: impl Fn(),
) {
    let gmesh = match GpuMesh::upload(&ctx, &mesh) {
        Ok(g) => g,
        Err(e) => {
            let _ = events.send(RenderEvent::Error {
                serial: 0,
                error: ViewError::Upload { cause: e },
            });
            notify();
            return;
        }
    };
    let mut cache: Option<Pass1Cache> = None;
    let mut tables = TfTables::default();
    while let Ok(mut req) = requests.recv() {
        // Only the newest request matters: the window sends one per changed frame.
        while let Ok(newer) = requests.try_recv() {
            req = newer;
        }
        let serial = req.serial;
        let event = match draw(&ctx, &mesh, &gmesh, &mut cache, &mut tables, req) {
            Ok(f) => RenderEvent::Frame(Box::new(f)),
            Err(error) => RenderEvent::Error { serial, error },
        };
        if events.send(event).is_err() {
            return;
        }
        notify();
    }
}

/// The TF on the GPU, kept between frames: the 1-D table and the control points, each
/// with the TF it was last written for. A TF edit with split-partial-pre rewrites the
/// node buffer only (that method reads nothing else of the TF); the table catches up
/// when a table method is drawn.
#[derive(Default)]
struct TfTables {
    table: Option<gpu::TfTable>,
    texels_for: Option<TransferFunction>,
    nodes_for: Option<TransferFunction>,
}

impl TfTables {
    fn prepare(
        &mut self,
        ctx: &GpuContext,
        tf: &TransferFunction,
        method: Method,
        texels: usize,
    ) -> gpu::Result<&gpu::TfTable> {
        let table = match self.table.take() {
            Some(t) if t.texels() == texels => t,
            _ => {
                self.texels_for = Some(tf.clone());
                self.nodes_for = Some(tf.clone());
                return Ok(self.table.insert(gpu::TfTable::new(ctx, tf, texels)?));
            }
        };
        let table = self.table.insert(table);
        if method.reads_control_points() {
            if self.nodes_for.as_ref() != Some(tf) {
                table.update_nodes(ctx, tf);
                self.nodes_for = Some(tf.clone());
            }
        } else if self.texels_for.as_ref() != Some(tf) {
            table.update(ctx, tf)?;
            self.texels_for = Some(tf.clone());
            self.nodes_for = Some(tf.clone());
        }
        Ok(table)
    }
}

fn draw(
    ctx: &GpuContext,
    mesh: &TetMesh,
    gmesh: &GpuMesh,
    cache: &mut Option<Pass1Cache>,
    tables: &mut TfTables,
    req: RenderRequest,
) -> Result<Frame> {
    let t0 = Instant::now();
    let mut times = FrameTimes::default();
    let reuse = cache
        .as_ref()
        .is_some_and(|c| c.camera == req.camera && c.order_kind == req.order);
    if !reuse {
        // Free the old records before pass 1 allocates new ones.
        *cache = None;
        let t = Instant::now();
        let order =
            crate::order::visibility_order(req.order, mesh, &req.camera, &OrderOptions::default())?
                .order;
        times.sort = t.elapsed().as_secs_f64();
        let t = Instant::now();
        // No empty-space cull: it depends on the TF, and these records must serve every
        // TF edit (docs/gpu.md "Empty-space culling"; the cull changes no pixel).
        let records = ctx.pipelines().pass1.run(ctx, gmesh, &req.camera, &order)?;
        ctx.wait()?;
        times.pass1 = t.elapsed().as_secs_f64();
        *cache = Some(Pass1Cache {
            camera: req.camera,
            order_kind: req.order,
            order: Arc::new(order),
            records,
        });
    }
    times.pass1_reused = reuse;
    let Some(c) = cache.as_ref() else {
        return Err(ViewError::Internal {
            what: "pass-1 cache missing after pass 1",
        });
    };
    let t = Instant::now();
    let preint = (req.method == Method::PreIntegrated)
        .then(|| -> Result<_> {
            let seen = req.tf.table_tf(req.tf_texels)?;
            Ok(Arc::new(gpu::tables::preint_for(
                &seen,
                req.tf_texels,
                mesh,
            )))
        })
        .transpose()?;
    let preint_gpu = gpu::preint_table(
        ctx,
        gmesh,
        &req.tf,
        req.method,
        req.tf_texels,
        preint.as_deref(),
    )?;
    let table = tables.prepare(ctx, &req.tf, req.method, req.tf_texels)?;
    times.tables = t.elapsed().as_secs_f64();
    let (image, t2) = ctx.pipelines().renderer.render_timed(
        ctx,
        gmesh,
        &c.records,
        table,
        req.method,
        preint_gpu.as_ref(),
    )?;
    times.pass2 = t2.wall;
    times.readback = t2.readback;
    times.total = t0.elapsed().as_secs_f64();
    Ok(Frame {
        image,
        order: c.order.clone(),
        preint,
        times,
        tets: mesh.num_tets(),
        request: req,
    })
}
