//! The GPU work as data: every call ptkit makes on a GPU, in WebGPU's own vocabulary
//! (the W3C WebGPU API's descriptor field names, enum strings and usage bits), so
//! that one description runs on wgpu ([`super::wgpu_exec`]) and on Dawn through a
//! generic JavaScript executor (`dawn/executor.mjs`, [`super::dawn`]), and so that a
//! captured case (`ptkit capture`) is a list of these and nothing else.
//!
//! The stream is JSON lines. An op that carries bytes (a buffer's initial contents,
//! a buffer or texture write) says how many in `bytes`, and they follow its line raw.
//! Objects are named by ids the runtime hands out; `release` ends one.
//!
//! Usage and visibility bits are WebGPU's: `GPUBufferUsage` (MAP_READ 1, MAP_WRITE 2,
//! COPY_SRC 4, COPY_DST 8, INDEX 16, VERTEX 32, UNIFORM 64, STORAGE 128, INDIRECT 256,
//! QUERY_RESOLVE 512), `GPUTextureUsage` (COPY_SRC 1, COPY_DST 2, TEXTURE_BINDING 4,
//! STORAGE_BINDING 8, RENDER_ATTACHMENT 16), `GPUShaderStage` (VERTEX 1, FRAGMENT 2,
//! COMPUTE 4). wgpu's bitflags have the same values.

use serde::{Deserialize, Serialize};

/// An object's name in the stream.
pub type Id = u32;

/// One call on the device or the queue.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "op", rename_all = "camelCase", rename_all_fields = "camelCase")]
pub enum Op {
    /// `device.createBuffer`; with bytes, created mapped, filled, unmapped.
    CreateBuffer {
        id: Id,
        label: String,
        size: u64,
        usage: u32,
    },
    /// `device.createTexture` (one mip level, one sample).
    CreateTexture {
        id: Id,
        label: String,
        size: [u32; 3],
        /// "1d", "2d" or "3d".
        dimension: String,
        format: String,
        usage: u32,
    },
    /// `texture.createView()` with the defaults.
    CreateView {
        id: Id,
        texture: Id,
    },
    CreateShaderModule {
        id: Id,
        label: String,
        code: String,
    },
    CreateBindGroupLayout {
        id: Id,
        label: String,
        entries: Vec<LayoutEntry>,
    },
    CreatePipelineLayout {
        id: Id,
        label: String,
        bind_group_layouts: Vec<Id>,
    },
    CreateComputePipeline {
        id: Id,
        label: String,
        layout: Id,
        module: Id,
        entry_point: String,
        constants: Vec<(String, f64)>,
    },
    /// A render pipeline with no vertex buffers, no depth, one colour target.
    CreateRenderPipeline {
        id: Id,
        label: String,
        layout: Id,
        module: Id,
        vertex_entry: String,
        fragment_entry: String,
        constants: Vec<(String, f64)>,
        primitive: Primitive,
        target: Box<ColorTarget>,
    },
    CreateBindGroup {
        id: Id,
        label: String,
        layout: Id,
        entries: Vec<GroupEntry>,
    },
    /// A timestamp query set.
    CreateQuerySet {
        id: Id,
        label: String,
        count: u32,
    },
    /// `queue.writeBuffer` of the op's bytes.
    WriteBuffer {
        buffer: Id,
        offset: u64,
    },
    /// `queue.writeTexture` of the op's bytes at the origin.
    WriteTexture {
        texture: Id,
        bytes_per_row: u32,
        rows_per_image: u32,
        size: [u32; 3],
    },
    /// `queue.submit` of one command buffer.
    Submit {
        commands: Vec<Command>,
    },
    /// Replies with the first `size` bytes of a MAP_READ buffer, once the queue's work
    /// before it is done.
    MapRead {
        buffer: Id,
        size: u64,
    },
    /// `device.pushErrorScope("validation")`.
    PushErrorScope,
    /// Replies with the scope's first error, if any.
    PopErrorScope,
    /// Replies once the queue is idle.
    Wait,
    /// The object is no longer used.
    Release {
        id: Id,
    },
}

