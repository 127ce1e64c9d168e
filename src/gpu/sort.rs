//! The centroid sort on the GPU (`--sort gpu`): a key pass (`shaders/centroid_keys.wgsl`)
//! and a stable LSD radix sort (`shaders/radix_sort.wgsl`) that leave the visibility
//! order in a GPU buffer for pass 1, with no round trip through the host.
//!
//! The keys are [`CentroidKey`]'s, computed in exact integer arithmetic, so the order
//! is the CPU's `order::centroid_order` entry for entry (ties by tet id: the key pass
//! writes ids in ascending order and every radix pass is stable). With empty-space
//! culling, one more stable pass partitions by a host-made "culled" bit per tet, so
//! the drawn prefix is the CPU's `cull_order(centroid_order)` exactly.

use super::adapters::AdapterSummary;
use super::api;
use super::bind::{self, params_entry, storage_entry};
use super::context::GpuDevice;
use super::cull::{cull_order, EmptySpace};
use super::layout::{CentroidKeyParams, SortParams, KEY_WORKGROUP_SIZE, RADIX_BINS, RADIX_BLOCK};
use super::upload::GpuMesh;
use super::{GpuError, Result};
use crate::order::CentroidKey;
use ptkit_reference::TetMesh;

/// Where the centroid sort runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SortBackend {
    /// rayon on the host, then the order is uploaded chunk by chunk.
    Cpu,
    /// Key pass + radix sort on the device; the order never leaves it.
    Gpu,
    /// By adapter class (docs/orders.md "Sort time against pass 2"): the CPU on
    /// software adapters (lavapipe shares the host's cores, and measured slower
    /// there), the GPU on hardware ones.
    #[default]
    Auto,
}

impl SortBackend {
    pub fn name(self) -> &'static str {
        match self {
            SortBackend::Cpu => "cpu",
            SortBackend::Gpu => "gpu",
            SortBackend::Auto => "auto",
        }
    }

    /// `Cpu` or `Gpu`: `Auto` decided by the adapter's device type.
    pub fn resolve(self, adapter: &AdapterSummary) -> SortBackend {
        match self {
            SortBackend::Auto if adapter.device_type == "Cpu" => SortBackend::Cpu,
            SortBackend::Auto => SortBackend::Gpu,
            b => b,
        }
    }
}

/// Bits of one radix digit: [`RADIX_BINS`] = 2^4 bins per pass.
const DIGIT_BITS: u32 = 4;

/// Pipelines of the key pass and the three radix kernels.
pub struct GpuSort {
    keys: api::ComputePipeline,
    keys_bgl: api::BindGroupLayout,
    histogram: api::ComputePipeline,
    scan: api::ComputePipeline,
    scatter: api::ComputePipeline,
    sort_bgl: api::BindGroupLayout,
}

/// A sorted order resident on the GPU.
pub struct SortedOrder {
    /// All tets, back to front: the centroid order.
    pub order: api::Buffer,
    /// The order with culled tets moved (stably) behind the drawn ones; `None` when
    /// nothing was culled (then it is `order`).
    partitioned: Option<api::Buffer>,
    pub tets: u32,
    /// Leading entries of [`SortedOrder::drawn`] that are drawn.
    pub drawn: u32,
}

impl SortedOrder {
    /// The buffer whose first [`SortedOrder::drawn`] entries pass 1 draws.
    pub fn drawn_buffer(&self) -> &api::Buffer {
        self.partitioned.as_ref().unwrap_or(&self.order)
    }

    /// The whole order, read back to the host (the oracle replays it in `check`).
    pub fn read_order(&self, ctx: &GpuDevice) -> Result<Vec<u32>> {
        Ok(bytemuck::pod_collect_to_vec(&super::readback::read_buffer(
            ctx,
            &self.order,
        )?))
    }

    /// The drawn prefix, read back.
    pub fn read_drawn(&self, ctx: &GpuDevice) -> Result<Vec<u32>> {
        let mut v: Vec<u32> =
            bytemuck::pod_collect_to_vec(&super::readback::read_buffer(ctx, self.drawn_buffer())?);
        v.truncate(self.drawn as usize);
        Ok(v)
    }
}

/// One bit per tet, set where the cull leaves it out, and the count of drawn tets.
pub fn culled_mask(mesh: &TetMesh, space: &EmptySpace) -> (Vec<u32>, u32) {
    let n = mesh.num_tets();
    let identity: Vec<u32> = (0..n as u32).collect();
    let kept = cull_order(mesh, &identity, space);
    let mut mask = vec![u32::MAX; n.div_ceil(32)];
    for &t in &kept {
        mask[t as usize / 32] &= !(1 << (t % 32));
    }
    (mask, kept.len() as u32)
}

