//! Pass 2 (raster): the fans of pass 1's records, integrated per fragment and blended
//! back to front into the float target; then read back into an [`Image`].

use super::api;
use super::bind::{self, params_entry, storage_entry, table_entry};
use super::context::{GpuDevice, TargetFormat};
use super::layout::{self, CameraUniform, Pass2Params};
use super::pass1::Pass1Output;
use super::raster_state::{fan_primitive, over_blend};
use super::readback::read_target;
use super::scratch::{encode_info, resolve_info, Pass2Scratch, STAMP_COMPACT, STAMP_DRAW};
use super::tables::{self, table_texture, texture_3d, PreintTable, TfTable};
use super::upload::GpuMesh;
use super::{GpuError, Result};
use ptkit_reference::{Image, Method};

/// The pass-2 pipelines and the Ψ table, built once per context.
pub struct Renderer {
    module: api::ShaderModule,
    layout: api::PipelineLayout,
    /// One pipeline per (method, projection, draw), built on first use: the method and
    /// the projection are override constants of both stages (`METHOD`,
    /// `PERSPECTIVE` in `shaders/pass2_raster.wgsl`). Index: [`pipeline_index`].
    pipelines: [std::sync::OnceLock<api::RenderPipeline>; PIPELINE_SLOTS],
    compactor: super::compact::Compactor,
    /// `ptkit bench --floor`'s pipelines, built on first use.
    floors: super::floor::FloorPipelines,
    bgl: api::BindGroupLayout,
    psi_view: api::TextureView,
    psi_n: u32,
    /// Bound when the method is not pre-integration.
    dummy_preint: api::TextureView,
    target: TargetFormat,
}

impl Renderer {
    pub fn new(ctx: &GpuDevice) -> Renderer {
        Self::with_psi_table(ctx, &tables::psi_table(tables::PSI_SIDE), tables::PSI_SIDE)
            .expect("the built-in Ψ table is square")
    }

