//! ptkit's GPU calls. Every pass talks to this layer, which is shaped like the part of
//! wgpu's API ptkit uses (the same method names and, where a descriptor names no GPU
//! object, wgpu's own descriptor types); each call becomes one [`ops::Op`], the GPU
//! work as data, and goes to an [`Executor`]: wgpu in this process
//! ([`wgpu_exec`]), or Dawn in a node child process ([`dawn`]). So the passes, their
//! buffers, bind groups, dispatches, draws and read-backs are written once, and a
//! [`Recording`] of the ops is a case's whole GPU work (`ptkit capture`).
//!
//! Objects are handles on an id. A handle keeps alive every object its op names (a
//! bind group its buffers and views, a view its texture), and its last drop releases
//! the id, so an executor may free an object at its release.

pub mod convert;
pub mod dawn;
pub mod ops;
pub mod wgpu_exec;

use ops::{Command, Id, Op, Reply, Step};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

/// Runs ops. Ops without a reply return [`Reply::Done`] and may report their errors
/// at the next op that replies.
pub trait Executor: Send {
    fn execute(&mut self, op: &Op, data: &[u8]) -> Result<Reply, ExecError>;
}

/// Why an op that replies failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ExecError {
    /// The device raised these errors (validation, shader compilation, out of memory)
    /// since the previous reply, outside any error scope.
    Device(Vec<String>),
    /// The executor itself failed: its process died, hung or broke the protocol.
    Runtime(String),
}

/// Ops and the bytes they carry, in the order they ran.
#[derive(Default, Debug)]
pub struct Recording {
    pub ops: Vec<(Op, Vec<u8>)>,
}

/// The executor every handle of one device sends its ops to.
pub struct Runtime {
    exec: Mutex<Box<dyn Executor>>,
    next_id: AtomicU32,
    /// The first failure of an op that had no reply, reported by the next that has.
    failure: Mutex<Option<ExecError>>,
    recording: Mutex<Option<Recording>>,
    /// Nanoseconds per timestamp tick.
    timestamp_period: f32,
}

impl Runtime {
    pub fn new(exec: Box<dyn Executor>, timestamp_period: f32) -> Arc<Runtime> {
        Arc::new(Runtime {
            exec: Mutex::new(exec),
            next_id: AtomicU32::new(1),
            failure: Mutex::new(None),
            recording: Mutex::new(None),
            timestamp_period,
        })
    }

    fn id(&self) -> Id {
        self.next_id.fetch_add(1, Ordering::Relaxed)
    }

    /// Runs `op`; an error of an earlier op without a reply comes back here.
    pub fn run(&self, op: Op, data: &[u8]) -> Result<Reply, ExecError> {
        if let Some(rec) = self.recording.lock().expect("recording").as_mut() {
            rec.ops.push((op.clone(), data.to_vec()));
        }
        let result = self.exec.lock().expect("executor").execute(&op, data);
        let mut failure = self.failure.lock().expect("failure");
        match result {
            Err(e) if !op.replies() => {
                failure.get_or_insert(e);
                Ok(Reply::Done)
            }
            r if op.replies() => match failure.take() {
                Some(e) => Err(e),
                None => r,
            },
            r => r,
        }
    }

    fn fire(&self, op: Op, data: &[u8]) {
        let _ = self.run(op, data);
    }

    /// Starts recording every op (`ptkit capture`).
    pub fn start_recording(&self) {
        *self.recording.lock().expect("recording") = Some(Recording::default());
    }

    /// Stops recording and returns what was recorded.
    pub fn take_recording(&self) -> Option<Recording> {
        self.recording.lock().expect("recording").take()
    }
}

/// One object's id; its drop releases it. It holds the handles of the objects its
/// op names, so that none of them is released while it may still be used.
struct Handle {
    id: Id,
    rt: Arc<Runtime>,
    _keep: Vec<Arc<Handle>>,
}

