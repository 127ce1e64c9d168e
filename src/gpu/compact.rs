//! Compacted draw: before pass 2's render pass, three small compute dispatches per
//! chunk write the index buffer of the fan triangles the chunk's tets need, in
//! visibility order, and the indexed indirect draw's index count
//! (`shaders/pass2_compact.wgsl`). Pass 2 then sends Σ n_tri triangles instead of 4 per
//! tet and shades each of a fan's (at most five) vertices once instead of once per
//! triangle corner. The hull's winding and whether a fan lies off the viewport come
//! from pass 1's draw hints; with `frustum`, tets whose fan lies outside the viewport
//! get no triangles (docs/gpu.md "Compacted draw").

use super::api;
use super::bind::{self, params_entry, storage_entry};
use super::context::GpuDevice;
use super::layout::{CompactParams, SCAN_GROUP};
use super::pass1::Pass1Chunk;

/// Fan triangles per tet at most (class 2).
const MAX_TRIANGLES: u64 = 4;
/// `wgpu::util::DrawIndexedIndirectArgs`: five u32.
const DRAW_ARGS_BYTES: u64 = 20;

/// The compaction's pipelines, built once per renderer (from the same pass-2 source,
/// so `ptkit check --shaders` edits reach both).
pub struct Compactor {
    count: api::ComputePipeline,
    scan_blocks: api::ComputePipeline,
    scatter: api::ComputePipeline,
    bgl0: api::BindGroupLayout,
    bgl1: api::BindGroupLayout,
}

/// One chunk's compaction buffers, kept across frames while large enough.
pub struct CompactBuffers {
    capacity: u32,
    params: api::Buffer,
    scan: api::Buffer,
    blocks: api::Buffer,
    /// The draw's index buffer: three vertex ids per fan triangle drawn (record r's
    /// thick vertex is 5r, its fan slot j 5r + 1 + j).
    pub indices: api::Buffer,
    /// `DrawIndexedIndirectArgs` of the chunk's draw.
    pub args: api::Buffer,
}

impl CompactBuffers {
    /// Buffers one [`CompactBuffers`] creates (params, scan, blocks, indices, args).
    pub const BUFFERS: usize = 5;

    pub fn new(ctx: &GpuDevice, capacity: u32) -> CompactBuffers {
        let capacity = capacity.max(1);
        let dev = &ctx.device;
        let buffer = |label, size: u64, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE;
        CompactBuffers {
            capacity,
            params: buffer(
                "compact params",
                std::mem::size_of::<CompactParams>() as u64,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            ),
            scan: buffer("compact scan", capacity as u64 * 4, storage),
            blocks: buffer(
                "compact block sums",
                capacity.div_ceil(SCAN_GROUP) as u64 * 4,
                storage,
            ),
            indices: buffer(
                "compact indices",
                capacity as u64 * MAX_TRIANGLES * 3 * 4,
                storage | wgpu::BufferUsages::INDEX,
            ),
            args: buffer(
                "compact draw args",
                DRAW_ARGS_BYTES,
                storage | wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_SRC,
            ),
        }
    }

    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// Bytes held.
    pub fn bytes(&self) -> u64 {
        self.params.size()
            + self.scan.size()
            + self.blocks.size()
            + self.indices.size()
            + self.args.size()
    }
}

impl Compactor {
    /// `pass2_source`: common.wgsl + pass2_raster.wgsl, as the render pipeline uses it;
    /// the compaction's own code is the context's `pass2_compact.wgsl`.
    pub fn new(ctx: &GpuDevice, pass2_source: &str) -> Compactor {
        let dev = &ctx.device;
        let cs = wgpu::ShaderStages::COMPUTE;
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("pass2_compact"),
            source: wgpu::ShaderSource::Wgsl(
                format!("{pass2_source}\n{}", ctx.shaders().compact).into(),
            ),
        });
        // Of pass 2's group 0 the compaction reads only the records and the draw hints.
        let bgl0 = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("compact group 0"),
            entries: &[storage_entry(3, true, cs), storage_entry(7, true, cs)],
        });
        let bgl1 = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("compact group 1"),
            entries: &[
                params_entry(0, cs),
                storage_entry(1, false, cs),
                storage_entry(2, false, cs),
                storage_entry(3, false, cs),
                storage_entry(4, false, cs),
            ],
        });
        let layout = dev.create_pipeline_layout(&api::PipelineLayoutDescriptor {
            label: Some("compact"),
            bind_group_layouts: &[&bgl0, &bgl1],
        });
        let pipeline = |entry: &str| {
            dev.create_compute_pipeline(&api::ComputePipelineDescriptor {
                label: Some(entry),
                layout: &layout,
                module: &module,
                entry_point: entry,
                constants: &[],
            })
        };
        Compactor {
            count: pipeline("count_main"),
            scan_blocks: pipeline("scan_blocks_main"),
            scatter: pipeline("scatter_main"),
            bgl0,
            bgl1,
        }
    }

    /// Records the chunk's three dispatches into `pass`.
    pub fn encode(
        &self,
        ctx: &GpuDevice,
        pass: &mut api::ComputePass<'_>,
        chunk: &Pass1Chunk,
        bufs: &CompactBuffers,
        frustum: bool,
    ) {
        debug_assert!(chunk.count <= bufs.capacity);
        if chunk.count == 0 {
            return;
        }
        ctx.queue.write_buffer(
            &bufs.params,
            0,
            bytemuck::bytes_of(&CompactParams {
                count: chunk.count,
                frustum: frustum as u32,
                _pad: [0; 2],
            }),
        );
        let dev = &ctx.device;
        let g0 = dev.create_bind_group(&api::BindGroupDescriptor {
            label: Some("compact group 0"),
            layout: &self.bgl0,
            entries: &[
                bind::buffer(3, &chunk.records),
                bind::buffer(7, &chunk.draw_flags),
            ],
        });
        let g1 = dev.create_bind_group(&api::BindGroupDescriptor {
            label: Some("compact group 1"),
            layout: &self.bgl1,
            entries: &[
                bind::buffer(0, &bufs.params),
                bind::buffer(1, &bufs.scan),
                bind::buffer(2, &bufs.blocks),
                bind::buffer(3, &bufs.indices),
                bind::buffer(4, &bufs.args),
            ],
        });
        let groups = chunk.count.div_ceil(SCAN_GROUP);
        pass.set_bind_group(0, &g0);
        pass.set_bind_group(1, &g1);
        pass.set_pipeline(&self.count);
        pass.dispatch_workgroups(groups, 1, 1);
        pass.set_pipeline(&self.scan_blocks);
        pass.dispatch_workgroups(1, 1, 1);
        pass.set_pipeline(&self.scatter);
        pass.dispatch_workgroups(groups, 1, 1);
    }
}
