//! The headless wgpu context: one adapter, one device, one queue.
//!
//! The adapter honours `WGPU_BACKEND` (through `InstanceDescriptor::with_env`) and
//! `WGPU_ADAPTER_NAME` (a case-insensitive substring of the adapter name; wgpu's own
//! helper panics when nothing matches, so the match is done here and a miss is a
//! [`NoAdapter`] error).

use super::NoAdapter;
use std::fmt;

/// Which adapter produced a result. Every output that shows GPU numbers prints it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct AdapterSummary {
    pub name: String,
    pub backend: String,
    pub driver: String,
    pub driver_info: String,
    pub device_type: String,
}

impl fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({}, {}, driver {} {})",
            self.name, self.backend, self.device_type, self.driver, self.driver_info
        )
    }
}

/// The colour format pass 2 blends into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum TargetFormat {
    /// Adapter has FLOAT32_BLENDABLE.
    Rgba32Float,
    /// Fallback: half floats, 11-bit mantissa (tolerance in docs/gpu.md).
    Rgba16Float,
}

impl TargetFormat {
    pub fn wgpu(self) -> wgpu::TextureFormat {
        match self {
            TargetFormat::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
            TargetFormat::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
        }
    }

    pub fn bytes_per_pixel(self) -> u32 {
        match self {
            TargetFormat::Rgba32Float => 16,
            TargetFormat::Rgba16Float => 8,
        }
    }
}

pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter: AdapterSummary,
    pub limits: wgpu::Limits,
    pub target_format: TargetFormat,
    /// The device has `Features::TIMESTAMP_QUERY` (requested whenever the adapter
    /// offers it): pass 2 is then also timed on the GPU's clock.
    pub adapter_has_timestamps: bool,
    pipelines: std::sync::OnceLock<super::Pipelines>,
    shaders: super::shaders::ShaderSet,
}

fn summary(info: &wgpu::AdapterInfo) -> AdapterSummary {
    AdapterSummary {
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        driver: info.driver.clone(),
        driver_info: info.driver_info.clone(),
        device_type: format!("{:?}", info.device_type),
    }
}

impl GpuContext {
    /// Opens the adapter chosen by the environment (or wgpu's default).
    pub fn new() -> Result<GpuContext, NoAdapter> {
        pollster::block_on(Self::new_async(None))
    }

    /// As [`GpuContext::new`], but with the Rgba16Float fallback target even where
    /// FLOAT32_BLENDABLE exists (to test the fallback on any adapter).
    pub fn new_half_float() -> Result<GpuContext, NoAdapter> {
        pollster::block_on(Self::new_async(Some(TargetFormat::Rgba16Float)))
    }

