//! The centroid sort on the GPU (`--sort gpu`): a key pass (`shaders/centroid_keys.wgsl`)
//! and a stable LSD radix sort (`shaders/radix_sort.wgsl`) that leave the visibility
//! order in a GPU buffer for pass 1, with no round trip through the host.
//!
//! The keys are [`CentroidKey`]'s, computed in exact integer arithmetic, so the order
//! is the CPU's `order::centroid_order` entry for entry (ties by tet id: the key pass
//! writes ids in ascending order and every radix pass is stable). With empty-space
//! culling, one more stable pass partitions by a host-made "culled" bit per tet, so
//! the drawn prefix is the CPU's `cull_order(centroid_order)` exactly.

use super::bind::{self, params_entry, storage_entry};
use super::context::{AdapterSummary, GpuDevice};
use super::cull::{cull_order, EmptySpace};
use super::upload::GpuMesh;
use crate::order::CentroidKey;
use anyhow::{bail, Result};
use bytemuck::{Pod, Zeroable};
use ptkit_reference::TetMesh;
use wgpu::util::DeviceExt;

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

/// Keep in sync with `CentroidKeyParams` in `shaders/centroid_keys.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CentroidKeyParams {
    pub page_first: u32,
    pub page_len: u32,
    pub perspective: u32,
    pub scale_exp: i32,
    /// `CentroidKey::dir_or_eye`, w unused.
    pub dir_or_eye: [i32; 4],
}

/// Keep in sync with `SortParams` in `shaders/radix_sort.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SortParams {
    pub n: u32,
    pub blocks: u32,
    /// Bit offset of this pass's 4-bit digit.
    pub shift: u32,
    /// 0: digit of the key; 1: the value's bit in the mask (a stable partition).
    pub mode: u32,
}

/// Elements per radix workgroup (`BLOCK` in the shader).
const BLOCK: u32 = 4096;
const KEY_WORKGROUP: u32 = 256;
const DIGIT_BITS: u32 = 4;

/// Pipelines of the key pass and the three radix kernels.
pub struct GpuSort {
    keys: wgpu::ComputePipeline,
    keys_bgl: wgpu::BindGroupLayout,
    histogram: wgpu::ComputePipeline,
    scan: wgpu::ComputePipeline,
    scatter: wgpu::ComputePipeline,
    sort_bgl: wgpu::BindGroupLayout,
}

/// A sorted order resident on the GPU.
pub struct SortedOrder {
    /// All tets, back to front: the centroid order.
    pub order: wgpu::Buffer,
    /// The order with culled tets moved (stably) behind the drawn ones; `None` when
    /// nothing was culled (then it is `order`).
    partitioned: Option<wgpu::Buffer>,
    pub tets: u32,
    /// Leading entries of [`SortedOrder::drawn`] that are drawn.
    pub drawn: u32,
}

