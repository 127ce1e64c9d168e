//! Pass 1 (compute): per chunk of the visibility order, classify the chunk's tets into
//! per-tet records and copy their vertex ids into record order for pass 2, reading the
//! resident tet buffer one binding-sized page per dispatch.

use super::api;
use super::bind::{self, params_entry, storage_entry};
use super::context::GpuDevice;
use super::layout::{CameraUniform, Pass1Params, TetRecordGpu, PASS1_WORKGROUP_SIZE};
use super::upload::GpuMesh;
use super::Result;
use ptkit_reference::Camera;

/// Most tets one chunk holds: 1M records = 48 MB, well inside lavapipe's 128 MiB
/// binding, and 1M / 64 workgroups stays under the 65535 dispatch limit.
pub const MAX_CHUNK_TETS: u32 = 1 << 20;
const RECORD_BYTES: u64 = std::mem::size_of::<TetRecordGpu>() as u64;

fn compute_pipeline(
    ctx: &GpuDevice,
    label: &str,
    source: String,
    entry: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> (api::ComputePipeline, api::BindGroupLayout) {
    let module = ctx
        .device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
    let bgl = ctx
        .device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries,
        });
    let layout = ctx
        .device
        .create_pipeline_layout(&api::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[&bgl],
        });
    let pipeline = ctx
        .device
        .create_compute_pipeline(&api::ComputePipelineDescriptor {
            label: Some(label),
            layout: &layout,
            module: &module,
            entry_point: entry,
            constants: &[],
        });
    (pipeline, bgl)
}

/// The classification table as pass 1 binds it (81 packed rows of 4 bytes).
fn table_bytes() -> &'static [u8] {
    bytemuck::cast_slice(crate::table::packed_classification_table())
}

/// Pipelines and constant buffers of pass 1, built once per context.
pub struct Pass1 {
    classify: api::ComputePipeline,
    classify_bgl: api::BindGroupLayout,
    table: api::Buffer,
    pub chunk_tets: u32,
}

/// Where pass 1 reads the visibility order from.
#[derive(Clone, Copy)]
pub enum OrderSource<'a> {
    /// Tet ids in host memory, uploaded chunk by chunk.
    Host(&'a [u32]),
    /// `count` tet ids of a GPU buffer (`COPY_SRC`), e.g. the GPU sort's, from entry
    /// `offset` on.
    Device {
        buffer: &'a api::Buffer,
        offset: u32,
        count: u32,
    },
}

impl<'a> OrderSource<'a> {
    /// Entries it holds.
    pub fn len(&self) -> u32 {
        match self {
            OrderSource::Host(o) => o.len() as u32,
            OrderSource::Device { count, .. } => *count,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Its `n` entries from entry `first` on.
    pub fn window(self, first: u32, n: u32) -> OrderSource<'a> {
        debug_assert!(first as u64 + n as u64 <= self.len() as u64);
        match self {
            OrderSource::Host(o) => OrderSource::Host(&o[first as usize..(first + n) as usize]),
            OrderSource::Device { buffer, offset, .. } => OrderSource::Device {
                buffer,
                offset: offset + first,
                count: n,
            },
        }
    }
}

/// One chunk's output: its tets (in record order) and its records. The buffers may
/// be larger than `count` entries when they are reused from a larger chunk
/// ([`Pass1::run_reusing`]); only the first `count` are this view's.
pub struct Pass1Chunk {
    pub first: u32,
    pub count: u32,
    pub tets: api::Buffer,
    pub records: api::Buffer,
    /// Pass 2's draw hints per record (`DRAW_*` in `shaders/common.wgsl`: hull winding,
    /// off the viewport), one u32 each.
    pub draw_flags: api::Buffer,
    /// Entries the buffers hold.
    capacity: u32,
    order: api::Buffer,
    /// One parameter block per page of the tet buffer.
    params: Vec<api::Buffer>,
}

/// Pass 1's records for one view, chunk by chunk in visibility order (farthest
/// first). Kept so that a TF or method change redraws without redoing pass 1.
pub struct Pass1Output {
    pub chunks: Vec<Pass1Chunk>,
    pub camera: Camera,
    /// Pass 1 on the device's clock (timestamp queries), summed over the
    /// chunks, where the device has them.
    pub gpu_seconds: Option<f64>,
    /// Buffers and query sets this run created (0 when it reused a previous run's).
    pub allocations: usize,
    stamps: Option<Pass1Stamps>,
}

/// Pass 1's timestamp queries: two per chunk, their resolve and read-back buffers.
struct Pass1Stamps {
    set: api::QuerySet,
    resolved: api::Buffer,
    staging: api::Buffer,
    count: u32,
}

impl Pass1Stamps {
    fn new(ctx: &GpuDevice, count: u32) -> Pass1Stamps {
        let buffer = |usage| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass1 timestamps"),
                size: count as u64 * 8,
                usage,
                mapped_at_creation: false,
            })
        };
        Pass1Stamps {
            set: ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass1 timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count,
            }),
            resolved: buffer(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            staging: buffer(wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST),
            count,
        }
    }
}

