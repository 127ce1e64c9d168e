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
mod device;
mod encoder;
pub mod ops;
pub mod wgpu_exec;

pub use device::{device_and_queue, Device, Queue};
pub use encoder::{CommandBuffer, CommandEncoder, ComputePass, RenderPass};

use ops::{Id, Op, Reply};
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
    Raised(Vec<String>),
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
        if !op.replies() {
            if let Err(e) = result {
                failure.get_or_insert(e);
            }
            return Ok(Reply::Done);
        }
        match failure.take() {
            Some(e) => Err(e),
            None => result,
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

impl Handle {
    fn new(rt: &Arc<Runtime>, id: Id, keep: Vec<Arc<Handle>>) -> Arc<Handle> {
        Arc::new(Handle {
            id,
            rt: rt.clone(),
            _keep: keep,
        })
    }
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
                    h: Handle::new(rt, id, keep),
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

/// A render pass onto one view.
pub struct RenderPassDescriptor<'a> {
    pub view: &'a TextureView,
    /// Cleared to this first; `None` draws over what the view holds.
    pub clear: Option<wgpu::Color>,
    pub timestamp_writes: Option<PassTimestampWrites<'a>>,
}
