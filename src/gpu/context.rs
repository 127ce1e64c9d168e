//! The headless wgpu device: one adapter, one device, one queue (a leaf: every pass
//! takes it; the pipelines built on it live in [`super::pipelines`]).
//!
//! The adapter honours `WGPU_BACKEND` (through `InstanceDescriptor::with_env`) and
//! `--adapter` or `WGPU_ADAPTER_NAME` ([`super::adapters`]: a case-insensitive
//! substring of the adapter name; wgpu's own helper panics when nothing matches, so the
//! match is done here and a miss is a [`NoAdapter`] error listing the adapters found).

use super::adapters::{summary, AdapterSummary};
use super::api::dawn::{DawnAdapter, DawnExecutor};
use super::error::NoAdapter;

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

pub struct GpuDevice {
    /// Creates objects; every call is an op of [`super::api::ops`].
    pub device: super::api::Device,
    pub queue: super::api::Queue,
    pub adapter: AdapterSummary,
    pub limits: wgpu::Limits,
    pub target_format: TargetFormat,
    /// The device has `Features::TIMESTAMP_QUERY` (requested whenever the adapter
    /// offers it): pass 2 is then also timed on the GPU's clock.
    pub adapter_has_timestamps: bool,
    pub(crate) shaders: super::shaders::ShaderSet,
}

impl GpuDevice {
    /// Opens the adapter chosen by `--adapter` or the environment (or wgpu's default);
    /// `force` picks the target format whatever the adapter offers.
    pub async fn open(force: Option<TargetFormat>) -> Result<GpuDevice, NoAdapter> {
        let wanted = super::adapters::wanted();
        if let Some(w) = wanted
            .as_deref()
            .filter(|w| w.to_lowercase().starts_with("dawn:"))
        {
            return match DawnAdapter::named(w) {
                Some(d) => GpuDevice::open_dawn(d, force),
                None => Err(NoAdapter {
                    detail: format!(
                        "adapter {w:?} is no Dawn adapter ptkit knows: {:?}",
                        DawnAdapter::ALL.map(DawnAdapter::name)
                    ),
                }),
            };
        }
        let instance = super::adapters::instance();
        let adapter = match super::adapters::wanted() {
            Some(wanted) => {
                let wanted = wanted.to_lowercase();
                let adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
                let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
                adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
                    .ok_or_else(|| NoAdapter {
                        detail: format!(
                            "adapter {wanted:?} matches none of the adapters found: {names:?} (`ptkit adapters` lists them)"
                        ),
                    })?
            }
            None => instance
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
        let period = queue.get_timestamp_period();
        let exec = super::api::wgpu_exec::WgpuExecutor::new(device, queue);
        let (device, queue) =
            super::api::device_and_queue(&super::api::Runtime::new(Box::new(exec), period));
        Ok(GpuDevice {
            device,
            queue,
            adapter: summary(&info),
            limits,
            target_format: target,
            adapter_has_timestamps: timestamps,
            shaders: super::shaders::ShaderSet::built_in(),
        })
    }

    /// Dawn's `adapter` in a node child process ([`DawnExecutor`]).
    pub fn open_dawn(
        adapter: DawnAdapter,
        force: Option<TargetFormat>,
    ) -> Result<GpuDevice, NoAdapter> {
        let (exec, hello) = DawnExecutor::spawn(adapter).map_err(|detail| NoAdapter { detail })?;
        let has = |f: &str| hello.features.iter().any(|g| g == f);
        let target_format = force.unwrap_or(if has("float32-blendable") {
            TargetFormat::Rgba32Float
        } else {
            TargetFormat::Rgba16Float
        });
        // WebGPU's timestamps are in nanoseconds already.
        let rt = super::api::Runtime::new(Box::new(exec), 1.0);
        let (device, queue) = super::api::device_and_queue(&rt);
        Ok(GpuDevice {
            device,
            queue,
            adapter: AdapterSummary {
                name: format!("{} ({})", adapter.name(), hello.description),
                backend: format!("Dawn {}", hello.backend),
                driver: hello.description.clone(),
                driver_info: format!("{} {}", hello.vendor, hello.architecture),
                device_type: "Cpu".into(),
            },
            limits: hello.wgpu_limits(),
            target_format,
            adapter_has_timestamps: has("timestamp-query"),
            shaders: super::shaders::ShaderSet::built_in(),
        })
    }

    /// The WGSL the pipelines are built from.
    pub fn shaders(&self) -> &super::shaders::ShaderSet {
        &self.shaders
    }

    /// Largest storage binding in bytes, as a host integer.
    pub fn max_storage_binding(&self) -> u64 {
        self.limits.max_storage_buffer_binding_size
    }

    /// Blocks until the queue is idle.
    pub fn wait(&self) -> super::error::Result<()> {
        self.queue.wait().map_err(|e| self.exec_error(e))
    }

    /// An executor's failure as a [`super::GpuError`] naming this adapter.
    pub fn exec_error(&self, e: super::api::ExecError) -> super::GpuError {
        super::GpuError::from_exec(&self.adapter.name, e)
    }
}
