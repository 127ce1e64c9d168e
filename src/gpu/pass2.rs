//! Pass 2 (raster): the fans of pass 1's records, integrated per fragment and blended
//! back to front into the float target; then read back into an [`Image`].

use super::context::{GpuContext, TargetFormat};
use super::layout::{self, CameraUniform, Pass2Params};
use super::pass1::{params_entry, storage_entry, Pass1Output};
use super::tables;
use super::upload::GpuMesh;
use anyhow::{bail, Result};
use ptkit_reference::{Image, Method, TransferFunction};

/// The TF as pass 2 reads it: a 1-D texture of `n` (k, τ) texels, read with
/// `textureLoad` and interpolated in the shader. A texture, not a storage buffer:
/// lavapipe fetches texels with vector gathers but loads storage data one component
/// and one lane at a time, and the two lookups per fragment were a third of pass 2
/// (docs/performance.md, session 5).
///
/// Beside it, the TF's control points in a storage buffer ([`TfNodes`]), which
/// split-partial-pre integrates instead of the table.
pub struct TfTable {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    n: u32,
    domain: (f32, f32),
    nodes: TfNodes,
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
    buffer: wgpu::Buffer,
    count: u32,
    /// Why split-partial-pre cannot render this TF (too many nodes, or two nodes that
    /// round to one f32 scalar); the other methods do not read the nodes.
    unusable: Option<String>,
}

impl TfNodes {
    fn new(ctx: &GpuContext, tf: &TransferFunction) -> TfNodes {
        let mut nodes = TfNodes {
            buffer: Self::buffer(ctx, tf.points().len().clamp(1, MAX_TF_NODES)),
            count: 0,
            unusable: None,
        };
        nodes.write(ctx, tf);
        nodes
    }

    fn buffer(ctx: &GpuContext, n: usize) -> wgpu::Buffer {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tf nodes"),
            size: (n * std::mem::size_of::<layout::TfNode>()) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Rewrites the nodes for `tf`; true when a new buffer had to be created.
    fn write(&mut self, ctx: &GpuContext, tf: &TransferFunction) -> bool {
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
            _pad: [0; 3],
        })
        .collect()
}

