//! Pass 2 (raster): the fans of pass 1's records, integrated per fragment and blended
//! back to front into the float target; then read back into an [`Image`].

use super::context::{GpuContext, TargetFormat};
use super::layout::{self, CameraUniform, Pass2Params};
use super::pass1::{storage_entry, uniform_entry, Pass1Output};
use super::tables;
use super::upload::GpuMesh;
use anyhow::{bail, Result};
use ptkit_reference::{Image, Method, TransferFunction};
use wgpu::util::DeviceExt;

/// The TF as pass 2 samples it: a storage buffer of `n` (k, τ) texels.
pub struct TfTable {
    buffer: wgpu::Buffer,
    n: u32,
    domain: (f32, f32),
}

impl TfTable {
    pub fn new(ctx: &GpuContext, tf: &TransferFunction, n: usize) -> Result<TfTable> {
        let texels = tables::tf_table(tf, n)?;
        let buffer = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("tf table"),
                contents: bytemuck::cast_slice(&texels),
                usage: wgpu::BufferUsages::STORAGE,
            });
        let (s0, s1) = tf.domain();
        Ok(TfTable {
            buffer,
            n: n as u32,
            domain: (s0 as f32, s1 as f32),
        })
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
    let tex = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("preint table"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D3,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    ctx.queue.write_texture(
        tex.as_image_copy(),
        bytemuck::cast_slice(data),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(n[0] * 16),
            rows_per_image: Some(n[1]),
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

/// The pass-2 pipeline and the Ψ table, built once per context.
pub struct Renderer {
    pipeline: wgpu::RenderPipeline,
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
                    uniform_entry(0, vs_fs),
                    // Vertices and tets are read by the fragment stage too (perspective).
                    storage_entry(1, true, vs_fs),
                    storage_entry(2, true, vs_fs),
                    // Records too: the fragment stage clamps to the thick vertex's thickness.
                    storage_entry(3, true, vs_fs),
                    storage_entry(4, true, fs),
                    texture_entry(5, wgpu::TextureViewDimension::D2),
                    texture_entry(6, wgpu::TextureViewDimension::D3),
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
        let blend = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
            operation: wgpu::BlendOperation::Add,
        };
        let pipeline = ctx
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("pass2"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("raster_vs"),
                    compilation_options: Default::default(),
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
                    module: &module,
                    entry_point: Some("raster_fs"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: ctx.target_format.wgpu(),
                        blend: Some(wgpu::BlendState {
                            color: blend,
                            alpha: blend,
                        }),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            });
        let psi_n = n as u32;
        let size = wgpu::Extent3d {
            width: psi_n,
            height: psi_n,
            depth_or_array_layers: 1,
        };
        let tex = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("psi table"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        ctx.queue.write_texture(
            tex.as_image_copy(),
            bytemuck::cast_slice(psi),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(psi_n * 4),
                rows_per_image: Some(psi_n),
            },
            size,
        );
        let dummy_preint = texture_3d(ctx, &[[0.0; 4]; 8], [2, 2, 2]);
        Ok(Renderer {
            pipeline,
            bgl,
            psi_view: tex.create_view(&Default::default()),
            psi_n,
            dummy_preint,
            target: ctx.target_format,
        })
    }

    /// Draws every chunk of `pass1`, farthest first, and reads the target back:
    /// (image, pass-2 wall seconds, read-back wall seconds).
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
            Method::Exact => bail!(
                "method 'exact' is oracle-only; the GPU implements {:?}",
                Method::GPU.map(|m| m.name())
            ),
        };
        if method == Method::PreIntegrated && preint.is_none() {
            bail!("method pre-integrated needs a pre-integration table");
        }
        let t0 = std::time::Instant::now();
        let params = Pass2Params {
            camera: CameraUniform::in_frame(cam, &mesh.frame),
            method: method_id,
            tf_n: tf.n,
            tf_s0: tf.domain.0,
            tf_s1: tf.domain.1,
            psi_n: self.psi_n,
            pre_ns: preint.map_or(2, |p| p.ns),
            pre_nl: preint.map_or(2, |p| p.nl),
            pre_lmax: preint.map_or(1.0, |p| p.l_max),
        };
        let dev = &ctx.device;
        let params = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("pass2 params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let target = dev.create_texture(&wgpu::TextureDescriptor {
            label: Some("target"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: self.target.wgpu(),
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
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
                            resource: params.as_entire_binding(),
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
                            resource: tf.buffer.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 5,
                            resource: wgpu::BindingResource::TextureView(&self.psi_view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 6,
                            resource: wgpu::BindingResource::TextureView(preint_view),
                        },
                    ],
                })
            })
            .collect();
        let stamps = ctx.adapter_has_timestamps.then(|| {
            let set = dev.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass2 timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            });
            let resolved = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass2 timestamps"),
                size: 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (set, resolved)
        });
        let mut enc = dev.create_command_encoder(&Default::default());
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
                timestamp_writes: stamps
                    .as_ref()
                    .map(|(set, _)| wgpu::RenderPassTimestampWrites {
                        query_set: set,
                        beginning_of_pass_write_index: Some(0),
                        end_of_pass_write_index: Some(1),
                    }),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            // Chunks are consecutive slices of the back-to-front order, and primitives
            // blend in submission order, so drawing them in turn keeps the order.
            for (c, bg) in pass1.chunks.iter().zip(&groups) {
                pass.set_bind_group(0, bg, &[]);
                pass.draw(0..12, 0..c.count);
            }
        }
        if let Some((set, resolved)) = &stamps {
            enc.resolve_query_set(set, 0..2, resolved, 0);
        }
        ctx.queue.submit([enc.finish()]);
        ctx.wait()?;
        let wall = t0.elapsed().as_secs_f64();
        let gpu = match &stamps {
            Some((_, resolved)) => {
                let bytes = read_buffer(ctx, resolved)?;
                let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes);
                let period_ns = ctx.queue.get_timestamp_period() as f64;
                Some(ticks[1].saturating_sub(ticks[0]) as f64 * period_ns * 1e-9)
            }
            None => None,
        };
        let t1 = std::time::Instant::now();
        let image = read_target(ctx, &target, self.target, w, h)?;
        let readback = t1.elapsed().as_secs_f64();
        Ok((
            image,
            Pass2Times {
                wall,
                gpu,
                readback,
            },
        ))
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
    /// Target copy and map, wall clock.
    pub readback: f64,
}

/// Copies a buffer into host memory.
pub fn read_buffer(ctx: &GpuContext, src: &wgpu::Buffer) -> Result<Vec<u8>> {
    let size = src.size();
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
    let (tx, rx) = std::sync::mpsc::channel();
    staging.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    rx.recv()?
        .map_err(|e| anyhow::anyhow!("mapping a read-back buffer failed: {e}"))?;
    let data = staging
        .slice(..)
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

fn read_target(
    ctx: &GpuContext,
    tex: &wgpu::Texture,
    fmt: TargetFormat,
    w: u32,
    h: u32,
) -> Result<Image> {
    let bpp = fmt.bytes_per_pixel();
    let row =
        (w * bpp).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("target read-back"),
        size: row as u64 * h as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        tex.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &staging,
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
    let bytes = map_read(ctx, &staging)?;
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