impl SortedOrder {
    /// The buffer whose first [`SortedOrder::drawn`] entries pass 1 draws.
    pub fn drawn_buffer(&self) -> &wgpu::Buffer {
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
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    entry: &str,
) -> wgpu::ComputePipeline {
    ctx.device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(layout),
            module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
}

fn module_and_layout(
    ctx: &GpuDevice,
    label: &str,
    source: &str,
    entries: &[wgpu::BindGroupLayoutEntry],
) -> (
    wgpu::ShaderModule,
    wgpu::PipelineLayout,
    wgpu::BindGroupLayout,
) {
    let dev = &ctx.device;
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries,
    });
    let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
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
        let blocks = n.div_ceil(BLOCK);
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
            bail!("GPU sort: {why}");
        }
        let dev = &ctx.device;
        let array = |label: &str| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (n.max(1) as u64) * 4,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let (keys_a, vals_a, keys_b, vals_b) = (
            array("sort keys a"),
            array("sort values a"),
            array("sort keys b"),
            array("sort values b"),
        );
        let blocks = n.div_ceil(BLOCK);
        let hist = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("radix histograms"),
            size: (16 * blocks.max(1)) as u64 * 4,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let mask = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("culled mask"),
            contents: bytemuck::cast_slice(culled.map_or(&[0u32][..], |c| c.0)),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let mut enc = dev.create_command_encoder(&Default::default());

        // Keys, page by page of the resident tet buffer.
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
            let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("centroid keys"),
                layout: &self.keys_bgl,
                entries: &[
                    bind::buffer(0, &params),
                    bind::buffer(1, &gmesh.vertices),
                    bind::tet_page(2, &gmesh.tets, page_first, page_len),
                    bind::buffer(3, &keys_a),
                    bind::buffer(4, &vals_a),
                ],
            });
            let groups = page_len
                .div_ceil(KEY_WORKGROUP)
                .min(ctx.limits.max_compute_workgroups_per_dimension);
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.keys);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
            drop(pass);
            page_first += page_len;
        }

        // 8 digit passes a→b, b→a, …: the sorted pairs end in a.
        let mut passes: Vec<SortParams> = (0..32 / DIGIT_BITS)
            .map(|p| SortParams {
                n,
                blocks,
                shift: p * DIGIT_BITS,
                mode: 0,
            })
            .collect();
        let partition = culled.is_some_and(|c| c.1 < n);
        if partition {
            passes.push(SortParams {
                n,
                blocks,
                shift: 0,
                mode: 1,
            });
        }
        let bufs = [(&keys_a, &vals_a), (&keys_b, &vals_b)];
        for (p, sp) in passes.iter().enumerate() {
            let (src, dst) = (bufs[p % 2], bufs[(p + 1) % 2]);
            let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("radix params"),
                contents: bytemuck::bytes_of(sp),
                usage: wgpu::BufferUsages::STORAGE,
            });
            let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("radix pass"),
                layout: &self.sort_bgl,
                entries: &[
                    bind::buffer(0, &params),
                    bind::buffer(1, src.0),
                    bind::buffer(2, src.1),
                    bind::buffer(3, dst.0),
                    bind::buffer(4, dst.1),
                    bind::buffer(5, &hist),
                    bind::buffer(6, &mask),
                ],
            });
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &bg, &[]);
            pass.set_pipeline(&self.histogram);
            pass.dispatch_workgroups(blocks, 1, 1);
            pass.set_pipeline(&self.scan);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(&self.scatter);
            pass.dispatch_workgroups(blocks, 1, 1);
        }
        ctx.queue.submit([enc.finish()]);
        ctx.wait()?;
        Ok(SortedOrder {
            order: vals_a,
            partitioned: partition.then_some(vals_b),
            tets: n,
            drawn: culled.map_or(n, |c| c.1),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    fn members(src: &str, name: &str) -> (u32, Vec<(String, u32)>) {
        let module = naga::front::wgsl::parse_str(src).expect("parse");
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let (h, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .expect("struct");
        match &ty.inner {
            naga::TypeInner::Struct { members, .. } => (
                layouter[h].size,
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
            ),
            _ => panic!("{name} is not a struct"),
        }
    }

    #[test]
    fn rust_twins_match_naga_reflection() {
        let (size, m) = members(
            &super::super::shaders::centroid_keys_source(),
            "CentroidKeyParams",
        );
        assert_eq!(size as usize, size_of::<CentroidKeyParams>());
        let expect = [
            ("page_first", offset_of!(CentroidKeyParams, page_first)),
            ("page_len", offset_of!(CentroidKeyParams, page_len)),
            ("perspective", offset_of!(CentroidKeyParams, perspective)),
            ("scale_exp", offset_of!(CentroidKeyParams, scale_exp)),
            ("dir_or_eye", offset_of!(CentroidKeyParams, dir_or_eye)),
        ];
        assert_eq!(m.len(), expect.len());
        for ((n, o), (en, eo)) in m.iter().zip(expect) {
            assert_eq!((n.as_str(), *o as usize), (en, eo));
        }
        let (size, m) = members(&super::super::shaders::radix_sort_source(), "SortParams");
        assert_eq!(size as usize, size_of::<SortParams>());
        let expect = [
            ("n", offset_of!(SortParams, n)),
            ("blocks", offset_of!(SortParams, blocks)),
            ("shift", offset_of!(SortParams, shift)),
            ("mode", offset_of!(SortParams, mode)),
        ];
        for ((n, o), (en, eo)) in m.iter().zip(expect) {
            assert_eq!((n.as_str(), *o as usize), (en, eo));
        }
    }

    #[test]
    fn shaders_fit_webgpu_default_limits() {
        let defaults = wgpu::Limits::default();
        for src in [
            super::super::shaders::centroid_keys_source(),
            super::super::shaders::radix_sort_source(),
        ] {
            let module = naga::front::wgsl::parse_str(&src).expect("parse");
            let mut layouter = naga::proc::Layouter::default();
            layouter.update(module.to_ctx()).expect("layout");
            let shared: u32 = module
                .global_variables
                .iter()
                .filter(|(_, g)| g.space == naga::AddressSpace::WorkGroup)
                .map(|(_, g)| layouter[g.ty].size)
                .sum();
            assert!(
                shared <= defaults.max_compute_workgroup_storage_size,
                "{shared} B"
            );
            let storage = module
                .global_variables
                .iter()
                .filter(|(_, g)| matches!(g.space, naga::AddressSpace::Storage { .. }))
                .count() as u32;
            assert!(storage <= defaults.max_storage_buffers_per_shader_stage);
            for e in &module.entry_points {
                let n: u32 = e.workgroup_size.iter().product();
                assert!(
                    n <= defaults.max_compute_invocations_per_workgroup,
                    "{}",
                    e.name
                );
            }
        }
    }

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