fn pipeline(
    ctx: &GpuDevice,
    module: &api::ShaderModule,
    layout: &api::PipelineLayout,
    entry: &str,
) -> api::ComputePipeline {
    ctx.device
        .create_compute_pipeline(&api::ComputePipelineDescriptor {
            label: Some(entry),
            layout,
            module,
            entry_point: entry,
            constants: &[],
        })
}

fn module_and_layout(
    ctx: &GpuDevice,
    label: &str,
    source: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> (api::ShaderModule, api::PipelineLayout, api::BindGroupLayout) {
    let dev = &ctx.device;
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries,
    });
    let layout = dev.create_pipeline_layout(&api::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[&bgl],
    });
    (module, layout, bgl)
}

impl GpuSort {
    pub fn new(ctx: &GpuDevice) -> GpuSort {
        let cs = wgpu::ShaderStages::COMPUTE;
        let (m, layout, keys_bgl) = module_and_layout(
            ctx,
            "centroid_keys",
            &ctx.shaders().centroid_keys,
            &[
                params_entry(0, cs),
                storage_entry(1, true, cs),
                storage_entry(2, true, cs),
                storage_entry(3, false, cs),
                storage_entry(4, false, cs),
            ],
        );
        let keys = pipeline(ctx, &m, &layout, "keys_main");
        let (m, layout, sort_bgl) = module_and_layout(
            ctx,
            "radix_sort",
            &ctx.shaders().radix_sort,
            &[
                params_entry(0, cs),
                storage_entry(1, true, cs),
                storage_entry(2, true, cs),
                storage_entry(3, false, cs),
                storage_entry(4, false, cs),
                storage_entry(5, false, cs),
                storage_entry(6, true, cs),
            ],
        );
        GpuSort {
            keys,
            keys_bgl,
            histogram: pipeline(ctx, &m, &layout, "histogram_main"),
            scan: pipeline(ctx, &m, &layout, "scan_main"),
            scatter: pipeline(ctx, &m, &layout, "scatter_main"),
            sort_bgl,
        }
    }

    /// Why a mesh of `n` tets cannot be sorted here (one binding per key array and
    /// one workgroup per 4096-element block), or `None`.
    pub fn unsupported(ctx: &GpuDevice, n: u32) -> Option<String> {
        let bytes = n as u64 * 4;
        if bytes > ctx.max_storage_binding() {
            return Some(format!(
                "{n} sort keys ({bytes} bytes) exceed one storage binding of adapter {}",
                ctx.adapter.name
            ));
        }
        let blocks = n.div_ceil(RADIX_BLOCK);
        if blocks > ctx.limits.max_compute_workgroups_per_dimension {
            return Some(format!(
                "{n} tets need {blocks} radix workgroups, more than the adapter dispatches"
            ));
        }
        None
    }

    /// The centroid order of `mesh` (resident as `gmesh`) under `key`, and with
    /// `culled` (from [`culled_mask`]) the drawn tets first.
    pub fn centroid_order(
        &self,
        ctx: &GpuDevice,
        gmesh: &GpuMesh,
        key: &CentroidKey,
        culled: Option<(&[u32], u32)>,
    ) -> Result<SortedOrder> {
        let n = gmesh.n_tets;
        if let Some(why) = Self::unsupported(ctx, n) {
            return Err(GpuError::SortUnsupported { why });
        }
        let bufs = SortBuffers::new(ctx, n, culled.map(|c| c.0));
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        self.encode_keys(ctx, &mut enc, gmesh, key, &bufs);
        let partition = culled.is_some_and(|c| c.1 < n);
        self.encode_radix_passes(ctx, &mut enc, &bufs, partition);
        ctx.queue.submit([enc.finish()]);
        ctx.wait()?;
        let [sorted, partitioned] = bufs.vals;
        Ok(SortedOrder {
            order: sorted,
            partitioned: partition.then_some(partitioned),
            tets: n,
            drawn: culled.map_or(n, |c| c.1),
        })
    }