impl Op {
    /// The op's name in the stream (its `"op"` tag).
    pub fn name(&self) -> &'static str {
        match self {
            Op::CreateBuffer { .. } => "createBuffer",
            Op::CreateTexture { .. } => "createTexture",
            Op::CreateView { .. } => "createView",
            Op::CreateShaderModule { .. } => "createShaderModule",
            Op::CreateBindGroupLayout { .. } => "createBindGroupLayout",
            Op::CreatePipelineLayout { .. } => "createPipelineLayout",
            Op::CreateComputePipeline { .. } => "createComputePipeline",
            Op::CreateRenderPipeline { .. } => "createRenderPipeline",
            Op::CreateBindGroup { .. } => "createBindGroup",
            Op::CreateQuerySet { .. } => "createQuerySet",
            Op::WriteBuffer { .. } => "writeBuffer",
            Op::WriteTexture { .. } => "writeTexture",
            Op::Submit { .. } => "submit",
            Op::MapRead { .. } => "mapRead",
            Op::PushErrorScope => "pushErrorScope",
            Op::PopErrorScope => "popErrorScope",
            Op::Wait => "wait",
            Op::Release { .. } => "release",
        }
    }

    /// Ops whose executor sends a reply.
    pub fn replies(&self) -> bool {
        matches!(self, Op::MapRead { .. } | Op::PopErrorScope | Op::Wait)
    }
}

/// A `GPUBindGroupLayoutEntry`: exactly one of `buffer`, `texture`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct LayoutEntry {
    pub binding: u32,
    pub visibility: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub buffer: Option<BufferLayout>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub texture: Option<TextureLayout>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BufferLayout {
    /// "storage", "read-only-storage" or "uniform".
    #[serde(rename = "type")]
    pub ty: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TextureLayout {
    /// "unfilterable-float", "float", "uint", "sint".
    pub sample_type: String,
    /// "1d", "2d", "3d".
    pub view_dimension: String,
}

/// A `GPUBindGroupEntry`: a buffer range or a texture view.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct GroupEntry {
    pub binding: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub buffer: Option<Id>,
    #[serde(default)]
    pub offset: u64,
    /// Bytes bound; `None`: to the end of the buffer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<Id>,
}

/// A `GPUPrimitiveState`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Primitive {
    /// "triangle-list", "triangle-strip", "line-list", "point-list".
    pub topology: String,
    /// "ccw" or "cw".
    pub front_face: String,
    /// "none", "front" or "back".
    pub cull_mode: String,
}

/// A `GPUColorTargetState`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ColorTarget {
    pub format: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blend: Option<Blend>,
    pub write_mask: u32,
}

/// A `GPUBlendState`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Blend {
    pub color: BlendComponent,
    pub alpha: BlendComponent,
}

/// A `GPUBlendComponent`: factors such as "one", "one-minus-src-alpha"; operation
/// "add", "subtract", "reverse-subtract", "min", "max".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct BlendComponent {
    pub src_factor: String,
    pub dst_factor: String,
    pub operation: String,
}

/// The timestamp writes of a pass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TimestampWrites {
    pub query_set: Id,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beginning_of_pass_write_index: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_of_pass_write_index: Option<u32>,
}

/// One command of a command buffer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "cmd", rename_all = "camelCase", rename_all_fields = "camelCase")]
pub enum Command {
    CopyBufferToBuffer {
        source: Id,
        source_offset: u64,
        destination: Id,
        destination_offset: u64,
        size: u64,
    },
    /// The texture's first mip level from the origin, into `buffer` at `offset`.
    CopyTextureToBuffer {
        texture: Id,
        buffer: Id,
        offset: u64,
        bytes_per_row: u32,
        rows_per_image: u32,
        size: [u32; 3],
    },
    ResolveQuerySet {
        query_set: Id,
        first_query: u32,
        query_count: u32,
        destination: Id,
        destination_offset: u64,
    },
    ComputePass {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        timestamp_writes: Option<TimestampWrites>,
        steps: Vec<Step>,
    },
    /// A render pass onto one colour attachment, stored at its end: cleared to
    /// `clear_value` first (`loadOp: "clear"`), or without one, drawn over what the
    /// attachment holds (`loadOp: "load"`).
    RenderPass {
        view: Id,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        clear_value: Option<[f64; 4]>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        timestamp_writes: Option<TimestampWrites>,
        steps: Vec<Step>,
    },
}

/// One call inside a pass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "step",
    rename_all = "camelCase",
    rename_all_fields = "camelCase"
)]
pub enum Step {
    SetPipeline {
        pipeline: Id,
    },
    SetBindGroup {
        index: u32,
        bind_group: Id,
    },
    DispatchWorkgroups {
        x: u32,
        y: u32,
        z: u32,
    },
    /// `format`: "uint16" or "uint32"; `size` `None`: to the end of the buffer.
    SetIndexBuffer {
        buffer: Id,
        format: String,
        offset: u64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        size: Option<u64>,
    },
    Draw {
        vertex_count: u32,
        instance_count: u32,
        first_vertex: u32,
        first_instance: u32,
    },
    DrawIndexedIndirect {
        buffer: Id,
        offset: u64,
    },
}