impl TfTable {
    pub fn new(ctx: &GpuContext, tf: &TransferFunction, n: usize) -> Result<TfTable> {
        let max = ctx.limits.max_texture_dimension_1d as usize;
        if n > max {
            bail!("TF table of {n} texels: this adapter's 1-D textures hold at most {max}");
        }
        let texels = tables::tf_table(tf, n)?;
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
    pub fn update(&mut self, ctx: &GpuContext, tf: &TransferFunction) -> Result<()> {
        let texels = tables::tf_table(tf, self.n as usize)?;
        self.write(ctx, tf, &texels);
        self.nodes.write(ctx, tf);
        Ok(())
    }

    /// Rewrites only the control-point buffer for `tf` (split-partial-pre reads nothing
    /// else of the TF): the viewer's TF edit with that method. True when the buffer had
    /// to grow.
    pub fn update_nodes(&mut self, ctx: &GpuContext, tf: &TransferFunction) -> bool {
        self.nodes.write(ctx, tf)
    }

    /// Control points held for split-partial-pre.
    pub fn nodes(&self) -> usize {
        self.nodes.count as usize
    }

    fn write(&mut self, ctx: &GpuContext, tf: &TransferFunction, texels: &[[f32; 4]]) {
        ctx.queue.write_texture(
            self.texture.as_image_copy(),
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
    view: wgpu::TextureView,
    ns: u32,
    nl: u32,
    l_max: f32,
}

fn texture_3d(ctx: &GpuContext, data: &[[f32; 4]], n: [u32; 3]) -> wgpu::TextureView {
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
fn table_texture(
    ctx: &GpuContext,
    label: &str,
    dimension: wgpu::TextureDimension,
    format: wgpu::TextureFormat,
    texel_bytes: u32,
    size: wgpu::Extent3d,
    data: &[u8],
) -> wgpu::TextureView {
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
        tex.as_image_copy(),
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
        ctx: &GpuContext,
        data: &[[f32; 4]],
        ns: usize,
        nl: usize,
        l_max: f32,
    ) -> Result<PreintTable> {
        if ns < 2 || nl < 2 || data.len() != ns * ns * nl {
            bail!(
                "pre-integration table has {} entries, expected {ns}×{ns}×{nl} with both sizes ≥ 2",
                data.len()
            );
        }
        Ok(PreintTable {
            view: texture_3d(ctx, data, [ns as u32, ns as u32, nl as u32]),
            ns: ns as u32,
            nl: nl as u32,
            l_max: l_max.max(f32::MIN_POSITIVE),
        })
    }
}

/// The pass-2 pipelines and the Ψ table, built once per context.
pub struct Renderer {
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    /// One pipeline per (method, projection, draw), built on first use: the method and
    /// the projection are override constants of both stages (`METHOD`,
    /// `PERSPECTIVE` in `shaders/pass2_raster.wgsl`). Index: [`pipeline_index`].
    pipelines: [std::sync::OnceLock<wgpu::RenderPipeline>; PIPELINES],
    compactor: super::compact::Compactor,
    bgl: wgpu::BindGroupLayout,
    psi_view: wgpu::TextureView,
    psi_n: u32,
    /// Bound when the method is not pre-integration.
    dummy_preint: wgpu::TextureView,
    target: TargetFormat,
}

impl Renderer {
    pub fn new(ctx: &GpuContext) -> Renderer {
        Self::with_psi_table(ctx, &tables::psi_table(tables::PSI_SIDE), tables::PSI_SIDE)
            .expect("the built-in Ψ table is square")
    }

    /// A renderer sampling a Ψ table built elsewhere (e.g. the oracle's, so that an L2
    /// check uses the same table): `n`×`n`, `data[i_b·n + i_f]`, γ nodes i/(n−1).
    pub fn with_psi_table(ctx: &GpuContext, psi: &[f32], n: usize) -> Result<Renderer> {
        if n < 2 || psi.len() != n * n {
            bail!(
                "Ψ table has {} entries, expected {n}×{n} with n ≥ 2",
                psi.len()
            );
        }
        let vs_fs = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let fs = wgpu::ShaderStages::FRAGMENT;
        let texture_entry = |binding, dim| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: fs,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: dim,
                multisampled: false,
            },
            count: None,
        };
        let bgl = ctx
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("pass2"),
                entries: &[
                    params_entry(0, vs_fs),
                    // Vertices and tets are read by the fragment stage too (perspective).
                    storage_entry(1, true, vs_fs),
                    storage_entry(2, true, vs_fs),
                    storage_entry(3, true, wgpu::ShaderStages::VERTEX),
                    texture_entry(4, wgpu::TextureViewDimension::D1),
                    texture_entry(5, wgpu::TextureViewDimension::D2),
                    texture_entry(6, wgpu::TextureViewDimension::D3),
                    storage_entry(7, true, wgpu::ShaderStages::VERTEX),
                    // The TF's control points: node ranges per fan vertex, the split loop
                    // per fragment (split-partial-pre only).
                    storage_entry(8, true, vs_fs),
                ],
            });
        let layout = ctx
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("pass2"),
                bind_group_layouts: &[Some(&bgl)],
                immediate_size: 0,
            });
        let module = ctx
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("pass2_raster"),
                source: wgpu::ShaderSource::Wgsl(ctx.shaders().pass2.clone().into()),
            });
        let compactor = super::compact::Compactor::new(ctx, &ctx.shaders().pass2);
        let psi_n = n as u32;
        let size = wgpu::Extent3d {
            width: psi_n,
            height: psi_n,
            depth_or_array_layers: 1,
        };
        let (dim, format) = (wgpu::TextureDimension::D2, wgpu::TextureFormat::R32Float);
        let psi_view = table_texture(
            ctx,
            "psi table",
            dim,
            format,
            4,
            size,
            bytemuck::cast_slice(psi),
        );
        let dummy_preint = texture_3d(ctx, &[[0.0; 4]; 8], [2, 2, 2]);
        Ok(Renderer {
            module,
            layout,
            pipelines: Default::default(),
            compactor,
            bgl,
            psi_view,
            psi_n,
            dummy_preint,
            target: ctx.target_format,
        })
    }

    /// Builds the pipeline of every (method, projection, draw) now (`--shaders`: so that a
    /// mismatched shader fails before the first frame).
    pub(crate) fn build_all_pipelines(&self, ctx: &GpuContext) {
        for (method_id, perspective, compact) in pipeline_keys() {
            self.pipeline(ctx, method_id, perspective, compact);
        }
    }

    /// The render pipeline for `method_id` (a `layout::METHOD_*`), the projection and
    /// the draw (compacted: `raster_compact_vs`; full: `raster_vs`).
    fn pipeline(
        &self,
        ctx: &GpuContext,
        method_id: u32,
        perspective: bool,
        compact: bool,
    ) -> &wgpu::RenderPipeline {
        self.pipelines[pipeline_index(method_id, perspective, compact)].get_or_init(|| {
            // Split-partial-pre has its own entry points (a fragment interface with the
            // tet's node range); the other methods' stay as they were.
            let split = method_id == layout::METHOD_SPLIT_PARTIAL_PRE;
            let vertex_entry = match (split, compact) {
                (false, true) => "raster_compact_vs",
                (false, false) => "raster_vs",
                (true, true) => "raster_split_compact_vs",
                (true, false) => "raster_split_vs",
            };
            let fragment_entry = if split {
                "raster_split_fs"
            } else {
                "raster_fs"
            };
            let constants = [
                ("METHOD", method_id as f64),
                ("PERSPECTIVE", perspective as u32 as f64),
            ];
            let blend = wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            };
            ctx.device
                .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(vertex_entry),
                    layout: Some(&self.layout),
                    vertex: wgpu::VertexState {
                        module: &self.module,
                        entry_point: Some(vertex_entry),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: &constants,
                            ..Default::default()
                        },
                        buffers: &[],
                    },
                    primitive: wgpu::PrimitiveState {
                        topology: wgpu::PrimitiveTopology::TriangleList,
                        // The vertex shader winds every fan triangle positively in pixel
                        // coordinates (x right, y down); culling the rest drops slivers
                        // that sub-pixel snapping turned inside out.
                        front_face: wgpu::FrontFace::Cw,
                        cull_mode: Some(wgpu::Face::Back),
                        ..Default::default()
                    },
                    depth_stencil: None,
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &self.module,
                        entry_point: Some(fragment_entry),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: &constants,
                            ..Default::default()
                        },
                        targets: &[Some(wgpu::ColorTargetState {
                            format: self.target.wgpu(),
                            blend: Some(wgpu::BlendState {
                                color: blend,
                                alpha: blend,
                            }),
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
        })
    }

    /// Draws every chunk of `pass1`, farthest first, and reads the target back:
    /// (image, pass-2 wall seconds, read-back wall seconds). Compacted draw with the
    /// frustum cull ([`DrawOptions::default`]).
    pub fn render(
        &self,
        ctx: &GpuContext,
        mesh: &GpuMesh,
        pass1: &Pass1Output,
        tf: &TfTable,
        method: Method,
        preint: Option<&PreintTable>,
    ) -> Result<(Image, f64, f64)> {
        let (image, t) = self.render_timed(ctx, mesh, pass1, tf, method, preint)?;
        Ok((image, t.wall, t.readback))
    }

    /// [`Renderer::render`] with pass 2 also timed on the GPU's clock where the device
    /// has timestamp queries.
    pub fn render_timed(
        &self,
        ctx: &GpuContext,
        mesh: &GpuMesh,
        pass1: &Pass1Output,
        tf: &TfTable,
        method: Method,
        preint: Option<&PreintTable>,
    ) -> Result<(Image, Pass2Times)> {
        let mut scratch = Pass2Scratch::default();
        self.render_with(
            ctx,
            mesh,
            pass1,
            tf,
            method,
            preint,
            DrawOptions::default(),
            &mut scratch,
        )
    }

    /// [`Renderer::render_timed`] with a choice of draw and with buffers kept in
    /// `scratch` between calls: a second frame of the same size and chunking creates
    /// no buffer, texture or query set.
    #[allow(clippy::too_many_arguments)]
    pub fn render_with(
        &self,
        ctx: &GpuContext,
        mesh: &GpuMesh,
        pass1: &Pass1Output,
        tf: &TfTable,
        method: Method,
        preint: Option<&PreintTable>,
        draw: DrawOptions,
        scratch: &mut Pass2Scratch,
    ) -> Result<(Image, Pass2Times)> {
        let cam = &pass1.camera;
        let (w, h) = (cam.width, cam.height);
        let max_dim = ctx.limits.max_texture_dimension_2d;
        if w == 0 || h == 0 || w > max_dim || h > max_dim {
            bail!(
                "image size {w}x{h} is outside 1..={max_dim} (adapter {})",
                ctx.adapter.name
            );
        }
        let method_id = match method {
            Method::AverageColour => layout::METHOD_AVERAGE_COLOUR,
            Method::AverageScalar => layout::METHOD_AVERAGE_SCALAR,
            Method::PartialPre => layout::METHOD_PARTIAL_PRE,
            Method::PreIntegrated => layout::METHOD_PRE_INTEGRATED,
            Method::SplitPartialPre => layout::METHOD_SPLIT_PARTIAL_PRE,
            Method::Exact => bail!(
                "method 'exact' is oracle-only; the GPU implements {:?}",
                Method::GPU.map(|m| m.name())
            ),
        };
        if method == Method::PreIntegrated && preint.is_none() {
            bail!("method pre-integrated needs a pre-integration table");
        }
        if method == Method::SplitPartialPre {
            if let Some(why) = &tf.nodes.unusable {
                bail!("{why}");
            }
        }
        let t0 = std::time::Instant::now();
        let params = Pass2Params {
            camera: CameraUniform::in_frame(cam, &mesh.frame),
            tf_n: tf.n,
            tf_s0: tf.domain.0,
            tf_s1: tf.domain.1,
            psi_n: self.psi_n,
            pre_ns: preint.map_or(2, |p| p.ns),
            pre_nl: preint.map_or(2, |p| p.nl),
            pre_lmax: preint.map_or(1.0, |p| p.l_max),
            tf_nodes_n: if method == Method::SplitPartialPre {
                tf.nodes.count
            } else {
                0
            },
        };
        let pipeline = self.pipeline(ctx, method_id, !cam.is_orthographic(), draw.compact);
        let dev = &ctx.device;
        scratch.prepare(ctx, self.target, w, h, &pass1.chunks, draw.compact);
        let params_buf = scratch.params.as_ref().expect("prepared");
        ctx.queue
            .write_buffer(params_buf, 0, bytemuck::bytes_of(&params));
        let target = &scratch.target.as_ref().expect("prepared").texture;
        let view = target.create_view(&Default::default());
        let preint_view = preint.map_or(&self.dummy_preint, |p| &p.view);
        let groups: Vec<wgpu::BindGroup> = pass1
            .chunks
            .iter()
            .map(|c| {
                dev.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("pass2"),
                    layout: &self.bgl,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: params_buf.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: mesh.vertices.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: c.tets.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: c.records.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 4,
                            resource: wgpu::BindingResource::TextureView(&tf.view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 5,
                            resource: wgpu::BindingResource::TextureView(&self.psi_view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 6,
                            resource: wgpu::BindingResource::TextureView(preint_view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 7,
                            resource: c.draw_flags.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 8,
                            resource: tf.nodes.buffer.as_entire_binding(),
                        },
                    ],
                })
            })
            .collect();
        let stamps = scratch.stamps.as_ref();
        let mut enc = dev.create_command_encoder(&Default::default());
        if draw.compact && !pass1.chunks.is_empty() {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("pass2 compaction"),
                timestamp_writes: stamps.map(|s| wgpu::ComputePassTimestampWrites {
                    query_set: &s.set,
                    beginning_of_pass_write_index: Some(STAMP_COMPACT),
                    end_of_pass_write_index: Some(STAMP_COMPACT + 1),
                }),
            });
            for (c, bufs) in pass1.chunks.iter().zip(&scratch.compact) {
                self.compactor.encode(ctx, &mut pass, c, bufs, draw.frustum);
            }
        }
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("pass2"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: stamps.map(|s| wgpu::RenderPassTimestampWrites {
                    query_set: &s.set,
                    beginning_of_pass_write_index: Some(STAMP_DRAW),
                    end_of_pass_write_index: Some(STAMP_DRAW + 1),
                }),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            // Chunks are consecutive slices of the back-to-front order, and primitives
            // blend in submission order, so drawing them in turn keeps the order.
            if draw.compact {
                pass.set_pipeline(pipeline);
                for ((c, bg), bufs) in pass1.chunks.iter().zip(&groups).zip(&scratch.compact) {
                    if c.count > 0 {
                        pass.set_bind_group(0, bg, &[]);
                        pass.set_index_buffer(bufs.indices.slice(..), wgpu::IndexFormat::Uint32);
                        pass.draw_indexed_indirect(&bufs.args, 0);
                    }
                }
            } else {
                pass.set_pipeline(pipeline);
                for (c, bg) in pass1.chunks.iter().zip(&groups) {
                    pass.set_bind_group(0, bg, &[]);
                    pass.draw(0..12, 0..c.count);
                }
            }
        }
        let info = scratch.info.as_ref().expect("prepared");
        if let Some(s) = stamps {
            enc.resolve_query_set(&s.set, 0..STAMPS, &s.resolved, 0);
            enc.copy_buffer_to_buffer(&s.resolved, 0, info, 0, STAMPS as u64 * 8);
        }
        if draw.compact {
            for (i, bufs) in scratch.compact.iter().take(pass1.chunks.len()).enumerate() {
                enc.copy_buffer_to_buffer(&bufs.args, 0, info, INFO_ARGS + 16 * i as u64, 16);
            }
        }
        ctx.queue.submit([enc.finish()]);
        ctx.wait()?;
        let wall = t0.elapsed().as_secs_f64();
        let bytes = map_read(ctx, info)?;
        let words: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
        let triangles = if draw.compact {
            (0..pass1.chunks.len())
                .map(|i| words[(INFO_ARGS / 4) as usize + 4 * i] as u64 / 3)
                .sum()
        } else {
            pass1.chunks.iter().map(|c| 4 * c.count as u64).sum()
        };
        let (gpu, compact_gpu) = match stamps {
            Some(_) => {
                let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes[..STAMPS as usize * 8]);
                let period_ns = ctx.queue.get_timestamp_period() as f64;
                let span = |i: u32| {
                    ticks[i as usize + 1].saturating_sub(ticks[i as usize]) as f64
                        * period_ns
                        * 1e-9
                };
                let compacted = draw.compact && !pass1.chunks.is_empty();
                (
                    Some(span(STAMP_DRAW)),
                    compacted.then(|| span(STAMP_COMPACT)),
                )
            }
            None => (None, None),
        };
        let t1 = std::time::Instant::now();
        let staging = &scratch.target.as_ref().expect("prepared").staging;
        let image = read_target(ctx, target, staging, self.target, w, h)?;
        let readback = t1.elapsed().as_secs_f64();
        Ok((
            image,
            Pass2Times {
                wall,
                gpu,
                compact_gpu,
                triangles,
                readback,
            },
        ))
    }
}