/// Submits `enc` and waits; with `stamps`, resolves their first `count` slots and
/// returns the device seconds between each chunk's pair.
fn resolve_seconds(
    ctx: &GpuDevice,
    mut enc: api::CommandEncoder,
    stamps: Option<&Pass1Stamps>,
    count: u32,
) -> Result<Option<f64>> {
    match stamps {
        Some(s) if count > 0 => {
            let size = count as u64 * 8;
            enc.resolve_query_set(&s.set, 0..count, &s.resolved, 0);
            enc.copy_buffer_to_buffer(&s.resolved, 0, &s.staging, 0, size);
            ctx.queue.submit([enc.finish()]);
            let bytes = super::readback::map_read_range(ctx, &s.staging, size)?;
            let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes);
            let period_ns = ctx.queue.get_timestamp_period() as f64;
            let ticks_sum: u64 = ticks
                .chunks_exact(2)
                .map(|p| p[1].saturating_sub(p[0]))
                .sum();
            Ok(Some(ticks_sum as f64 * period_ns * 1e-9))
        }
        _ => {
            ctx.queue.submit([enc.finish()]);
            ctx.wait()?;
            Ok(None)
        }
    }
}

impl Pass1Output {
    /// Transient bytes held for this view (tets in record order, records, draw hints).
    pub fn bytes(&self) -> u64 {
        self.chunks
            .iter()
            .map(|c| c.tets.size() + c.records.size() + c.draw_flags.size())
            .sum()
    }
}

impl Pass1 {
    pub fn new(ctx: &GpuDevice) -> Pass1 {
        Self::with_chunk(ctx, MAX_CHUNK_TETS)
    }

