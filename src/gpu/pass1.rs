//! Pass 1 (compute): per chunk of the visibility order, gather the chunk's tets out of
//! the resident tet buffer (page by page), then classify them into per-tet records.

use super::context::GpuContext;
use super::layout::GatherParams;
use super::shaders;
use super::upload::GpuMesh;
use crate::table_path::{camera_wgsl_in, Pass1Params, TetRecordGpu};
use anyhow::Result;
use ptkit_reference::Camera;
use std::num::NonZeroU64;
use wgpu::util::DeviceExt;

/// Most tets one chunk holds: 1M records = 48 MB, well inside lavapipe's 128 MiB
/// binding, and 1M / 64 workgroups stays under the 65535 dispatch limit.
pub const MAX_CHUNK_TETS: u32 = 1 << 20;
const WORKGROUP: u32 = 64;
const RECORD_BYTES: u64 = std::mem::size_of::<TetRecordGpu>() as u64;

pub(crate) fn storage_entry(
    binding: u32,
    read_only: bool,
    vis: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: vis,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

pub(crate) fn uniform_entry(binding: u32, vis: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: vis,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn compute_pipeline(
    ctx: &GpuContext,
    label: &str,
    source: String,
    entry: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> (wgpu::ComputePipeline, wgpu::BindGroupLayout) {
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
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
    let pipeline = ctx
        .device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(&layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        });
    (pipeline, bgl)
}

/// The classification table as pass 1 binds it (81 rows of 32 bytes).
fn table_bytes() -> &'static [u8] {
    bytemuck::cast_slice(crate::table::classification_table())
}

/// Pipelines and constant buffers of pass 1, built once per context.
pub struct Pass1 {
    gather: wgpu::ComputePipeline,
    gather_bgl: wgpu::BindGroupLayout,
    classify: wgpu::ComputePipeline,
    classify_bgl: wgpu::BindGroupLayout,
    table: wgpu::Buffer,
    /// 0, 1, 2, …: the order pass 1 reads once a chunk's tets are gathered.
    identity: wgpu::Buffer,
    pub chunk_tets: u32,
}

/// Where pass 1 reads the visibility order from.
#[derive(Clone, Copy)]
pub enum OrderSource<'a> {
    /// Tet ids in host memory, uploaded chunk by chunk.
    Host(&'a [u32]),
    /// The first `count` tet ids of a GPU buffer (`COPY_SRC`), e.g. the GPU sort's.
    Device {
        buffer: &'a wgpu::Buffer,
        count: u32,
    },
}

/// One chunk's output: its tets (in record order) and its records.
pub struct Pass1Chunk {
    pub first: u32,
    pub count: u32,
    pub tets: wgpu::Buffer,
    pub records: wgpu::Buffer,
}

/// Pass 1's records for one view, chunk by chunk in visibility order (farthest
/// first). Kept so that a TF or method change redraws without redoing pass 1.
pub struct Pass1Output {
    pub chunks: Vec<Pass1Chunk>,
    pub camera: Camera,
}

impl Pass1Output {
    /// Transient bytes held for this view (gathered tets + records).
    pub fn bytes(&self) -> u64 {
        self.chunks
            .iter()
            .map(|c| c.tets.size() + c.records.size())
            .sum()
    }
}

impl Pass1 {
    pub fn new(ctx: &GpuContext) -> Pass1 {
        Self::with_chunk(ctx, MAX_CHUNK_TETS)
    }

    /// Chunks of at most `max_chunk` tets (capped by the adapter's limits).
    pub fn with_chunk(ctx: &GpuContext, max_chunk: u32) -> Pass1 {
        let cs = wgpu::ShaderStages::COMPUTE;
        let (gather, gather_bgl) = compute_pipeline(
            ctx,
            "gather_tets",
            shaders::gather_source(),
            "gather_main",
            &[
                uniform_entry(0, cs),
                storage_entry(1, true, cs),
                storage_entry(2, true, cs),
                storage_entry(3, false, cs),
            ],
        );
        let (classify, classify_bgl) = compute_pipeline(
            ctx,
            "pass1_classify",
            ctx.shaders().pass1.clone(),
            "classify_main",
            &[
                uniform_entry(0, cs),
                storage_entry(1, true, cs),
                storage_entry(2, true, cs),
                storage_entry(3, true, cs),
                storage_entry(4, true, cs),
                storage_entry(5, false, cs),
            ],
        );
        let max_binding = ctx.max_storage_binding();
        let chunk_tets = max_chunk
            .clamp(1, MAX_CHUNK_TETS)
            .min((max_binding / RECORD_BYTES) as u32)
            .min(
                ctx.limits
                    .max_compute_workgroups_per_dimension
                    .saturating_mul(WORKGROUP),
            );
        let table = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("classification table"),
                contents: table_bytes(),
                usage: wgpu::BufferUsages::STORAGE,
            });
        let iota: Vec<u32> = (0..chunk_tets).collect();
        let identity = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("identity order"),
                contents: bytemuck::cast_slice(&iota),
                usage: wgpu::BufferUsages::STORAGE,
            });
        Pass1 {
            gather,
            gather_bgl,
            classify,
            classify_bgl,
            table,
            identity,
            chunk_tets,
        }
    }

    /// Records for every tet of `order`, chunked; `order` holds tet ids.
    pub fn run(
        &self,
        ctx: &GpuContext,
        mesh: &GpuMesh,
        cam: &Camera,
        order: &[u32],
    ) -> Result<Pass1Output> {
        self.run_from(ctx, mesh, cam, OrderSource::Host(order))
    }

    /// As [`Pass1::run`], with the order in host memory or already on the GPU.
    pub fn run_from(
        &self,
        ctx: &GpuContext,
        mesh: &GpuMesh,
        cam: &Camera,
        order: OrderSource<'_>,
    ) -> Result<Pass1Output> {
        let camera = camera_wgsl_in(cam, &mesh.frame);
        let mut chunks = Vec::new();
        let total = match order {
            OrderSource::Host(o) => o.len() as u32,
            OrderSource::Device { count, .. } => count,
        };
        for ci in 0..total.div_ceil(self.chunk_tets) {
            let first = ci * self.chunk_tets;
            let n = self.chunk_tets.min(total - first);
            let dev = &ctx.device;
            let mut enc = dev.create_command_encoder(&Default::default());
            let order_buf = match order {
                OrderSource::Host(o) => dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("chunk order"),
                    contents: bytemuck::cast_slice(&o[first as usize..(first + n) as usize]),
                    usage: wgpu::BufferUsages::STORAGE,
                }),
                OrderSource::Device { buffer, .. } => {
                    // A copy, not a binding offset: chunk starts need not meet the
                    // storage offset alignment.
                    let b = dev.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("chunk order"),
                        size: n as u64 * 4,
                        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    });
                    enc.copy_buffer_to_buffer(buffer, first as u64 * 4, &b, 0, n as u64 * 4);
                    b
                }
            };
            let tets = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("chunk tets"),
                size: n as u64 * 16,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let records = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("records"),
                size: n as u64 * RECORD_BYTES,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let groups = n.div_ceil(WORKGROUP);
            let mut page_first = 0u32;
            while page_first < mesh.n_tets {
                let page_len = mesh.page_tets.min(mesh.n_tets - page_first);
                let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("gather params"),
                    contents: bytemuck::bytes_of(&GatherParams {
                        page_first,
                        page_len,
                        count: n,
                        _pad: 0,
                    }),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("gather"),
                    layout: &self.gather_bgl,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: params.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer: &mesh.tets,
                                offset: page_first as u64 * 16,
                                size: NonZeroU64::new(page_len as u64 * 16),
                            }),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: order_buf.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: tets.as_entire_binding(),
                        },
                    ],
                });
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&self.gather);
                pass.set_bind_group(0, &bg, &[]);
                pass.dispatch_workgroups(groups, 1, 1);
                drop(pass);
                page_first += page_len;
            }
            let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("pass1 params"),
                contents: bytemuck::bytes_of(&Pass1Params {
                    camera,
                    first: 0,
                    count: n,
                    _pad: [0; 2],
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("pass1"),
                layout: &self.classify_bgl,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: params.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: mesh.vertices.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: tets.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: self.table.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: self.identity.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: records.as_entire_binding(),
                    },
                ],
            });
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.classify);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
            drop(pass);
            ctx.queue.submit([enc.finish()]);
            chunks.push(Pass1Chunk {
                first,
                count: n,
                tets,
                records,
            });
        }
        ctx.wait()?;
        Ok(Pass1Output {
            chunks,
            camera: *cam,
        })
    }
}
