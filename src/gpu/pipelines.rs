//! The GPU handle: a [`GpuDevice`] and the pipelines built on it once (pass 1, pass 2
//! with its Ψ table, and the GPU sort on first use). Every pass takes the device alone;
//! only this handle knows the passes, so the device is a leaf.

use super::context::{GpuDevice, TargetFormat};
use super::error::{GpuError, NoAdapter, Result};
use super::pass1::Pass1;
use super::pass2::Renderer;
use super::sort::GpuSort;
use std::sync::OnceLock;

/// Pipelines built once per device.
pub struct Pipelines {
    pub pass1: Pass1,
    pub renderer: Renderer,
    /// Built on first use: most runs on a software adapter never sort on the GPU.
    pub sort: OnceLock<GpuSort>,
}

impl Pipelines {
    pub fn gpu_sort(&self, ctx: &GpuDevice) -> &GpuSort {
        self.sort.get_or_init(|| GpuSort::new(ctx))
    }
}

/// A device and its pipelines. It dereferences to the [`GpuDevice`], so `ctx.device`,
/// `ctx.queue`, `ctx.adapter` and every pass's `&GpuDevice` argument take it as is.
pub struct GpuContext {
    gpu: GpuDevice,
    pipelines: OnceLock<Pipelines>,
}

impl std::ops::Deref for GpuContext {
    type Target = GpuDevice;

    fn deref(&self) -> &GpuDevice {
        &self.gpu
    }
}

impl GpuContext {
    /// Opens the adapter chosen by the environment (or wgpu's default).
    pub fn new() -> Result<GpuContext, NoAdapter> {
        Ok(GpuContext::on(pollster::block_on(GpuDevice::open(None))?))
    }

    /// As [`GpuContext::new`], but with the Rgba16Float fallback target even where
    /// FLOAT32_BLENDABLE exists (to test the fallback on any adapter).
    pub fn new_half_float() -> Result<GpuContext, NoAdapter> {
        let gpu = pollster::block_on(GpuDevice::open(Some(TargetFormat::Rgba16Float)))?;
        Ok(GpuContext::on(gpu))
    }

    /// A handle on `gpu`, its pipelines not built yet.
    pub fn on(gpu: GpuDevice) -> GpuContext {
        GpuContext {
            gpu,
            pipelines: OnceLock::new(),
        }
    }

    /// Leaves timestamp queries out of every pass from now on (before the first
    /// frame): a captured case then runs on adapters without them too.
    pub fn without_timestamps(mut self) -> GpuContext {
        self.gpu.adapter_has_timestamps = false;
        self
    }

    /// The device alone.
    pub fn device(&self) -> &GpuDevice {
        &self.gpu
    }

    /// As [`GpuContext::new`], with shaders read from `dir` where present
    /// (see [`super::shaders::ShaderSet::from_dir`]).
    pub fn with_shader_dir(dir: &std::path::Path) -> Result<GpuContext> {
        GpuContext::with_options(Some(dir), false)
    }

    /// A context with shaders from `dir` where given and, if `half_float`, the
    /// Rgba16Float target (`ptkit bench --shaders --half-float`).
    pub fn with_options(dir: Option<&std::path::Path>, half_float: bool) -> Result<GpuContext> {
        let shaders = dir.map(super::shaders::ShaderSet::from_dir).transpose()?;
        let mut ctx = if half_float {
            GpuContext::new_half_float()?
        } else {
            GpuContext::new()?
        };
        if let (Some(s), Some(dir)) = (shaders, dir) {
            ctx.gpu.shaders = s;
            ctx.build_pipelines_checked()
                .map_err(|message| GpuError::PipelineMismatch {
                    dir: dir.to_path_buf(),
                    message,
                })?;
        }
        Ok(ctx)
    }

    /// Builds every pipeline now, inside a validation error scope. naga has already
    /// validated each file on its own; what only wgpu can see is a shader that does not
    /// match ptkit's bind group layouts, or a pass 2 without the `METHOD` and
    /// `PERSPECTIVE` override constants. Without the scope that is a panic in wgpu's
    /// default error handler at the first frame.
    ///
    /// The error is wgpu's message ([`GpuError::PipelineMismatch`] adds the folder).
    fn build_pipelines_checked(&self) -> std::result::Result<(), String> {
        self.device.push_error_scope();
        self.pipelines().renderer.build_all_pipelines(self);
        match self.device.pop_error_scope() {
            Ok(None) => Ok(()),
            // The device's message already lists the chain of causes.
            Ok(Some(e)) => Err(e),
            Err(e) => Err(self.exec_error(e).to_string()),
        }
    }

    /// Pass 1 and pass 2 pipelines and the Ψ table, built on first use.
    pub fn pipelines(&self) -> &Pipelines {
        self.pipelines.get_or_init(|| Pipelines {
            pass1: Pass1::new(self),
            renderer: Renderer::new(self),
            sort: OnceLock::new(),
        })
    }
}