    /// A renderer sampling a Ψ table built elsewhere (e.g. the oracle's, so that an L2
    /// check uses the same table): `n`×`n`, `data[i_b·n + i_f]`, γ nodes i/(n−1).
    pub fn with_psi_table(ctx: &GpuDevice, psi: &[f32], n: usize) -> Result<Renderer> {
        if n < 2 || psi.len() != n * n {
            return Err(GpuError::PsiTableSize {
                entries: psi.len(),
                n,
            });
        }
        let vs_fs = wgpu::ShaderStages::VERTEX_FRAGMENT;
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
                    table_entry(4, wgpu::TextureViewDimension::D1),
                    table_entry(5, wgpu::TextureViewDimension::D2),
                    table_entry(6, wgpu::TextureViewDimension::D3),
                    storage_entry(7, true, wgpu::ShaderStages::VERTEX),
                    // The TF's control points: node ranges per fan vertex, the split loop
                    // per fragment (split-partial-pre only).
                    storage_entry(8, true, vs_fs),
                ],
            });
        let layout = ctx
            .device
            .create_pipeline_layout(&api::PipelineLayoutDescriptor {
                label: Some("pass2"),
                bind_group_layouts: &[&bgl],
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
            floors: Default::default(),
            bgl,
            psi_view,
            psi_n,
            dummy_preint,
            target: ctx.target_format,
        })
    }

    /// Builds the pipeline of every (method, projection, draw) now (`--shaders`: so that a
    /// mismatched shader fails before the first frame).
    pub(crate) fn build_all_pipelines(&self, ctx: &GpuDevice) {
        for (method_id, perspective, compact) in pipeline_keys() {
            self.pipeline(ctx, method_id, perspective, compact);
        }
    }

    /// The render pipeline for `method_id` (a `layout::METHOD_*`), the projection and
    /// the draw (compacted: `raster_compact_vs`; full: `raster_vs`).
    fn pipeline(
        &self,
        ctx: &GpuDevice,
        method_id: u32,
        perspective: bool,
        compact: bool,
    ) -> &api::RenderPipeline {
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
            ctx.device
                .create_render_pipeline(&api::RenderPipelineDescriptor {
                    label: Some(vertex_entry),
                    layout: &self.layout,
                    module: &self.module,
                    vertex_entry,
                    fragment_entry,
                    constants: &constants,
                    primitive: fan_primitive(),
                    target: wgpu::ColorTargetState {
                        format: self.target.wgpu(),
                        blend: Some(over_blend()),
                        write_mask: wgpu::ColorWrites::ALL,
                    },
                })
        })
    }

    /// Draws every chunk of `pass1`, farthest first, and reads the target back:
    /// (image, pass-2 wall seconds, read-back wall seconds). Compacted draw with the
    /// frustum cull ([`DrawOptions::default`]).
    pub fn render(
        &self,
        ctx: &GpuDevice,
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
        ctx: &GpuDevice,
        mesh: &GpuMesh,
        pass1: &Pass1Output,
        tf: &TfTable,
        method: Method,
        preint: Option<&PreintTable>,
    ) -> Result<(Image, Pass2Times)> {
        let frame = Pass2Frame {
            mesh,
            tf,
            method,
            preint,
            draw: DrawOptions::default(),
            floor: None,
        };
        self.render_with(ctx, &frame, pass1, &mut Pass2Scratch::default())
    }

    /// [`Renderer::render_timed`] with a choice of draw and with buffers kept in
    /// `scratch` between calls: a second frame of the same size and chunking creates
    /// no buffer, texture or query set.
    pub fn render_with(
        &self,
        ctx: &GpuDevice,
        frame: &Pass2Frame,
        pass1: &Pass1Output,
        scratch: &mut Pass2Scratch,
    ) -> Result<(Image, Pass2Times)> {
        let mut times = self.draw(ctx, frame, pass1, scratch, true)?;
        let (image, readback) = self.read_image(ctx, scratch, &pass1.camera)?;
        times.readback = readback;
        Ok((image, times))
    }

    /// Pass 2 of `pass1`'s chunks into `scratch`'s target, not read back
    /// (`readback` 0): cleared first where `clear`, else drawn over what the previous
    /// call left there, so that a frame drawn window by window of its order
    /// ([`super::Scene`]) blends as one pass over all of it would.
    pub fn draw(
        &self,
        ctx: &GpuDevice,
        frame: &Pass2Frame,
        pass1: &Pass1Output,
        scratch: &mut Pass2Scratch,
        clear: bool,
    ) -> Result<Pass2Times> {
        let Pass2Frame {
            mesh,
            tf,
            method,
            preint,
            draw,
            floor,
        } = *frame;
        let cam = &pass1.camera;
        let (w, h) = (cam.width, cam.height);
        let max_dim = ctx.limits.max_texture_dimension_2d;
        if w == 0 || h == 0 || w > max_dim || h > max_dim {
            return Err(GpuError::ImageSize {
                width: w,
                height: h,
                max: max_dim,
                adapter: ctx.adapter.name.clone(),
            });
        }
        let method_id = gpu_method_id(method)?;
        if method == Method::PreIntegrated && preint.is_none() {
            return Err(GpuError::MissingPreintTable);
        }
        if method == Method::SplitPartialPre {
            if let Some(why) = &tf.nodes.unusable {
                return Err(GpuError::SplitUnusable { why: why.clone() });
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
        let perspective = !cam.is_orthographic();
        let pipeline = match floor {
            Some(f) if draw.compact => {
                self.floors
                    .pipeline(ctx, &self.layout, f, perspective, self.target)
            }
            _ => self.pipeline(ctx, method_id, perspective, draw.compact),
        };
        scratch.prepare(ctx, self.target, w, h, &pass1.chunks, draw.compact);
        let scratch = &*scratch;
        let params_buf = scratch.params.as_ref().expect("prepared");
        ctx.queue
            .write_buffer(params_buf, 0, bytemuck::bytes_of(&params));
        let groups = self.bind_groups(ctx, mesh, pass1, tf, preint, params_buf);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        let compacted = draw.compact && !pass1.chunks.is_empty();
        if compacted {
            self.encode_compaction(ctx, &mut enc, pass1, scratch, draw.frustum);
        }
        let target = &scratch.target.as_ref().expect("prepared").texture;
        let view = target.create_view(&Default::default());
        let pass = DrawPass {
            view: &view,
            clear,
            pipeline,
            groups: &groups,
            compact: draw.compact,
        };
        encode_draw(&mut enc, &pass, pass1, scratch);
        encode_info(&mut enc, scratch, pass1.chunks.len(), draw.compact);
        ctx.queue.submit([enc.finish()]);
        ctx.wait()?;
        let wall = t0.elapsed().as_secs_f64();
        let (compacted, gpu, compact_gpu) = resolve_info(ctx, scratch, pass1, draw.compact)?;
        let full_per_tet = (FULL_DRAW_VERTICES / 3) as u64;
        let triangles = compacted.unwrap_or_else(|| {
            pass1
                .chunks
                .iter()
                .map(|c| full_per_tet * c.count as u64)
                .sum()
        });
        Ok(Pass2Times {
            wall,
            gpu,
            compact_gpu,
            triangles,
            readback: 0.0,
        })
    }

    /// `scratch`'s target (drawn by [`Renderer::draw`] for `cam`) as an image, and the
    /// read-back's wall seconds.
    pub fn read_image(
        &self,
        ctx: &GpuDevice,
        scratch: &Pass2Scratch,
        cam: &ptkit_reference::Camera,
    ) -> Result<(Image, f64)> {
        let t = std::time::Instant::now();
        let target = scratch.target.as_ref().expect("drawn before read back");
        let image = read_target(
            ctx,
            &target.texture,
            &target.staging,
            self.target,
            cam.width,
            cam.height,
        )?;
        Ok((image, t.elapsed().as_secs_f64()))
    }

    /// One bind group per chunk of `pass1`.
    fn bind_groups(
        &self,
        ctx: &GpuDevice,
        mesh: &GpuMesh,
        pass1: &Pass1Output,
        tf: &TfTable,
        preint: Option<&PreintTable>,
        params: &api::Buffer,
    ) -> Vec<api::BindGroup> {
        let preint_view = preint.map_or(&self.dummy_preint, |p| &p.view);
        pass1
            .chunks
            .iter()
            .map(|c| {
                ctx.device.create_bind_group(&api::BindGroupDescriptor {
                    label: Some("pass2"),
                    layout: &self.bgl,
                    entries: &[
                        bind::buffer(0, params),
                        bind::buffer(1, &mesh.vertices),
                        bind::buffer(2, &c.tets),
                        bind::buffer(3, &c.records),
                        bind::texture(4, &tf.view),
                        bind::texture(5, &self.psi_view),
                        bind::texture(6, preint_view),
                        bind::buffer(7, &c.draw_flags),
                        bind::buffer(8, &tf.nodes.buffer),
                    ],
                })
            })
            .collect()
    }

    /// The compaction's compute pass: every chunk's index list and indirect draw
    /// arguments ([`super::compact`]), timed between [`STAMP_COMPACT`] and the next slot.
    fn encode_compaction(
        &self,
        ctx: &GpuDevice,
        enc: &mut api::CommandEncoder,
        pass1: &Pass1Output,
        scratch: &Pass2Scratch,
        frustum: bool,
    ) {
        let mut pass =
            enc.begin_compute_pass(scratch.stamps.as_ref().map(|s| api::PassTimestampWrites {
                query_set: &s.set,
                beginning_of_pass_write_index: Some(STAMP_COMPACT),
                end_of_pass_write_index: Some(STAMP_COMPACT + 1),
            }));
        for (c, bufs) in pass1.chunks.iter().zip(&scratch.compact) {
            self.compactor.encode(ctx, &mut pass, c, bufs, frustum);
        }
    }
}

/// What one render pass of pass 2 draws with.
struct DrawPass<'a> {
    view: &'a api::TextureView,
    /// Clear `view` to transparent black first; else draw over it.
    clear: bool,
    pipeline: &'a api::RenderPipeline,
    /// One per chunk.
    groups: &'a [api::BindGroup],
    compact: bool,
}

