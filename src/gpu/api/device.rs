//! The device and the queue of a [`Runtime`]: every call that creates an object,
//! writes, submits or reads back becomes one op.

use super::ops::{self, Op, Reply};
use super::*;

/// The device side of a runtime: creates objects.
#[derive(Clone)]
pub struct Device {
    rt: Arc<Runtime>,
}

/// The queue side of a runtime: writes, submissions, read-backs.
#[derive(Clone)]
pub struct Queue {
    rt: Arc<Runtime>,
}

/// The device and queue of `rt`.
pub fn device_and_queue(rt: &Arc<Runtime>) -> (Device, Queue) {
    (Device { rt: rt.clone() }, Queue { rt: rt.clone() })
}

fn label(l: Option<&str>) -> String {
    l.unwrap_or_default().to_string()
}

impl Device {
    pub fn runtime(&self) -> &Arc<Runtime> {
        &self.rt
    }

    pub fn create_buffer(&self, desc: &wgpu::BufferDescriptor) -> Buffer {
        self.buffer(desc.label, desc.size, desc.usage, &[])
    }

    /// A buffer holding `contents`, its size rounded up to 4 bytes, as wgpu's
    /// `create_buffer_init` makes it.
    pub fn create_buffer_init(&self, desc: &wgpu::util::BufferInitDescriptor) -> Buffer {
        let size = (desc.contents.len() as u64).div_ceil(4) * 4;
        self.buffer(desc.label, size, desc.usage, desc.contents)
    }

    fn buffer(
        &self,
        l: Option<&str>,
        size: u64,
        usage: wgpu::BufferUsages,
        contents: &[u8],
    ) -> Buffer {
        let id = self.rt.id();
        self.rt.fire(
            Op::CreateBuffer {
                id,
                label: label(l),
                size,
                usage: usage.bits(),
            },
            contents,
        );
        Buffer {
            h: Handle::new(&self.rt, id, Vec::new()),
            size,
        }
    }

    pub fn create_texture(&self, desc: &wgpu::TextureDescriptor) -> Texture {
        let id = self.rt.id();
        let s = desc.size;
        self.rt.fire(
            Op::CreateTexture {
                id,
                label: label(desc.label),
                size: [s.width, s.height, s.depth_or_array_layers],
                dimension: convert::texture_dimension(desc.dimension),
                format: convert::texture_format(desc.format),
                usage: desc.usage.bits(),
            },
            &[],
        );
        Texture {
            h: Handle::new(&self.rt, id, Vec::new()),
            size: s,
        }
    }

    pub fn create_shader_module(&self, desc: wgpu::ShaderModuleDescriptor) -> ShaderModule {
        let code = match desc.source {
            wgpu::ShaderSource::Wgsl(code) => code.into_owned(),
            _ => unreachable!("ptkit's shaders are WGSL"),
        };
        let id = self.rt.id();
        self.rt.fire(
            Op::CreateShaderModule {
                id,
                label: label(desc.label),
                code,
            },
            &[],
        );
        ShaderModule::new(&self.rt, id, Vec::new())
    }

    pub fn create_bind_group_layout(
        &self,
        desc: &wgpu::BindGroupLayoutDescriptor,
    ) -> BindGroupLayout {
        let id = self.rt.id();
        self.rt.fire(
            Op::CreateBindGroupLayout {
                id,
                label: label(desc.label),
                entries: desc.entries.iter().map(convert::layout_entry).collect(),
            },
            &[],
        );
        BindGroupLayout::new(&self.rt, id, Vec::new())
    }

    pub fn create_pipeline_layout(&self, desc: &PipelineLayoutDescriptor) -> PipelineLayout {
        let id = self.rt.id();
        self.rt.fire(
            Op::CreatePipelineLayout {
                id,
                label: label(desc.label),
                bind_group_layouts: desc.bind_group_layouts.iter().map(|l| l.id()).collect(),
            },
            &[],
        );
        let keep = desc
            .bind_group_layouts
            .iter()
            .map(|l| l.h.clone())
            .collect();
        PipelineLayout::new(&self.rt, id, keep)
    }

    pub fn create_compute_pipeline(&self, desc: &ComputePipelineDescriptor) -> ComputePipeline {
        let id = self.rt.id();
        self.rt.fire(
            Op::CreateComputePipeline {
                id,
                label: label(desc.label),
                layout: desc.layout.id(),
                module: desc.module.id(),
                entry_point: desc.entry_point.into(),
                constants: constants(desc.constants),
            },
            &[],
        );
        let keep = vec![desc.layout.h.clone(), desc.module.h.clone()];
        ComputePipeline::new(&self.rt, id, keep)
    }

    pub fn create_render_pipeline(&self, desc: &RenderPipelineDescriptor) -> RenderPipeline {
        let id = self.rt.id();
        self.rt.fire(
            Op::CreateRenderPipeline {
                id,
                label: label(desc.label),
                layout: desc.layout.id(),
                module: desc.module.id(),
                vertex_entry: desc.vertex_entry.into(),
                fragment_entry: desc.fragment_entry.into(),
                constants: constants(desc.constants),
                primitive: convert::primitive(&desc.primitive),
                target: Box::new(convert::color_target(&desc.target)),
            },
            &[],
        );
        let keep = vec![desc.layout.h.clone(), desc.module.h.clone()];
        RenderPipeline::new(&self.rt, id, keep)
    }