/// Every (method id, perspective, compacted draw) a pass-2 pipeline is built for.
fn pipeline_keys() -> impl Iterator<Item = (u32, bool, bool)> {
    let methods = [
        layout::METHOD_AVERAGE_COLOUR,
        layout::METHOD_AVERAGE_SCALAR,
        layout::METHOD_PARTIAL_PRE,
        layout::METHOD_PRE_INTEGRATED,
        layout::METHOD_SPLIT_PARTIAL_PRE,
    ];
    methods.into_iter().flat_map(|m| {
        [(false, false), (false, true), (true, false), (true, true)]
            .into_iter()
            .map(move |(perspective, compact)| (m, perspective, compact))
    })
}

/// Pass-2 pipelines: five methods × two projections × two draws.
const PIPELINES: usize = 20;

/// Slot of a pass-2 pipeline in [`Renderer`]'s table.
fn pipeline_index(method_id: u32, perspective: bool, compact: bool) -> usize {
    (method_id as usize) << 2 | (perspective as usize) << 1 | compact as usize
}

/// How pass 2 sends its triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawOptions {
    /// Only the triangles each tet's fan needs, listed on the GPU ([`super::compact`]);
    /// `false`: the full draw, 12 vertices per tet.
    pub compact: bool,
    /// With `compact`: no triangles for tets whose fan lies outside the viewport.
    pub frustum: bool,
}