/// What an executor answers to an op that [`Op::replies`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reply {
    /// Nothing to say (`wait`, and every op without a reply).
    Done,
    /// A `mapRead`'s bytes.
    Bytes(Vec<u8>),
    /// A `popErrorScope`'s error, if there was one.
    Scope(Option<String>),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stream spells ops as WebGPU does; the JavaScript executor reads these
    /// names as they are.
    #[test]
    fn ops_are_spelled_in_webgpu_terms() {
        let op = Op::CreateBindGroupLayout {
            id: 3,
            label: "pass1".into(),
            entries: vec![LayoutEntry {
                binding: 0,
                visibility: 4,
                buffer: Some(BufferLayout {
                    ty: "read-only-storage".into(),
                }),
                texture: None,
            }],
        };
        let json = serde_json::to_string(&op).unwrap();
        assert_eq!(
            json,
            r#"{"op":"createBindGroupLayout","id":3,"label":"pass1","entries":[{"binding":0,"visibility":4,"buffer":{"type":"read-only-storage"}}]}"#
        );
        assert_eq!(serde_json::from_str::<Op>(&json).unwrap(), op);
        let submit = Op::Submit {
            commands: vec![Command::ComputePass {
                timestamp_writes: None,
                steps: vec![Step::DispatchWorkgroups { x: 2, y: 1, z: 1 }],
            }],
        };
        let json = serde_json::to_string(&submit).unwrap();
        assert_eq!(
            json,
            r#"{"op":"submit","commands":[{"cmd":"computePass","steps":[{"step":"dispatchWorkgroups","x":2,"y":1,"z":1}]}]}"#
        );
        assert_eq!(serde_json::from_str::<Op>(&json).unwrap(), submit);
    }

    /// `Op::name` is the tag serde writes, for every op.
    #[test]
    fn names_are_the_stream_tags() {
        let s = String::new;
        let ops = [
            Op::CreateBuffer {
                id: 1,
                label: s(),
                size: 4,
                usage: 128,
            },
            Op::CreateTexture {
                id: 1,
                label: s(),
                size: [1, 1, 1],
                dimension: "2d".into(),
                format: "r32float".into(),
                usage: 4,
            },
            Op::CreateView { id: 1, texture: 2 },
            Op::CreateShaderModule {
                id: 1,
                label: s(),
                code: s(),
            },
            Op::CreateBindGroupLayout {
                id: 1,
                label: s(),
                entries: vec![],
            },
            Op::CreatePipelineLayout {
                id: 1,
                label: s(),
                bind_group_layouts: vec![],
            },
            Op::CreateComputePipeline {
                id: 1,
                label: s(),
                layout: 2,
                module: 3,
                entry_point: s(),
                constants: vec![],
            },
            Op::CreateRenderPipeline {
                id: 1,
                label: s(),
                layout: 2,
                module: 3,
                vertex_entry: s(),
                fragment_entry: s(),
                constants: vec![],
                primitive: Primitive {
                    topology: "triangle-list".into(),
                    front_face: "cw".into(),
                    cull_mode: "back".into(),
                },
                target: Box::new(ColorTarget {
                    format: "rgba32float".into(),
                    blend: None,
                    write_mask: 15,
                }),
            },
            Op::CreateBindGroup {
                id: 1,
                label: s(),
                layout: 2,
                entries: vec![],
            },
            Op::CreateQuerySet {
                id: 1,
                label: s(),
                count: 2,
            },
            Op::WriteBuffer {
                buffer: 1,
                offset: 0,
            },
            Op::WriteTexture {
                texture: 1,
                bytes_per_row: 4,
                rows_per_image: 1,
                size: [1, 1, 1],
            },
            Op::Submit { commands: vec![] },
            Op::MapRead { buffer: 1, size: 4 },
            Op::PushErrorScope,
            Op::PopErrorScope,
            Op::Wait,
            Op::Release { id: 1 },
        ];
        for op in &ops {
            let v = serde_json::to_value(op).unwrap();
            assert_eq!(v["op"], op.name(), "{op:?}");
        }
    }
}