    /// The key pass, page by page of the resident tet buffer: keys and tet ids into
    /// the first (key, value) pair of `bufs`.
    fn encode_keys(
        &self,
        ctx: &GpuDevice,
        enc: &mut api::CommandEncoder,
        gmesh: &GpuMesh,
        key: &CentroidKey,
        bufs: &SortBuffers,
    ) {
        let dev = &ctx.device;
        let n = gmesh.n_tets;
        let mut page_first = 0u32;
        while page_first < n {
            let page_len = gmesh.page_tets.min(n - page_first);
            let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("centroid key params"),
                contents: bytemuck::bytes_of(&CentroidKeyParams {
                    page_first,
                    page_len,
                    perspective: key.perspective as u32,
                    scale_exp: key.scale_exp,
                    dir_or_eye: [key.dir_or_eye[0], key.dir_or_eye[1], key.dir_or_eye[2], 0],
                }),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let bg = dev.create_bind_group(&api::BindGroupDescriptor {
                label: Some("centroid keys"),
                layout: &self.keys_bgl,
                entries: &[
                    bind::buffer(0, &params),
                    bind::buffer(1, &gmesh.vertices),
                    bind::tet_page(2, &gmesh.tets, page_first, page_len),
                    bind::buffer(3, &bufs.keys[0]),
                    bind::buffer(4, &bufs.vals[0]),
                ],
            });
            let groups = page_len
                .div_ceil(KEY_WORKGROUP_SIZE)
                .min(ctx.limits.max_compute_workgroups_per_dimension);
            let mut pass = enc.begin_compute_pass(None);
            pass.set_pipeline(&self.keys);
            pass.set_bind_group(0, &bg);
            pass.dispatch_workgroups(groups, 1, 1);
            drop(pass);
            page_first += page_len;
        }
    }

    /// The radix passes: 8 digit passes a→b, b→a, …, so the sorted pairs end in a;
    /// with `partition`, one more stable pass by the culled bit, into b.
    fn encode_radix_passes(
        &self,
        ctx: &GpuDevice,
        enc: &mut api::CommandEncoder,
        bufs: &SortBuffers,
        partition: bool,
    ) {
        let dev = &ctx.device;
        let (n, blocks) = (bufs.n, bufs.blocks);
        let mut passes: Vec<SortParams> = (0..32 / DIGIT_BITS)
            .map(|p| SortParams {
                n,
                blocks,
                shift: p * DIGIT_BITS,
                mode: 0,
            })
            .collect();
        if partition {
            passes.push(SortParams {
                n,
                blocks,
                shift: 0,
                mode: 1,
            });
        }
        for (p, sp) in passes.iter().enumerate() {
            let (src, dst) = (p % 2, (p + 1) % 2);
            let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("radix params"),
                contents: bytemuck::bytes_of(sp),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let bg = dev.create_bind_group(&api::BindGroupDescriptor {
                label: Some("radix pass"),
                layout: &self.sort_bgl,
                entries: &[
                    bind::buffer(0, &params),
                    bind::buffer(1, &bufs.keys[src]),
                    bind::buffer(2, &bufs.vals[src]),
                    bind::buffer(3, &bufs.keys[dst]),
                    bind::buffer(4, &bufs.vals[dst]),
                    bind::buffer(5, &bufs.histograms),
                    bind::buffer(6, &bufs.mask),
                ],
            });
            let mut pass = enc.begin_compute_pass(None);
            pass.set_bind_group(0, &bg);
            pass.set_pipeline(&self.histogram);
            pass.dispatch_workgroups(blocks, 1, 1);
            pass.set_pipeline(&self.scan);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(&self.scatter);
            pass.dispatch_workgroups(blocks, 1, 1);
        }
    }
}

/// One sort's device buffers: two (key, value) ping-pong pairs, the per-block digit
/// histograms and the culled mask.
struct SortBuffers {
    n: u32,
    blocks: u32,
    keys: [api::Buffer; 2],
    vals: [api::Buffer; 2],
    histograms: api::Buffer,
    mask: api::Buffer,
}

impl SortBuffers {
    fn new(ctx: &GpuDevice, n: u32, culled: Option<&[u32]>) -> SortBuffers {
        let dev = &ctx.device;
        let array = |label: &str| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (n.max(1) as u64) * 4,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let blocks = n.div_ceil(RADIX_BLOCK);
        SortBuffers {
            n,
            blocks,
            keys: [array("sort keys a"), array("sort keys b")],
            vals: [array("sort values a"), array("sort values b")],
            histograms: dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("radix histograms"),
                size: (RADIX_BINS * blocks.max(1)) as u64 * 4,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            }),
            mask: dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("culled mask"),
                contents: bytemuck::cast_slice(culled.unwrap_or(&[0u32][..])),
                usage: wgpu::BufferUsages::STORAGE,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_is_cpu_on_software_adapters_only() {
        let mut a = AdapterSummary {
            name: "llvmpipe".into(),
            backend: "Vulkan".into(),
            driver: String::new(),
            driver_info: String::new(),
            device_type: "Cpu".into(),
        };
        assert_eq!(SortBackend::Auto.resolve(&a), SortBackend::Cpu);
        assert_eq!(SortBackend::Gpu.resolve(&a), SortBackend::Gpu);
        a.device_type = "DiscreteGpu".into();
        assert_eq!(SortBackend::Auto.resolve(&a), SortBackend::Gpu);
        assert_eq!(SortBackend::Cpu.resolve(&a), SortBackend::Cpu);
    }
}