/// The render pass: every chunk's fans, farthest chunk first, blended into the view,
/// timed between [`STAMP_DRAW`] and the next slot.
fn encode_draw(
    enc: &mut api::CommandEncoder,
    p: &DrawPass,
    pass1: &Pass1Output,
    scratch: &Pass2Scratch,
) {
    let (pipeline, groups, compact) = (p.pipeline, p.groups, p.compact);
    let mut pass = enc.begin_render_pass(&api::RenderPassDescriptor {
        view: p.view,
        clear: p.clear.then_some(wgpu::Color::TRANSPARENT),
        timestamp_writes: scratch.stamps.as_ref().map(|s| api::PassTimestampWrites {
            query_set: &s.set,
            beginning_of_pass_write_index: Some(STAMP_DRAW),
            end_of_pass_write_index: Some(STAMP_DRAW + 1),
        }),
    });
    // Chunks are consecutive slices of the back-to-front order, and primitives
    // blend in submission order, so drawing them in turn keeps the order.
    pass.set_pipeline(pipeline);
    if compact {
        for ((c, bg), bufs) in pass1.chunks.iter().zip(groups).zip(&scratch.compact) {
            if c.count > 0 {
                pass.set_bind_group(0, bg);
                pass.set_index_buffer_u32(&bufs.indices);
                pass.draw_indexed_indirect(&bufs.args, 0);
            }
        }
    } else {
        for (c, bg) in pass1.chunks.iter().zip(groups) {
            pass.set_bind_group(0, bg);
            pass.draw(0..FULL_DRAW_VERTICES, 0..c.count);
        }
    }
}

