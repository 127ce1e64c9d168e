//! The tables pass 2 samples, built on the host and uploaded as textures: the 1-D TF
//! table, the Ψ table of partial pre-integration and the 3-D pre-integration table;
//! beside the TF table, the TF's control points that split-partial-pre reads.

use super::api;
use super::context::GpuDevice;
use super::layout;
use super::upload::GpuMesh;
use super::{GpuError, Result};
use ptkit_reference::{Method, TransferFunction};

/// Texels of the TF table (DESIGN.md: default 256).
pub const TF_TEXELS: usize = 256;
/// Side of the Ψ table (DESIGN.md: 512² or 1024²).
pub const PSI_SIDE: usize = 512;
/// Pre-integration table: scalar nodes per axis and thickness nodes.
pub const PREINT_SCALARS: usize = 64;
pub const PREINT_THICKNESSES: usize = 32;

/// The Ψ table the GPU samples: the oracle's `PsiTable` (exact Ψ, γ nodes), row-major
/// with index `i_b * n + i_f` (x axis = D_f), f32 — the same table `check` gives the
/// oracle for L2.
pub fn psi_table(n: usize) -> Vec<f32> {
    ptkit_reference::psi::PsiTable::build(n).data
}

/// Longest tet edge (the resident mesh records it): the pre-integration table's
/// thickness range.
pub use super::upload::max_edge;

/// The pre-integration table both paths use: the oracle's exact `PreIntTable` of the
/// TF the GPU sees (`seen_tf` = `tf.table_tf(tf_texels)`), with
/// min(`tf_texels`, [`PREINT_SCALARS`]) scalar nodes, [`PREINT_THICKNESSES`]
/// thickness nodes and l_max = [`max_edge`].
pub fn preint_for(
    seen_tf: &TransferFunction,
    tf_texels: usize,
    mesh: &ptkit_reference::TetMesh,
) -> ptkit_reference::preint::PreIntTable {
    preint_with_l_max(seen_tf, tf_texels, max_edge(mesh))
}

/// [`preint_for`] with the thickness range given: one table can then serve several
/// meshes (no segment is longer than a tet's longest edge).
pub fn preint_with_l_max(
    seen_tf: &TransferFunction,
    tf_texels: usize,
    l_max: f64,
) -> ptkit_reference::preint::PreIntTable {
    ptkit_reference::preint::PreIntTable::build(
        seen_tf,
        preint_scalars(tf_texels),
        PREINT_THICKNESSES,
        l_max,
    )
}

/// [`preint_with_l_max`] through the oracle cache (`ptkit_reference::cache`): the table
/// is the oracle's exact integral at its nodes, and a check (or each mutant's check)
/// builds one per mesh case. `render` and `bench` build theirs, whose cost they report.
pub fn preint_with_l_max_cached(
    seen_tf: &TransferFunction,
    tf_texels: usize,
    l_max: f64,
) -> ptkit_reference::preint::PreIntTable {
    ptkit_reference::cache::preint_cached(
        seen_tf,
        preint_scalars(tf_texels),
        PREINT_THICKNESSES,
        l_max,
    )
}

/// Scalar nodes of the pre-integration table for a TF table of `tf_texels`.
fn preint_scalars(tf_texels: usize) -> usize {
    tf_texels.clamp(2, PREINT_SCALARS)
}

/// The TF table pass 2 samples: RGBA = (k, τ) at `table_node(i, n)`.
pub fn tf_table(tf: &TransferFunction, n: usize) -> Result<Vec<[f32; 4]>> {
    Ok(tf.sample_table(n)?)
}

/// The TF as pass 2 reads it: a 1-D texture of `n` (k, τ) texels, read with
/// `textureLoad` and interpolated in the shader. A texture, not a storage buffer:
/// lavapipe fetches texels with vector gathers but loads storage data one component
/// and one lane at a time: the two lookups per fragment from storage cost a third of
/// pass 2 (docs/performance.md "Lavapipe's costs and what they shaped").
///
/// Beside it, the TF's control points in a storage buffer ([`TfNodes`]), which
/// split-partial-pre integrates instead of the table.
pub struct TfTable {
    texture: api::Texture,
    pub(crate) view: api::TextureView,
    pub(crate) n: u32,
    pub(crate) domain: (f32, f32),
    pub(crate) nodes: TfNodes,
}

/// Most control points split-partial-pre takes. Each fragment's loop visits every node
/// inside its tet's scalar range, so the cost of a fragment grows with the nodes a tet
/// spans (docs/gpu.md "Split partial pre-integration"); past this a TF is better
/// resampled (its table) and rendered with partial-pre. 65,536 nodes are 2 MiB.
pub const MAX_TF_NODES: usize = 65_536;