impl Default for DrawOptions {
    fn default() -> Self {
        DrawOptions {
            compact: true,
            frustum: true,
        }
    }
}

/// Timestamp query slots: compaction pass begin/end, render pass begin/end.
const STAMP_COMPACT: u32 = 0;
const STAMP_DRAW: u32 = 2;
const STAMPS: u32 = 4;
/// Offset of the chunks' draw arguments in the info read-back buffer.
const INFO_ARGS: u64 = STAMPS as u64 * 8;

struct TargetBuffers {
    texture: wgpu::Texture,
    staging: wgpu::Buffer,
    size: (u32, u32),
    format: TargetFormat,
}

struct Stamps {
    set: wgpu::QuerySet,
    resolved: wgpu::Buffer,
}

/// Pass 2's per-frame buffers, kept between frames ([`Renderer::render_with`]):
/// re-created only when the image size grows past them or a chunk outgrows its
/// compaction buffers.
#[derive(Default)]
pub struct Pass2Scratch {
    params: Option<wgpu::Buffer>,
    target: Option<TargetBuffers>,
    stamps: Option<Stamps>,
    compact: Vec<super::compact::CompactBuffers>,
    /// Timestamps and draw arguments, mapped once per frame.
    info: Option<wgpu::Buffer>,
    info_chunks: usize,
    /// Buffers and textures created by this scratch so far.
    pub allocations: usize,
}