impl Drop for Handle {
    fn drop(&mut self) {
        self.rt.fire(Op::Release { id: self.id }, &[]);
    }
}

impl std::fmt::Debug for Handle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{}", self.id)
    }
}

macro_rules! handle_types {
    ($($(#[$doc:meta])* $name:ident),* $(,)?) => {$(
        $(#[$doc])*
        #[derive(Clone, Debug)]
        pub struct $name {
            h: Arc<Handle>,
        }

        impl $name {
            fn new(rt: &Arc<Runtime>, id: Id, keep: Vec<Arc<Handle>>) -> Self {
                $name {
                    h: Arc::new(Handle { id, rt: rt.clone(), _keep: keep }),
                }
            }

            pub fn id(&self) -> Id {
                self.h.id
            }
        }
    )*};
}

handle_types!(
    TextureView,
    ShaderModule,
    BindGroupLayout,
    PipelineLayout,
    ComputePipeline,
    RenderPipeline,
    BindGroup,
    QuerySet,
);

#[derive(Clone, Debug)]
pub struct Buffer {
    h: Arc<Handle>,
    size: u64,
}

impl Buffer {
    pub fn size(&self) -> u64 {
        self.size
    }

    pub fn id(&self) -> Id {
        self.h.id
    }

    /// The whole buffer as a binding.
    pub fn as_entire_binding(&self) -> BindingResource<'_> {
        BindingResource::Buffer(BufferBinding {
            buffer: self,
            offset: 0,
            size: None,
        })
    }
}

#[derive(Clone, Debug)]
pub struct Texture {
    h: Arc<Handle>,
    size: wgpu::Extent3d,
}

impl Texture {
    pub fn id(&self) -> Id {
        self.h.id
    }

    pub fn size(&self) -> wgpu::Extent3d {
        self.size
    }

    /// The default view (every ptkit view is).
    pub fn create_view(&self, _desc: &wgpu::TextureViewDescriptor) -> TextureView {
        let rt = &self.h.rt;
        let id = rt.id();
        rt.fire(
            Op::CreateView {
                id,
                texture: self.h.id,
            },
            &[],
        );
        TextureView::new(rt, id, vec![self.h.clone()])
    }
}

/// A buffer range bound to a binding.
#[derive(Clone, Copy, Debug)]
pub struct BufferBinding<'a> {
    pub buffer: &'a Buffer,
    pub offset: u64,
    pub size: Option<std::num::NonZeroU64>,
}

#[derive(Clone, Copy, Debug)]
pub enum BindingResource<'a> {
    Buffer(BufferBinding<'a>),
    TextureView(&'a TextureView),
}

#[derive(Clone, Copy, Debug)]
pub struct BindGroupEntry<'a> {
    pub binding: u32,
    pub resource: BindingResource<'a>,
}

pub struct BindGroupDescriptor<'a> {
    pub label: Option<&'a str>,
    pub layout: &'a BindGroupLayout,
    pub entries: &'a [BindGroupEntry<'a>],
}

pub struct PipelineLayoutDescriptor<'a> {
    pub label: Option<&'a str>,
    pub bind_group_layouts: &'a [&'a BindGroupLayout],
}

pub struct ComputePipelineDescriptor<'a> {
    pub label: Option<&'a str>,
    pub layout: &'a PipelineLayout,
    pub module: &'a ShaderModule,
    pub entry_point: &'a str,
    /// Override constants.
    pub constants: &'a [(&'a str, f64)],
}

/// A render pipeline with no vertex buffers, no depth and one colour target: the
/// only kind ptkit draws with.
pub struct RenderPipelineDescriptor<'a> {
    pub label: Option<&'a str>,
    pub layout: &'a PipelineLayout,
    pub module: &'a ShaderModule,
    pub vertex_entry: &'a str,
    pub fragment_entry: &'a str,
    /// Override constants of both stages.
    pub constants: &'a [(&'a str, f64)],
    pub primitive: wgpu::PrimitiveState,
    pub target: wgpu::ColorTargetState,
}