    /// Chunks of at most `max_chunk` tets (capped by the adapter's limits).
    pub fn with_chunk(ctx: &GpuDevice, max_chunk: u32) -> Pass1 {
        let cs = wgpu::ShaderStages::COMPUTE;
        let (classify, classify_bgl) = compute_pipeline(
            ctx,
            "pass1_classify",
            ctx.shaders().pass1.clone(),
            "classify_main",
            &[
                params_entry(0, cs),
                storage_entry(1, true, cs),
                storage_entry(2, true, cs),
                storage_entry(3, true, cs),
                storage_entry(4, true, cs),
                storage_entry(5, false, cs),
                storage_entry(6, false, cs),
                storage_entry(7, false, cs),
            ],
        );
        let max_binding = ctx.max_storage_binding();
        let chunk_tets = max_chunk
            .clamp(1, MAX_CHUNK_TETS)
            .min((max_binding / RECORD_BYTES) as u32)
            .min(
                ctx.limits
                    .max_compute_workgroups_per_dimension
                    .saturating_mul(PASS1_WORKGROUP_SIZE),
            );
        let table = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("classification table"),
                contents: table_bytes(),
                usage: wgpu::BufferUsages::STORAGE,
            });
        Pass1 {
            classify,
            classify_bgl,
            table,
            chunk_tets,
        }
    }

    /// Records for every tet of `order`, chunked; `order` holds tet ids.
    pub fn run(
        &self,
        ctx: &GpuDevice,
        mesh: &GpuMesh,
        cam: &Camera,
        order: &[u32],
    ) -> Result<Pass1Output> {
        self.run_reusing(ctx, mesh, cam, OrderSource::Host(order), None)
    }

    /// As [`Pass1::run`], with the order in host memory or already on the GPU.
    pub fn run_from(
        &self,
        ctx: &GpuDevice,
        mesh: &GpuMesh,
        cam: &Camera,
        order: OrderSource<'_>,
    ) -> Result<Pass1Output> {
        self.run_reusing(ctx, mesh, cam, order, None)
    }

    /// [`Pass1::run`] writing into the buffers of a previous output where they are
    /// large enough (same mesh paging), so a second frame creates no buffers.
    pub fn run_reusing(
        &self,
        ctx: &GpuDevice,
        mesh: &GpuMesh,
        cam: &Camera,
        order: OrderSource<'_>,
        previous: Option<Pass1Output>,
    ) -> Result<Pass1Output> {
        let camera = CameraUniform::in_frame(cam, &mesh.frame);
        let total = order.len();
        let dev = &ctx.device;
        let pages = mesh.n_tets.div_ceil(mesh.page_tets.max(1)).max(1) as usize;
        let (mut spare, previous_stamps) = match previous {
            Some(p) => (p.chunks, p.stamps),
            None => (Vec::new(), None),
        };
        spare.reverse();
        let n_chunks = total.div_ceil(self.chunk_tets) as usize;
        // Two timestamps per chunk: before its first page's dispatch, after its last.
        let mut allocations = 0;
        let count = (2 * n_chunks as u32).min(wgpu::QUERY_SET_MAX_QUERIES);
        let stamps = match previous_stamps {
            Some(s) if s.count >= count => Some(s),
            _ if ctx.adapter_has_timestamps && n_chunks > 0 => {
                allocations += 3;
                Some(Pass1Stamps::new(ctx, count))
            }
            _ => None,
        };
        let mut chunks = Vec::with_capacity(n_chunks);
        let mut enc = dev.create_command_encoder(&Default::default());
        for ci in 0..n_chunks {
            let first = ci as u32 * self.chunk_tets;
            let n = self.chunk_tets.min(total - first);
            let chunk = match spare.pop() {
                Some(c) if c.capacity >= n && c.params.len() == pages => Pass1Chunk {
                    first,
                    count: n,
                    ..c
                },
                _ => {
                    allocations += 4 + pages;
                    self.new_chunk(ctx, first, n, pages)
                }
            };
            match order {
                OrderSource::Host(o) => ctx.queue.write_buffer(
                    &chunk.order,
                    0,
                    bytemuck::cast_slice(&o[first as usize..(first + n) as usize]),
                ),
                // A copy, not a binding offset: chunk starts need not meet the storage
                // offset alignment.
                OrderSource::Device { buffer, offset, .. } => enc.copy_buffer_to_buffer(
                    buffer,
                    (offset + first) as u64 * 4,
                    &chunk.order,
                    0,
                    n as u64 * 4,
                ),
            }
            let stamp = |k: u32| {
                stamps
                    .as_ref()
                    .map(|s| (&s.set, 2 * ci as u32 + k))
                    .filter(|&(_, i)| i < count)
            };
            self.encode_chunk(ctx, &mut enc, mesh, camera, &chunk, [stamp(0), stamp(1)]);
            // One submission per chunk (as before reuse): the queue's staged writes
            // for a chunk (order, parameter blocks) are held only until its submission.
            let done = std::mem::replace(&mut enc, dev.create_command_encoder(&Default::default()));
            ctx.queue.submit([done.finish()]);
            chunks.push(chunk);
        }
        let gpu_seconds = resolve_seconds(ctx, enc, stamps.as_ref(), count)?;
        Ok(Pass1Output {
            chunks,
            camera: *cam,
            gpu_seconds,
            allocations,
            stamps,
        })
    }

    /// One chunk's dispatches, one per page of the resident tet buffer; `stamps` are the
    /// query slots written before the first page and after the last, where timed.
    fn encode_chunk(
        &self,
        ctx: &GpuDevice,
        enc: &mut api::CommandEncoder,
        mesh: &GpuMesh,
        camera: CameraUniform,
        chunk: &Pass1Chunk,
        stamps: [Option<(&api::QuerySet, u32)>; 2],
    ) {
        let pages = chunk.params.len();
        let groups = chunk.count.div_ceil(PASS1_WORKGROUP_SIZE);
        let mut page_first = 0u32;
        for page in 0..pages {
            let page_len = mesh.page_tets.min(mesh.n_tets - page_first);
            ctx.queue.write_buffer(
                &chunk.params[page],
                0,
                bytemuck::bytes_of(&Pass1Params {
                    camera,
                    count: chunk.count,
                    page_first,
                    page_len,
                    _pad: 0,
                }),
            );
            let bg = ctx.device.create_bind_group(&api::BindGroupDescriptor {
                label: Some("pass1"),
                layout: &self.classify_bgl,
                entries: &[
                    bind::buffer(0, &chunk.params[page]),
                    bind::buffer(1, &mesh.vertices),
                    bind::tet_page(2, &mesh.tets, page_first, page_len),
                    bind::buffer(3, &self.table),
                    bind::buffer(4, &chunk.order),
                    bind::buffer(5, &chunk.records),
                    bind::buffer(6, &chunk.tets),
                    bind::buffer(7, &chunk.draw_flags),
                ],
            });
            let begin = if page == 0 { stamps[0] } else { None };
            let end = if page + 1 == pages { stamps[1] } else { None };
            let mut pass = enc.begin_compute_pass((begin.is_some() || end.is_some()).then(|| {
                api::PassTimestampWrites {
                    query_set: begin.or(end).expect("one of them").0,
                    beginning_of_pass_write_index: begin.map(|(_, i)| i),
                    end_of_pass_write_index: end.map(|(_, i)| i),
                }
            }));
            pass.set_pipeline(&self.classify);
            pass.set_bind_group(0, &bg);
            pass.dispatch_workgroups(groups, 1, 1);
            drop(pass);
            page_first += page_len;
        }
    }

    fn new_chunk(&self, ctx: &GpuDevice, first: u32, n: u32, pages: usize) -> Pass1Chunk {
        let dev = &ctx.device;
        let storage = |label, size: u64, extra| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE | extra,
                mapped_at_creation: false,
            })
        };
        let params_block = |size: usize| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass1 params"),
                size: size as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let params: Vec<api::Buffer> = (0..pages)
            .map(|_| params_block(std::mem::size_of::<Pass1Params>()))
            .collect();
        Pass1Chunk {
            first,
            count: n,
            tets: storage("chunk tets", n as u64 * 16, wgpu::BufferUsages::COPY_SRC),
            records: storage(
                "records",
                n as u64 * RECORD_BYTES,
                wgpu::BufferUsages::COPY_SRC,
            ),
            draw_flags: storage("draw flags", n as u64 * 4, wgpu::BufferUsages::empty()),
            capacity: n,
            order: storage("chunk order", n as u64 * 4, wgpu::BufferUsages::COPY_DST),
            params,
        }
    }
}