/// The id pass 2's `METHOD` override constant takes for `method`.
fn gpu_method_id(method: Method) -> Result<u32> {
    Ok(match method {
        Method::AverageColour => layout::METHOD_AVERAGE_COLOUR,
        Method::AverageScalar => layout::METHOD_AVERAGE_SCALAR,
        Method::PartialPre => layout::METHOD_PARTIAL_PRE,
        Method::PreIntegrated => layout::METHOD_PRE_INTEGRATED,
        Method::SplitPartialPre => layout::METHOD_SPLIT_PARTIAL_PRE,
        Method::Exact => return Err(GpuError::OracleOnlyMethod),
    })
}

/// Every method id pass 2 is specialised for.
const GPU_METHODS: [u32; 5] = [
    layout::METHOD_AVERAGE_COLOUR,
    layout::METHOD_AVERAGE_SCALAR,
    layout::METHOD_PARTIAL_PRE,
    layout::METHOD_PRE_INTEGRATED,
    layout::METHOD_SPLIT_PARTIAL_PRE,
];
/// Pipelines per method: orthographic or perspective, times full or compacted draw.
const VARIANTS_PER_METHOD: usize = 4;
/// Slots of [`Renderer`]'s pipeline table.
const PIPELINE_SLOTS: usize = GPU_METHODS.len() * VARIANTS_PER_METHOD;
/// Vertices per tet in the full draw (`raster_vs`): four fan triangles, class 2's count
/// and the most any class needs; the shader moves the unused ones off screen.
const FULL_DRAW_VERTICES: u32 = 12;

/// Every (method id, perspective, compacted draw) a pass-2 pipeline is built for.
fn pipeline_keys() -> impl Iterator<Item = (u32, bool, bool)> {
    GPU_METHODS.into_iter().flat_map(|m| {
        [(false, false), (false, true), (true, false), (true, true)]
            .into_iter()
            .map(move |(perspective, compact)| (m, perspective, compact))
    })
}

/// Slot of a pass-2 pipeline in [`Renderer`]'s table.
fn pipeline_index(method_id: u32, perspective: bool, compact: bool) -> usize {
    debug_assert!((method_id as usize) < GPU_METHODS.len());
    method_id as usize * VARIANTS_PER_METHOD + (perspective as usize) * 2 + compact as usize
}

/// What pass 2 draws pass 1's records with: the mesh, the tables, the method and the
/// draw.
#[derive(Clone, Copy)]
pub struct Pass2Frame<'a> {
    pub mesh: &'a GpuMesh,
    pub tf: &'a TfTable,
    pub method: Method,
    pub preint: Option<&'a PreintTable>,
    pub draw: DrawOptions,
    /// Draw `ptkit bench --floor`'s floor instead (the compacted draw only).
    pub floor: Option<super::floor::Floor>,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every (method, projection, draw) has its own slot: two sharing one would render
    /// with the other's specialisation.
    #[test]
    fn pipeline_slots_are_distinct() {
        let mut seen = [false; PIPELINE_SLOTS];
        for (m, perspective, compact) in pipeline_keys() {
            let i = pipeline_index(m, perspective, compact);
            assert!(!seen[i], "slot {i} reused");
            seen[i] = true;
        }
        assert!(seen.iter().all(|&s| s));
    }
}