/// Timestamps a pass writes at its beginning and end.
#[derive(Clone, Copy)]
pub struct PassTimestampWrites<'a> {
    pub query_set: &'a QuerySet,
    pub beginning_of_pass_write_index: Option<u32>,
    pub end_of_pass_write_index: Option<u32>,
}

impl PassTimestampWrites<'_> {
    fn op(&self) -> ops::TimestampWrites {
        ops::TimestampWrites {
            query_set: self.query_set.id(),
            beginning_of_pass_write_index: self.beginning_of_pass_write_index,
            end_of_pass_write_index: self.end_of_pass_write_index,
        }
    }
}

/// A render pass onto one view, cleared first.
pub struct RenderPassDescriptor<'a> {
    pub view: &'a TextureView,
    pub clear: wgpu::Color,
    pub timestamp_writes: Option<PassTimestampWrites<'a>>,
}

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
            h: Arc::new(Handle {
                id,
                rt: self.rt.clone(),
                _keep: Vec::new(),
            }),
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
            h: Arc::new(Handle {
                id,
                rt: self.rt.clone(),
                _keep: Vec::new(),
            }),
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
        CommandEncoder {
            commands: Vec::new(),
            keep: Vec::new(),
        }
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
            keep.push(b._keep);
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

/// Commands recorded for one submission.
pub struct CommandEncoder {
    commands: Vec<Command>,
    /// The objects the commands name, alive until the submission.
    keep: Vec<Arc<Handle>>,
}

pub struct CommandBuffer {
    commands: Vec<Command>,
    _keep: Vec<Arc<Handle>>,
}

impl CommandEncoder {
    pub fn begin_compute_pass(
        &mut self,
        timestamp_writes: Option<PassTimestampWrites<'_>>,
    ) -> ComputePass<'_> {
        if let Some(t) = &timestamp_writes {
            self.keep.push(t.query_set.h.clone());
        }
        ComputePass {
            timestamp_writes: timestamp_writes.map(|t| t.op()),
            steps: Vec::new(),
            enc: self,
        }
    }

    pub fn begin_render_pass(&mut self, desc: &RenderPassDescriptor) -> RenderPass<'_> {
        self.keep.push(desc.view.h.clone());
        if let Some(t) = &desc.timestamp_writes {
            self.keep.push(t.query_set.h.clone());
        }
        let c = desc.clear;
        RenderPass {
            view: desc.view.id(),
            clear_value: [c.r, c.g, c.b, c.a],
            timestamp_writes: desc.timestamp_writes.map(|t| t.op()),
            steps: Vec::new(),
            enc: self,
        }
    }

    pub fn copy_buffer_to_buffer(
        &mut self,
        source: &Buffer,
        source_offset: u64,
        destination: &Buffer,
        destination_offset: u64,
        size: u64,
    ) {
        self.keep.extend([source.h.clone(), destination.h.clone()]);
        self.commands.push(Command::CopyBufferToBuffer {
            source: source.id(),
            source_offset,
            destination: destination.id(),
            destination_offset,
            size,
        });
    }

    /// The texture's first mip level from its origin into `buffer`.
    pub fn copy_texture_to_buffer(
        &mut self,
        texture: &Texture,
        buffer: &Buffer,
        layout: wgpu::TexelCopyBufferLayout,
        size: wgpu::Extent3d,
    ) {
        self.keep.extend([texture.h.clone(), buffer.h.clone()]);
        self.commands.push(Command::CopyTextureToBuffer {
            texture: texture.id(),
            buffer: buffer.id(),
            offset: layout.offset,
            bytes_per_row: layout.bytes_per_row.unwrap_or(0),
            rows_per_image: layout.rows_per_image.unwrap_or(size.height),
            size: [size.width, size.height, size.depth_or_array_layers],
        });
    }

    pub fn resolve_query_set(
        &mut self,
        set: &QuerySet,
        queries: std::ops::Range<u32>,
        destination: &Buffer,
        destination_offset: u64,
    ) {
        self.keep.extend([set.h.clone(), destination.h.clone()]);
        self.commands.push(Command::ResolveQuerySet {
            query_set: set.id(),
            first_query: queries.start,
            query_count: queries.len() as u32,
            destination: destination.id(),
            destination_offset,
        });
    }

    pub fn finish(self) -> CommandBuffer {
        CommandBuffer {
            commands: self.commands,
            _keep: self.keep,
        }
    }
}

