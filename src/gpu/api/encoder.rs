//! Commands recorded for one submission: copies, query resolves and passes, each
//! pass's steps joining its encoder when the pass is dropped (as wgpu's do).

use super::ops::{self, Command, Id, Step};
use super::*;

/// Commands recorded for one submission.
pub struct CommandEncoder {
    commands: Vec<Command>,
    /// The objects the commands name, alive until the submission.
    keep: Vec<Arc<Handle>>,
}

pub struct CommandBuffer {
    pub(super) commands: Vec<Command>,
    /// The objects the commands name, released (where nothing else holds them) only
    /// after the submission.
    pub(super) keep: Vec<Arc<Handle>>,
}

impl CommandEncoder {
    pub(super) fn new() -> CommandEncoder {
        CommandEncoder {
            commands: Vec::new(),
            keep: Vec::new(),
        }
    }

    pub fn begin_compute_pass(
        &mut self,
        timestamp_writes: Option<PassTimestampWrites<'_>>,
    ) -> ComputePass<'_> {
        if let Some(t) = &timestamp_writes {
            self.keep.push(t.query_set.h.clone());
        }
        ComputePass {
            timestamp_writes: timestamp_writes.map(|t| t.op()),
            s: Steps {
                enc: self,
                steps: Vec::new(),
            },
        }
    }

    pub fn begin_render_pass(&mut self, desc: &RenderPassDescriptor) -> RenderPass<'_> {
        self.keep.push(desc.view.h.clone());
        if let Some(t) = &desc.timestamp_writes {
            self.keep.push(t.query_set.h.clone());
        }
        RenderPass {
            view: desc.view.id(),
            clear_value: desc.clear.map(|c| [c.r, c.g, c.b, c.a]),
            timestamp_writes: desc.timestamp_writes.map(|t| t.op()),
            s: Steps {
                enc: self,
                steps: Vec::new(),
            },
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
            keep: self.keep,
        }
    }
}

/// A pass's steps while it is recorded, and the encoder they join.
struct Steps<'a> {
    enc: &'a mut CommandEncoder,
    steps: Vec<Step>,
}

impl Steps<'_> {
    /// Records `step`; `keep`: the object it names stays alive to the submission.
    fn push(&mut self, keep: Option<&Arc<Handle>>, step: Step) {
        if let Some(h) = keep {
            self.enc.keep.push(h.clone());
        }
        self.steps.push(step);
    }

    fn bind_group(&mut self, index: u32, group: &BindGroup) {
        let step = Step::SetBindGroup {
            index,
            bind_group: group.id(),
        };
        self.push(Some(&group.h), step);
    }
}

/// A compute pass; its steps join the encoder when it is dropped.
pub struct ComputePass<'a> {
    s: Steps<'a>,
    timestamp_writes: Option<ops::TimestampWrites>,
}

impl ComputePass<'_> {
    pub fn set_pipeline(&mut self, p: &ComputePipeline) {
        self.s
            .push(Some(&p.h), Step::SetPipeline { pipeline: p.id() });
    }

    pub fn set_bind_group(&mut self, index: u32, group: &BindGroup) {
        self.s.bind_group(index, group);
    }

    pub fn dispatch_workgroups(&mut self, x: u32, y: u32, z: u32) {
        self.s.push(None, Step::DispatchWorkgroups { x, y, z });
    }
}

impl Drop for ComputePass<'_> {
    fn drop(&mut self) {
        let c = Command::ComputePass {
            timestamp_writes: self.timestamp_writes.take(),
            steps: std::mem::take(&mut self.s.steps),
        };
        self.s.enc.commands.push(c);
    }
}

/// A render pass; its steps join the encoder when it is dropped.
pub struct RenderPass<'a> {
    s: Steps<'a>,
    view: Id,
    clear_value: Option<[f64; 4]>,
    timestamp_writes: Option<ops::TimestampWrites>,
}

impl RenderPass<'_> {
    pub fn set_pipeline(&mut self, p: &RenderPipeline) {
        self.s
            .push(Some(&p.h), Step::SetPipeline { pipeline: p.id() });
    }

    pub fn set_bind_group(&mut self, index: u32, group: &BindGroup) {
        self.s.bind_group(index, group);
    }

    /// The whole of `buffer` as 32-bit indices.
    pub fn set_index_buffer_u32(&mut self, buffer: &Buffer) {
        let step = Step::SetIndexBuffer {
            buffer: buffer.id(),
            format: "uint32".into(),
            offset: 0,
            size: None,
        };
        self.s.push(Some(&buffer.h), step);
    }

    pub fn draw(&mut self, vertices: std::ops::Range<u32>, instances: std::ops::Range<u32>) {
        let step = Step::Draw {
            vertex_count: vertices.len() as u32,
            instance_count: instances.len() as u32,
            first_vertex: vertices.start,
            first_instance: instances.start,
        };
        self.s.push(None, step);
    }

    pub fn draw_indexed_indirect(&mut self, args: &Buffer, offset: u64) {
        let step = Step::DrawIndexedIndirect {
            buffer: args.id(),
            offset,
        };
        self.s.push(Some(&args.h), step);
    }
}

impl Drop for RenderPass<'_> {
    fn drop(&mut self) {
        let c = Command::RenderPass {
            view: self.view,
            clear_value: self.clear_value,
            timestamp_writes: self.timestamp_writes.take(),
            steps: std::mem::take(&mut self.s.steps),
        };
        self.s.enc.commands.push(c);
    }
}