/// The TF's control points on the GPU (`tf_nodes` in `shaders/pass2_raster.wgsl`):
/// one [`layout::TfNode`] each, s in f32. Rewritten in place when the TF changes; a new
/// buffer only when the node count outgrows it.
pub struct TfNodes {
    pub(crate) buffer: api::Buffer,
    pub(crate) count: u32,
    /// Why split-partial-pre cannot render this TF (too many nodes, or two nodes that
    /// round to one f32 scalar); the other methods do not read the nodes.
    pub(crate) unusable: Option<String>,
}

impl TfNodes {
    fn new(ctx: &GpuDevice, tf: &TransferFunction) -> TfNodes {
        let mut nodes = TfNodes {
            buffer: Self::buffer(ctx, tf.points().len().clamp(1, MAX_TF_NODES)),
            count: 0,
            unusable: None,
        };
        nodes.write(ctx, tf);
        nodes
    }

    fn buffer(ctx: &GpuDevice, n: usize) -> api::Buffer {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tf nodes"),
            size: (n * std::mem::size_of::<layout::TfNode>()) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Rewrites the nodes for `tf`; true when a new buffer had to be created.
    fn write(&mut self, ctx: &GpuDevice, tf: &TransferFunction) -> bool {
        let pts = tf.points();
        self.unusable = None;
        self.count = 0;
        if pts.len() > MAX_TF_NODES {
            self.unusable = Some(format!(
                "the TF has {} control points; split-partial-pre takes at most {MAX_TF_NODES} \
                 (each fragment loops over the nodes in its tet's scalar range): resample it \
                 or use partial-pre",
                pts.len()
            ));
            return false;
        }
        let nodes = tf_nodes(tf);
        if let Some(i) = (1..nodes.len()).find(|&i| nodes[i].s <= nodes[i - 1].s) {
            self.unusable = Some(format!(
                "TF control points {} and {i} (s = {} and {}) are one f32 scalar apart or \
                 less; split-partial-pre needs them distinct in f32",
                i - 1,
                pts[i - 1].s,
                pts[i].s
            ));
            return false;
        }
        let bytes = std::mem::size_of_val(nodes.as_slice()) as u64;
        let grown = bytes > self.buffer.size();
        if grown {
            self.buffer = Self::buffer(ctx, nodes.len());
        }
        ctx.queue
            .write_buffer(&self.buffer, 0, bytemuck::cast_slice(&nodes));
        self.count = nodes.len() as u32;
        grown
    }
}

/// The f32 nodes split-partial-pre reads: (k, τ) and s of each control point.
pub fn tf_nodes(tf: &TransferFunction) -> Vec<layout::TfNode> {
    tf.points()
        .iter()
        .map(|p| layout::TfNode {
            k_tau: [p.k[0] as f32, p.k[1] as f32, p.k[2] as f32, p.tau as f32],
            s: p.s as f32,
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
        })
        .collect()
}

impl TfTable {
    pub fn new(ctx: &GpuDevice, tf: &TransferFunction, n: usize) -> Result<TfTable> {
        let max = ctx.limits.max_texture_dimension_1d as usize;
        if n > max {
            return Err(GpuError::TfTableTooWide { texels: n, max });
        }
        let texels = tf_table(tf, n)?;
        let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("tf table"),
            size: wgpu::Extent3d {
                width: n as u32,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D1,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let mut table = TfTable {
            texture,
            view,
            n: n as u32,
            domain: (0.0, 0.0),
            nodes: TfNodes::new(ctx, tf),
        };
        table.write(ctx, tf, &texels);
        Ok(table)
    }

    /// Texels of the table.
    pub fn texels(&self) -> usize {
        self.n as usize
    }

    /// Rewrites the table in place for `tf` (same texel count; no new texture).
    pub fn update(&mut self, ctx: &GpuDevice, tf: &TransferFunction) -> Result<()> {
        let texels = tf_table(tf, self.n as usize)?;
        self.write(ctx, tf, &texels);
        self.nodes.write(ctx, tf);
        Ok(())
    }

    /// Rewrites only the control-point buffer for `tf` (split-partial-pre reads nothing
    /// else of the TF): the viewer's TF edit with that method. True when the buffer had
    /// to grow.
    pub fn update_nodes(&mut self, ctx: &GpuDevice, tf: &TransferFunction) -> bool {
        self.nodes.write(ctx, tf)
    }

    /// Control points held for split-partial-pre.
    pub fn nodes(&self) -> usize {
        self.nodes.count as usize
    }

    fn write(&mut self, ctx: &GpuDevice, tf: &TransferFunction, texels: &[[f32; 4]]) {
        ctx.queue.write_texture(
            &self.texture,
            bytemuck::cast_slice(texels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(self.n * 16),
                rows_per_image: Some(1),
            },
            self.texture.size(),
        );
        let (s0, s1) = tf.domain();
        self.domain = (s0 as f32, s1 as f32);
    }
}

/// A 3-D pre-integration table on the GPU (tied to one TF and a thickness range).
pub struct PreintTable {
    pub(crate) view: api::TextureView,
    pub(crate) ns: u32,
    pub(crate) nl: u32,
    pub(crate) l_max: f32,
}

pub(crate) fn texture_3d(ctx: &GpuDevice, data: &[[f32; 4]], n: [u32; 3]) -> api::TextureView {
    let size = wgpu::Extent3d {
        width: n[0],
        height: n[1],
        depth_or_array_layers: n[2],
    };
    let dim = wgpu::TextureDimension::D3;
    let format = wgpu::TextureFormat::Rgba32Float;
    let texels = bytemuck::cast_slice(data);
    table_texture(ctx, "preint table", dim, format, 16, size, texels)
}

/// A table read with `textureLoad` (no sampler), filled from `data` (x fastest, then y,
/// then z), `texel_bytes` per texel.
pub(crate) fn table_texture(
    ctx: &GpuDevice,
    label: &str,
    dimension: wgpu::TextureDimension,
    format: wgpu::TextureFormat,
    texel_bytes: u32,
    size: wgpu::Extent3d,
    data: &[u8],
) -> api::TextureView {
    let tex = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    ctx.queue.write_texture(
        &tex,
        data,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size.width * texel_bytes),
            rows_per_image: Some(size.height),
        },
        size,
    );
    tex.create_view(&Default::default())
}