impl Pass2Scratch {
    fn prepare(
        &mut self,
        ctx: &GpuContext,
        format: TargetFormat,
        w: u32,
        h: u32,
        chunks: &[super::pass1::Pass1Chunk],
        compact: bool,
    ) {
        let dev = &ctx.device;
        if self.params.is_none() {
            self.params = Some(dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass2 params"),
                size: std::mem::size_of::<Pass2Params>() as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
            self.allocations += 1;
        }
        if !self
            .target
            .as_ref()
            .is_some_and(|t| t.size == (w, h) && t.format == format)
        {
            let texture = dev.create_texture(&wgpu::TextureDescriptor {
                label: Some("target"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: format.wgpu(),
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let staging = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("target read-back"),
                size: padded_row(w, format) as u64 * h as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.target = Some(TargetBuffers {
                texture,
                staging,
                size: (w, h),
                format,
            });
            self.allocations += 2;
        }
        if ctx.adapter_has_timestamps && self.stamps.is_none() {
            self.stamps = Some(Stamps {
                set: dev.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("pass2 timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: STAMPS,
                }),
                resolved: dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("pass2 timestamps"),
                    size: STAMPS as u64 * 8,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
            });
            self.allocations += 2;
        }
        if compact {
            for (i, c) in chunks.iter().enumerate() {
                match self.compact.get(i) {
                    Some(b) if b.capacity() >= c.count => {}
                    _ => {
                        let b = super::compact::CompactBuffers::new(ctx, c.count);
                        if i < self.compact.len() {
                            self.compact[i] = b;
                        } else {
                            self.compact.push(b);
                        }
                        self.allocations += 5;
                    }
                }
            }
        }
        if self.info.is_none() || self.info_chunks < chunks.len() {
            self.info = Some(dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass2 info read-back"),
                size: INFO_ARGS + 16 * chunks.len().max(1) as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
            self.info_chunks = chunks.len().max(1);
            self.allocations += 1;
        }
    }

    /// Bytes of the buffers and textures held.
    pub fn bytes(&self) -> u64 {
        let target = self.target.as_ref().map_or(0, |t| {
            let (w, h) = t.size;
            w as u64 * h as u64 * t.format.bytes_per_pixel() as u64 + t.staging.size()
        });
        target + self.compact.iter().map(|b| b.bytes()).sum::<u64>()
    }
}

/// Seconds spent by one pass 2.
#[derive(Clone, Copy, Debug)]
pub struct Pass2Times {
    /// Submission to queue idle, wall clock.
    pub wall: f64,
    /// Between the render pass's begin and end timestamps (device clock), where the
    /// device has timestamp queries.
    pub gpu: Option<f64>,
    /// The compaction's compute pass on the device clock (compacted draw only).
    pub compact_gpu: Option<f64>,
    /// Triangles sent to the rasterizer (the full draw: 4 per tet).
    pub triangles: u64,
    /// Target copy and map, wall clock.
    pub readback: f64,
}

/// Copies a buffer into host memory.
pub fn read_buffer(ctx: &GpuContext, src: &wgpu::Buffer) -> Result<Vec<u8>> {
    read_buffer_range(ctx, src, src.size())
}

/// Copies the first `size` bytes of a buffer into host memory.
pub fn read_buffer_range(ctx: &GpuContext, src: &wgpu::Buffer, size: u64) -> Result<Vec<u8>> {
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("staging"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
    ctx.queue.submit([enc.finish()]);
    map_read(ctx, &staging)
}

fn map_read(ctx: &GpuContext, staging: &wgpu::Buffer) -> Result<Vec<u8>> {
    map_read_range(ctx, staging, staging.size())
}

/// Maps the first `size` bytes of a MAP_READ buffer (after the queue is idle) and
/// copies them out.
pub(crate) fn map_read_range(
    ctx: &GpuContext,
    staging: &wgpu::Buffer,
    size: u64,
) -> Result<Vec<u8>> {
    let (tx, rx) = std::sync::mpsc::channel();
    staging
        .slice(..size)
        .map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
    ctx.wait()?;
    rx.recv()?
        .map_err(|e| anyhow::anyhow!("mapping a read-back buffer failed: {e}"))?;
    let data = staging
        .slice(..size)
        .get_mapped_range()
        .map_err(|e| anyhow::anyhow!("read-back range: {e}"))?
        .to_vec();
    staging.unmap();
    Ok(data)
}

/// IEEE half → f32 (the Rgba16Float fallback target).
fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let mant = (h & 0x3ff) as f32;
    match exp {
        0 => sign * mant * 2f32.powi(-24),
        31 if mant == 0.0 => sign * f32::INFINITY,
        31 => f32::NAN,
        e => sign * (1.0 + mant / 1024.0) * 2f32.powi(e - 15),
    }
}

/// Bytes per row of a `w`-pixel read-back (rows padded to wgpu's copy alignment).
fn padded_row(w: u32, fmt: TargetFormat) -> u32 {
    (w * fmt.bytes_per_pixel()).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

fn read_target(
    ctx: &GpuContext,
    tex: &wgpu::Texture,
    staging: &wgpu::Buffer,
    fmt: TargetFormat,
    w: u32,
    h: u32,
) -> Result<Image> {
    let bpp = fmt.bytes_per_pixel();
    let row = padded_row(w, fmt);
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        tex.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: staging,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    ctx.queue.submit([enc.finish()]);
    let bytes = map_read(ctx, staging)?;
    let mut image = Image::new(w, h);
    for y in 0..h {
        let line = &bytes[(y * row) as usize..(y * row + w * bpp) as usize];
        for x in 0..w {
            let px = &line[(x * bpp) as usize..((x + 1) * bpp) as usize];
            let v = match fmt {
                TargetFormat::Rgba32Float => {
                    let c = |i: usize| {
                        f32::from_le_bytes([px[4 * i], px[4 * i + 1], px[4 * i + 2], px[4 * i + 3]])
                    };
                    [c(0), c(1), c(2), c(3)]
                }
                TargetFormat::Rgba16Float => {
                    let c = |i: usize| f16_to_f32(u16::from_le_bytes([px[2 * i], px[2 * i + 1]]));
                    [c(0), c(1), c(2), c(3)]
                }
            };
            image.set(x, y, v);
        }
    }
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every (method, projection, draw) has its own slot: two sharing one would render
    /// with the other's specialisation.
    #[test]
    fn pipeline_slots_are_distinct() {
        let mut seen = [false; PIPELINES];
        for (m, perspective, compact) in pipeline_keys() {
            let i = pipeline_index(m, perspective, compact);
            assert!(!seen[i], "slot {i} reused");
            seen[i] = true;
        }
        assert!(seen.iter().all(|&s| s));
    }
}
