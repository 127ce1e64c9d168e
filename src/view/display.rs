//! The window side: a winit window, its wgpu surface on a device of its own, and egui's
//! wgpu painter. The volume image reaches it as an 8-bit egui texture (read back from
//! the headless render context, see docs/viewer.md "How the image gets on screen").

use super::{Result, ViewError};
use std::sync::Arc;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

pub struct Display {
    pub window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    renderer: egui_wgpu::Renderer,
    /// The presenting adapter and the surface format (for the screen notes).
    pub summary: String,
    /// True when the surface is 8-bit UNORM: egui then writes the texture's bytes
    /// unchanged (its gamma-framebuffer shader path with a white tint).
    pub exact_bytes: bool,
}

impl Display {
    pub fn new(
        event_loop: &ActiveEventLoop,
        attrs: winit::window::WindowAttributes,
    ) -> Result<Display> {
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|cause| ViewError::Window { cause })?,
        );
        let instance = wgpu::Instance::new(
            wgpu::InstanceDescriptor {
                backends: wgpu::Backends::PRIMARY,
                ..wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
                    event_loop.owned_display_handle(),
                ))
            }
            .with_env(),
        );
        let surface = instance
            .create_surface(window.clone())
            .map_err(|cause| ViewError::Surface { cause })?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|e| {
            crate::gpu::GpuError::from(crate::gpu::NoAdapter {
                detail: format!("no adapter can present to this window: {e}"),
            })
        })?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ptkit view display"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|cause| ViewError::DisplayDevice { cause })?;
        let caps = surface.get_capabilities(&adapter);
        // egui wants a gamma-space (non-sRGB) 8-bit target: then the texture bytes pass
        // through its shader unchanged.
        let unorm = [
            wgpu::TextureFormat::Bgra8Unorm,
            wgpu::TextureFormat::Rgba8Unorm,
        ];
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| unorm.contains(f))
            .or_else(|| caps.formats.first().copied())
            .ok_or(ViewError::NoSurfaceFormat)?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::Fifo,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .iter()
                .copied()
                .find(|m| *m == wgpu::CompositeAlphaMode::Opaque)
                .or_else(|| caps.alpha_modes.first().copied())
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
        };
        surface.configure(&device, &config);
        let renderer = egui_wgpu::Renderer::new(
            &device,
            format,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                // Dithering would add noise to the image bytes.
                dithering: false,
                predictable_texture_filtering: false,
            },
        );
        let info = adapter.get_info();
        Ok(Display {
            window,
            surface,
            device,
            queue,
            summary: format!("{} ({:?}), surface {format:?}", info.name, info.backend),
            exact_bytes: unorm.contains(&format),
            config,
            renderer,
        })
    }

    pub fn resize(&mut self, width: u32, height: u32) {
        if width > 0 && height > 0 {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(&self.device, &self.config);
        }
    }

    /// Uploads egui's texture changes, draws its shapes and presents. Returns false when
    /// the frame was skipped (surface outdated or occluded).
    pub fn paint(&mut self, ctx: &egui::Context, mut output: egui::FullOutput) -> Result<bool> {
        // egui insists that every texture delta is applied (it panics on dropping one).
        let mut textures = std::mem::take(&mut output.textures_delta);
        for (id, deltas) in textures.set.drain() {
            for delta in &deltas {
                self.renderer
                    .update_texture(&self.device, &self.queue, id, delta);
            }
        }
        let painted = self.paint_shapes(ctx, output);
        for id in textures.free.drain() {
            self.renderer.free_texture(&id);
        }
        painted
    }

    fn paint_shapes(&mut self, ctx: &egui::Context, output: egui::FullOutput) -> Result<bool> {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.device, &self.config);
                return Ok(false);
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(false)
            }
            wgpu::CurrentSurfaceTexture::Validation => return Err(ViewError::AcquireFrame),
        };
        let ppp = output.pixels_per_point;
        let jobs = ctx.tessellate(output.shapes, ppp);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: ppp,
        };
        let view = frame.texture.create_view(&Default::default());
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("egui"),
            });
        let extra =
            self.renderer
                .update_buffers(&self.device, &self.queue, &mut enc, &jobs, &screen);
        {
            let pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.renderer
                .render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        self.queue
            .submit(extra.into_iter().chain(std::iter::once(enc.finish())));
        self.window.pre_present_notify();
        self.queue.present(frame);
        Ok(true)
    }

    /// Blocks until the display device's queue is idle.
    pub fn wait(&self) {
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }
}