    async fn new_async(force: Option<TargetFormat>) -> Result<GpuContext, NoAdapter> {
        // Vulkan, Metal, DX12 unless WGPU_BACKEND says otherwise: the GL backend's
        // probing is noisy on headless machines and it is not what CI validates.
        let instance = wgpu::Instance::new(
            wgpu::InstanceDescriptor {
                backends: wgpu::Backends::PRIMARY,
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            }
            .with_env(),
        );
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) => {
                let wanted = wanted.to_lowercase();
                let adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
                let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
                adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
                    .ok_or_else(|| NoAdapter {
                        detail: format!(
                            "WGPU_ADAPTER_NAME={wanted:?} matches none of the adapters {names:?}"
                        ),
                    })?
            }
            Err(_) => instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
                    compatible_surface: None,
                    ..Default::default()
                })
                .await
                .map_err(|e| NoAdapter {
                    detail: format!(
                        "{e} (WGPU_BACKEND={:?}; unset means vulkan, metal, dx12; WGPU_BACKEND=gl tries OpenGL)",
                        std::env::var("WGPU_BACKEND").ok()
                    ),
                })?,
        };
        let info = adapter.get_info();
        // Pass 2 pulls records and vertices from storage buffers in the vertex stage.
        let downlevel = adapter.get_downlevel_capabilities();
        if !downlevel
            .flags
            .contains(wgpu::DownlevelFlags::VERTEX_STORAGE | wgpu::DownlevelFlags::COMPUTE_SHADERS)
        {
            return Err(NoAdapter {
                detail: format!(
                    "adapter {} ({:?}) lacks compute shaders or storage buffers in vertex shaders",
                    info.name, info.backend
                ),
            });
        }
        let features = adapter.features();
        let target = if let Some(t) = force {
            t
        } else if features.contains(wgpu::Features::FLOAT32_BLENDABLE) {
            TargetFormat::Rgba32Float
        } else {
            TargetFormat::Rgba16Float
        };
        let timestamps = features.contains(wgpu::Features::TIMESTAMP_QUERY);
        let required_features = match target {
            TargetFormat::Rgba32Float => wgpu::Features::FLOAT32_BLENDABLE,
            TargetFormat::Rgba16Float => wgpu::Features::empty(),
        } | if timestamps {
            wgpu::Features::TIMESTAMP_QUERY
        } else {
            wgpu::Features::empty()
        };
        // Everything the adapter offers: the chunk sizes are derived from these.
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("ptkit"),
                required_features,
                required_limits: limits.clone(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| NoAdapter {
                detail: format!("adapter {} refused a device: {e}", info.name),
            })?;
        Ok(GpuContext {
            device,
            queue,
            adapter: summary(&info),
            limits,
            target_format: target,
            adapter_has_timestamps: timestamps,
            pipelines: std::sync::OnceLock::new(),
            shaders: super::shaders::ShaderSet::built_in(),
        })
    }

    /// As [`GpuContext::new`], with shaders read from `dir` where present
    /// (see [`super::shaders::ShaderSet::from_dir`]).
    pub fn with_shader_dir(dir: &std::path::Path) -> anyhow::Result<GpuContext> {
        GpuContext::with_options(Some(dir), false)
    }

    /// A context with shaders from `dir` where given and, if `half_float`, the
    /// Rgba16Float target (`ptkit bench --shaders --half-float`).
    pub fn with_options(
        dir: Option<&std::path::Path>,
        half_float: bool,
    ) -> anyhow::Result<GpuContext> {
        let shaders = dir.map(super::shaders::ShaderSet::from_dir).transpose()?;
        let mut ctx = if half_float {
            GpuContext::new_half_float()?
        } else {
            GpuContext::new()?
        };
        if let (Some(s), Some(dir)) = (shaders, dir) {
            ctx.shaders = s;
            ctx.build_pipelines_checked()
                .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
        }
        Ok(ctx)
    }

    /// Builds every pipeline now, inside a validation error scope. naga has already
    /// validated each file on its own; what only wgpu can see is a shader that does not
    /// match ptkit's bind group layouts, or a pass 2 without the `METHOD` and
    /// `PERSPECTIVE` override constants. Without the scope that is a panic in wgpu's
    /// default error handler at the first frame.
    fn build_pipelines_checked(&self) -> anyhow::Result<()> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        self.pipelines().renderer.build_all_pipelines(self);
        match pollster::block_on(scope.pop()) {
            None => Ok(()),
            // wgpu's message already lists the chain of causes.
            Some(e) => anyhow::bail!("the shaders do not fit ptkit's pipelines: {e}"),
        }
    }

    /// The WGSL the pipelines are built from.
    pub fn shaders(&self) -> &super::shaders::ShaderSet {
        &self.shaders
    }

    /// Pass 1 and pass 2 pipelines and the Ψ table, built on first use.
    pub fn pipelines(&self) -> &super::Pipelines {
        self.pipelines.get_or_init(|| super::Pipelines {
            pass1: super::pass1::Pass1::new(self),
            renderer: super::pass2::Renderer::new(self),
            sort: std::sync::OnceLock::new(),
        })
    }

    /// Largest storage binding in bytes, as a host integer.
    pub fn max_storage_binding(&self) -> u64 {
        self.limits.max_storage_buffer_binding_size
    }

    /// Blocks until the queue is idle.
    pub fn wait(&self) -> anyhow::Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow::anyhow!("device poll failed: {e}"))?;
        Ok(())
    }
}