/// A compute pass; its steps join the encoder when it is dropped.
pub struct ComputePass<'a> {
    enc: &'a mut CommandEncoder,
    timestamp_writes: Option<ops::TimestampWrites>,
    steps: Vec<Step>,
}

impl ComputePass<'_> {
    pub fn set_pipeline(&mut self, p: &ComputePipeline) {
        self.enc.keep.push(p.h.clone());
        self.steps.push(Step::SetPipeline { pipeline: p.id() });
    }

    pub fn set_bind_group(&mut self, index: u32, group: &BindGroup) {
        self.enc.keep.push(group.h.clone());
        self.steps.push(Step::SetBindGroup {
            index,
            bind_group: group.id(),
        });
    }

    pub fn dispatch_workgroups(&mut self, x: u32, y: u32, z: u32) {
        self.steps.push(Step::DispatchWorkgroups { x, y, z });
    }
}

impl Drop for ComputePass<'_> {
    fn drop(&mut self) {
        self.enc.commands.push(Command::ComputePass {
            timestamp_writes: self.timestamp_writes.take(),
            steps: std::mem::take(&mut self.steps),
        });
    }
}

/// A render pass; its steps join the encoder when it is dropped.
pub struct RenderPass<'a> {
    enc: &'a mut CommandEncoder,
    view: Id,
    clear_value: [f64; 4],
    timestamp_writes: Option<ops::TimestampWrites>,
    steps: Vec<Step>,
}

impl RenderPass<'_> {
    pub fn set_pipeline(&mut self, p: &RenderPipeline) {
        self.enc.keep.push(p.h.clone());
        self.steps.push(Step::SetPipeline { pipeline: p.id() });
    }

    pub fn set_bind_group(&mut self, index: u32, group: &BindGroup) {
        self.enc.keep.push(group.h.clone());
        self.steps.push(Step::SetBindGroup {
            index,
            bind_group: group.id(),
        });
    }

    /// The whole of `buffer` as 32-bit indices.
    pub fn set_index_buffer_u32(&mut self, buffer: &Buffer) {
        self.enc.keep.push(buffer.h.clone());
        self.steps.push(Step::SetIndexBuffer {
            buffer: buffer.id(),
            format: "uint32".into(),
            offset: 0,
            size: None,
        });
    }

    pub fn draw(&mut self, vertices: std::ops::Range<u32>, instances: std::ops::Range<u32>) {
        self.steps.push(Step::Draw {
            vertex_count: vertices.len() as u32,
            instance_count: instances.len() as u32,
            first_vertex: vertices.start,
            first_instance: instances.start,
        });
    }

    pub fn draw_indexed_indirect(&mut self, args: &Buffer, offset: u64) {
        self.enc.keep.push(args.h.clone());
        self.steps.push(Step::DrawIndexedIndirect {
            buffer: args.id(),
            offset,
        });
    }
}

impl Drop for RenderPass<'_> {
    fn drop(&mut self) {
        self.enc.commands.push(Command::RenderPass {
            view: self.view,
            clear_value: self.clear_value,
            timestamp_writes: self.timestamp_writes.take(),
            steps: std::mem::take(&mut self.steps),
        });
    }
}