impl PreintTable {
    /// Uploads a table built elsewhere (e.g. the oracle's, for an L2 check with the
    /// same table): layout `data[(j·ns + i_b)·ns + i_f]`, scalar nodes on the TF's
    /// domain, thickness nodes l_j = l_max·j/(nl − 1).
    pub fn from_data(
        ctx: &GpuDevice,
        data: &[[f32; 4]],
        ns: usize,
        nl: usize,
        l_max: f32,
    ) -> Result<PreintTable> {
        if ns < 2 || nl < 2 || data.len() != ns * ns * nl {
            return Err(GpuError::PreintTableSize {
                entries: data.len(),
                ns,
                nl,
            });
        }
        Ok(PreintTable {
            view: texture_3d(ctx, data, [ns as u32, ns as u32, nl as u32]),
            ns: ns as u32,
            nl: nl as u32,
            l_max: l_max.max(f32::MIN_POSITIVE),
        })
    }
}

/// Builds the TF table and, for pre-integration, the 3-D table.
pub fn tf_tables(
    ctx: &GpuDevice,
    mesh: &GpuMesh,
    tf: &TransferFunction,
    method: Method,
    tf_texels: usize,
) -> Result<(TfTable, Option<PreintTable>)> {
    tf_tables_with(ctx, mesh, tf, method, tf_texels, None)
}

/// [`tf_tables`] with an optional pre-built pre-integration table.
pub fn tf_tables_with(
    ctx: &GpuDevice,
    mesh: &GpuMesh,
    tf: &TransferFunction,
    method: Method,
    tf_texels: usize,
    prebuilt: Option<&ptkit_reference::preint::PreIntTable>,
) -> Result<(TfTable, Option<PreintTable>)> {
    let table = TfTable::new(ctx, tf, tf_texels)?;
    let preint = preint_table(ctx, mesh, tf, method, tf_texels, prebuilt)?;
    Ok((table, preint))
}

/// The 3-D table for pre-integration (`prebuilt` when given), `None` for the other
/// methods.
pub fn preint_table(
    ctx: &GpuDevice,
    mesh: &GpuMesh,
    tf: &TransferFunction,
    method: Method,
    tf_texels: usize,
    prebuilt: Option<&ptkit_reference::preint::PreIntTable>,
) -> Result<Option<PreintTable>> {
    if method != Method::PreIntegrated {
        return Ok(None);
    }
    let built;
    let t = match prebuilt {
        Some(t) => t,
        None => {
            built = preint_with_l_max(&tf.table_tf(tf_texels)?, tf_texels, mesh.max_edge);
            &built
        }
    };
    let table = PreintTable::from_data(ctx, &t.data, t.n_s, t.n_l, t.l_max as f32)?;
    Ok(Some(table))
}