    pub fn create_bind_group(&self, desc: &BindGroupDescriptor) -> BindGroup {
        let id = self.rt.id();
        let mut keep = vec![desc.layout.h.clone()];
        let entries = desc
            .entries
            .iter()
            .map(|e| match e.resource {
                BindingResource::Buffer(b) => {
                    keep.push(b.buffer.h.clone());
                    ops::GroupEntry {
                        binding: e.binding,
                        buffer: Some(b.buffer.id()),
                        offset: b.offset,
                        size: b.size.map(|s| s.get()),
                        view: None,
                    }
                }
                BindingResource::TextureView(v) => {
                    keep.push(v.h.clone());
                    ops::GroupEntry {
                        binding: e.binding,
                        buffer: None,
                        offset: 0,
                        size: None,
                        view: Some(v.id()),
                    }
                }
            })
            .collect();
        self.rt.fire(
            Op::CreateBindGroup {
                id,
                label: label(desc.label),
                layout: desc.layout.id(),
                entries,
            },
            &[],
        );
        BindGroup::new(&self.rt, id, keep)
    }

    /// A timestamp query set (the only kind ptkit uses).
    pub fn create_query_set(&self, desc: &wgpu::QuerySetDescriptor) -> QuerySet {
        let id = self.rt.id();
        self.rt.fire(
            Op::CreateQuerySet {
                id,
                label: label(desc.label),
                count: desc.count,
            },
            &[],
        );
        QuerySet::new(&self.rt, id, Vec::new())
    }

    pub fn create_command_encoder(&self, _desc: &wgpu::CommandEncoderDescriptor) -> CommandEncoder {
        CommandEncoder::new()
    }

    /// Catches the validation errors of the ops up to [`Device::pop_error_scope`].
    pub fn push_error_scope(&self) {
        self.rt.fire(Op::PushErrorScope, &[]);
    }

    /// The first validation error since [`Device::push_error_scope`], if any.
    pub fn pop_error_scope(&self) -> Result<Option<String>, ExecError> {
        match self.rt.run(Op::PopErrorScope, &[])? {
            Reply::Scope(e) => Ok(e),
            other => Err(ExecError::Runtime(format!(
                "popErrorScope got the reply {other:?}"
            ))),
        }
    }
}

fn constants(c: &[(&str, f64)]) -> Vec<(String, f64)> {
    c.iter().map(|&(k, v)| (k.to_string(), v)).collect()
}

impl Queue {
    pub fn write_buffer(&self, buffer: &Buffer, offset: u64, data: &[u8]) {
        self.rt.fire(
            Op::WriteBuffer {
                buffer: buffer.id(),
                offset,
            },
            data,
        );
    }

    /// Writes `data` into `texture` from its origin.
    pub fn write_texture(
        &self,
        texture: &Texture,
        data: &[u8],
        layout: wgpu::TexelCopyBufferLayout,
        size: wgpu::Extent3d,
    ) {
        self.rt.fire(
            Op::WriteTexture {
                texture: texture.id(),
                bytes_per_row: layout.bytes_per_row.unwrap_or(0),
                rows_per_image: layout.rows_per_image.unwrap_or(size.height),
                size: [size.width, size.height, size.depth_or_array_layers],
            },
            data,
        );
    }

    /// Submits the buffers' commands; the objects they name are released (where
    /// nothing else holds them) only after the submission.
    pub fn submit(&self, buffers: impl IntoIterator<Item = CommandBuffer>) {
        let mut commands = Vec::new();
        let mut keep = Vec::new();
        for b in buffers {
            commands.extend(b.commands);
            keep.push(b.keep);
        }
        if !commands.is_empty() {
            self.rt.fire(Op::Submit { commands }, &[]);
        }
        drop(keep);
    }

    pub fn get_timestamp_period(&self) -> f32 {
        self.rt.timestamp_period
    }

    /// The first `size` bytes of a MAP_READ buffer, once the work submitted before is
    /// done.
    pub fn map_read(&self, buffer: &Buffer, size: u64) -> Result<Vec<u8>, ExecError> {
        match self.rt.run(
            Op::MapRead {
                buffer: buffer.id(),
                size,
            },
            &[],
        )? {
            Reply::Bytes(b) if b.len() as u64 == size => Ok(b),
            other => Err(ExecError::Runtime(format!(
                "mapRead of {size} bytes got the reply {:?}",
                match other {
                    Reply::Bytes(b) => format!("{} bytes", b.len()),
                    r => format!("{r:?}"),
                }
            ))),
        }
    }

    /// Blocks until the queue is idle.
    pub fn wait(&self) -> Result<(), ExecError> {
        self.rt.run(Op::Wait, &[]).map(|_| ())
    }
}
