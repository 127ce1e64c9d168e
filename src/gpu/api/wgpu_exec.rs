//! The executor on wgpu, in this process: each op is the wgpu call of the same name.
//! Device errors go to an error handler of its own instead of wgpu's default one
//! (which panics), and come back at the next op that replies.

use super::convert;
use super::ops::{Command, Id, Op, Reply, Step};
use super::{ExecError, Executor};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

enum Object {
    Buffer(wgpu::Buffer),
    Texture(wgpu::Texture),
    View(wgpu::TextureView),
    Module(wgpu::ShaderModule),
    GroupLayout(wgpu::BindGroupLayout),
    PipelineLayout(wgpu::PipelineLayout),
    Compute(wgpu::ComputePipeline),
    Render(wgpu::RenderPipeline),
    Group(wgpu::BindGroup),
    Queries(wgpu::QuerySet),
}

pub struct WgpuExecutor {
    device: wgpu::Device,
    queue: wgpu::Queue,
    objects: HashMap<Id, Object>,
    /// Device errors in the order raised, scoped or not.
    errors: Arc<Mutex<Vec<String>>>,
    /// Where each open error scope's errors start in `errors`.
    scopes: Vec<usize>,
}

macro_rules! get {
    ($self:ident, $id:expr, $kind:ident) => {
        match $self.objects.get(&$id) {
            Some(Object::$kind(o)) => o,
            _ => return Err(format!("id {} is not a live {}", $id, stringify!($kind))),
        }
    };
}

impl WgpuExecutor {
    pub fn new(device: wgpu::Device, queue: wgpu::Queue) -> WgpuExecutor {
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            sink.lock().expect("errors").push(e.to_string());
        }));
        WgpuExecutor {
            device,
            queue,
            objects: HashMap::new(),
            errors,
            scopes: Vec::new(),
        }
    }

    fn wait(&self) -> Result<(), String> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| format!("device poll failed: {e}"))
    }

    /// The errors raised outside every open scope since the last reply.
    fn unscoped_errors(&mut self) -> Vec<String> {
        let mut errors = self.errors.lock().expect("errors");
        let from = self.scopes.first().copied().unwrap_or(errors.len());
        let mut out: Vec<String> = errors.drain(..from).collect();
        if self.scopes.is_empty() {
            out.append(&mut errors);
        }
        for s in &mut self.scopes {
            *s -= from;
        }
        out
    }

    fn run(&mut self, op: &Op, data: &[u8]) -> Result<Reply, String> {
        let dev = &self.device;
        let new = match op {
            Op::CreateBuffer {
                id,
                label,
                size,
                usage,
            } => {
                let usage = wgpu::BufferUsages::from_bits(*usage)
                    .ok_or_else(|| format!("buffer usage bits {usage:#x}"))?;
                let b = dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: *size,
                    usage,
                    mapped_at_creation: !data.is_empty(),
                });
                if !data.is_empty() {
                    b.get_mapped_range_mut(..)
                        .map_err(|e| format!("mapping {label} at creation: {e}"))?
                        .slice(..data.len())
                        .copy_from_slice(data);
                    b.unmap();
                }
                (*id, Object::Buffer(b))
            }
            Op::CreateTexture {
                id,
                label,
                size,
                dimension,
                format,
                usage,
            } => {
                let t = dev.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent(*size),
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: convert::texture_dimension_from(dimension)
                        .ok_or_else(|| format!("texture dimension {dimension:?}"))?,
                    format: convert::texture_format_from(format)
                        .ok_or_else(|| format!("texture format {format:?}"))?,
                    usage: wgpu::TextureUsages::from_bits(*usage)
                        .ok_or_else(|| format!("texture usage bits {usage:#x}"))?,
                    view_formats: &[],
                });
                (*id, Object::Texture(t))
            }
            Op::CreateView { id, texture } => {
                let v = get!(self, *texture, Texture).create_view(&Default::default());
                (*id, Object::View(v))
            }
            Op::CreateShaderModule { id, label, code } => {
                let m = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(label),
                    source: wgpu::ShaderSource::Wgsl(code.as_str().into()),
                });
                (*id, Object::Module(m))
            }
            Op::CreateBindGroupLayout { id, label, entries } => {
                let entries = entries
                    .iter()
                    .map(convert::layout_entry_from)
                    .collect::<Result<Vec<_>, _>>()?;
                let l = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(label),
                    entries: &entries,
                });
                (*id, Object::GroupLayout(l))
            }
            Op::CreatePipelineLayout {
                id,
                label,
                bind_group_layouts,
            } => {
                let mut layouts = Vec::new();
                for l in bind_group_layouts {
                    layouts.push(Some(get!(self, *l, GroupLayout)));
                }
                let l = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(label),
                    bind_group_layouts: &layouts,
                    immediate_size: 0,
                });
                (*id, Object::PipelineLayout(l))
            }
            Op::CreateComputePipeline {
                id,
                label,
                layout,
                module,
                entry_point,
                constants,
            } => {
                let constants: Vec<(&str, f64)> =
                    constants.iter().map(|(k, v)| (k.as_str(), *v)).collect();
                let p = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: Some(get!(self, *layout, PipelineLayout)),
                    module: get!(self, *module, Module),
                    entry_point: Some(entry_point),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    cache: None,
                });
                (*id, Object::Compute(p))
            }
            Op::CreateRenderPipeline {
                id,
                label,
                layout,
                module,
                vertex_entry,
                fragment_entry,
                constants,
                primitive,
                target,
            } => {
                let constants: Vec<(&str, f64)> =
                    constants.iter().map(|(k, v)| (k.as_str(), *v)).collect();
                let module = get!(self, *module, Module);
                let options = || wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                };
                let p = dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(label),
                    layout: Some(get!(self, *layout, PipelineLayout)),
                    vertex: wgpu::VertexState {
                        module,
                        entry_point: Some(vertex_entry),
                        compilation_options: options(),
                        buffers: &[],
                    },
                    primitive: convert::primitive_from(primitive)?,
                    depth_stencil: None,
                    multisample: Default::default(),
                    fragment: Some(wgpu::FragmentState {
                        module,
                        entry_point: Some(fragment_entry),
                        compilation_options: options(),
                        targets: &[Some(convert::color_target_from(target)?)],
                    }),
                    multiview_mask: None,
                    cache: None,
                });
                (*id, Object::Render(p))
            }
            Op::CreateBindGroup {
                id,
                label,
                layout,
                entries,
            } => {
                let mut resources = Vec::new();
                for e in entries {
                    let resource = match (e.buffer, e.view) {
                        (Some(b), None) => wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: get!(self, b, Buffer),
                            offset: e.offset,
                            size: e.size.and_then(std::num::NonZeroU64::new),
                        }),
                        (None, Some(v)) => wgpu::BindingResource::TextureView(get!(self, v, View)),
                        _ => return Err(format!("binding {}: neither buffer nor view", e.binding)),
                    };
                    resources.push(wgpu::BindGroupEntry {
                        binding: e.binding,
                        resource,
                    });
                }
                let g = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(label),
                    layout: get!(self, *layout, GroupLayout),
                    entries: &resources,
                });
                (*id, Object::Group(g))
            }
            Op::CreateQuerySet { id, label, count } => {
                let q = dev.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some(label),
                    ty: wgpu::QueryType::Timestamp,
                    count: *count,
                });
                (*id, Object::Queries(q))
            }
            Op::WriteBuffer { buffer, offset } => {
                self.queue
                    .write_buffer(get!(self, *buffer, Buffer), *offset, data);
                return Ok(Reply::Done);
            }
            Op::WriteTexture {
                texture,
                bytes_per_row,
                rows_per_image,
                size,
            } => {
                self.queue.write_texture(
                    get!(self, *texture, Texture).as_image_copy(),
                    data,
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(*bytes_per_row),
                        rows_per_image: Some(*rows_per_image),
                    },
                    extent(*size),
                );
                return Ok(Reply::Done);
            }
            Op::Submit { commands } => {
                let mut enc = dev.create_command_encoder(&Default::default());
                for c in commands {
                    self.encode(&mut enc, c)?;
                }
                self.queue.submit([enc.finish()]);
                return Ok(Reply::Done);
            }
            Op::MapRead { buffer, size } => {
                let b = get!(self, *buffer, Buffer).clone();
                let (tx, rx) = std::sync::mpsc::channel();
                b.slice(..*size).map_async(wgpu::MapMode::Read, move |r| {
                    let _ = tx.send(r);
                });
                self.wait()?;
                rx.recv()
                    .map_err(|e| format!("the map callback never ran ({e})"))?
                    .map_err(|e| format!("mapping a read-back buffer failed: {e}"))?;
                let bytes = b
                    .slice(..*size)
                    .get_mapped_range()
                    .map_err(|e| format!("read-back range: {e}"))?
                    .to_vec();
                b.unmap();
                return Ok(Reply::Bytes(bytes));
            }
            Op::PushErrorScope => {
                self.scopes.push(self.errors.lock().expect("errors").len());
                return Ok(Reply::Done);
            }
            Op::PopErrorScope => {
                let from = self
                    .scopes
                    .pop()
                    .ok_or("popErrorScope with no scope open")?;
                let mut errors = self.errors.lock().expect("errors");
                let from = from.min(errors.len());
                let first = errors.drain(from..).next();
                return Ok(Reply::Scope(first));
            }
            Op::Wait => {
                self.wait()?;
                return Ok(Reply::Done);
            }
            Op::Release { id } => {
                self.objects.remove(id);
                return Ok(Reply::Done);
            }
        };
        self.objects.insert(new.0, new.1);
        Ok(Reply::Done)
    }

    fn encode(&self, enc: &mut wgpu::CommandEncoder, c: &Command) -> Result<(), String> {
        match c {
            Command::CopyBufferToBuffer {
                source,
                source_offset,
                destination,
                destination_offset,
                size,
            } => enc.copy_buffer_to_buffer(
                get!(self, *source, Buffer),
                *source_offset,
                get!(self, *destination, Buffer),
                *destination_offset,
                *size,
            ),
            Command::CopyTextureToBuffer {
                texture,
                buffer,
                offset,
                bytes_per_row,
                rows_per_image,
                size,
            } => enc.copy_texture_to_buffer(
                get!(self, *texture, Texture).as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: get!(self, *buffer, Buffer),
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: *offset,
                        bytes_per_row: Some(*bytes_per_row),
                        rows_per_image: Some(*rows_per_image),
                    },
                },
                extent(*size),
            ),
            Command::ResolveQuerySet {
                query_set,
                first_query,
                query_count,
                destination,
                destination_offset,
            } => enc.resolve_query_set(
                get!(self, *query_set, Queries),
                *first_query..first_query + query_count,
                get!(self, *destination, Buffer),
                *destination_offset,
            ),
            Command::ComputePass {
                timestamp_writes,
                steps,
            } => {
                let timestamp_writes = match timestamp_writes {
                    Some(t) => Some(wgpu::ComputePassTimestampWrites {
                        query_set: get!(self, t.query_set, Queries),
                        beginning_of_pass_write_index: t.beginning_of_pass_write_index,
                        end_of_pass_write_index: t.end_of_pass_write_index,
                    }),
                    None => None,
                };
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: None,
                    timestamp_writes,
                });
                for s in steps {
                    match s {
                        Step::SetPipeline { pipeline } => {
                            pass.set_pipeline(get!(self, *pipeline, Compute))
                        }
                        Step::SetBindGroup { index, bind_group } => {
                            pass.set_bind_group(*index, get!(self, *bind_group, Group), &[])
                        }
                        Step::DispatchWorkgroups { x, y, z } => {
                            pass.dispatch_workgroups(*x, *y, *z)
                        }
                        other => return Err(format!("{other:?} in a compute pass")),
                    }
                }
            }
            Command::RenderPass {
                view,
                clear_value,
                timestamp_writes,
                steps,
            } => {
                let timestamp_writes = match timestamp_writes {
                    Some(t) => Some(wgpu::RenderPassTimestampWrites {
                        query_set: get!(self, t.query_set, Queries),
                        beginning_of_pass_write_index: t.beginning_of_pass_write_index,
                        end_of_pass_write_index: t.end_of_pass_write_index,
                    }),
                    None => None,
                };
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: None,
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: get!(self, *view, View),
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: match clear_value {
                                Some([r, g, b, a]) => wgpu::LoadOp::Clear(wgpu::Color {
                                    r: *r,
                                    g: *g,
                                    b: *b,
                                    a: *a,
                                }),
                                None => wgpu::LoadOp::Load,
                            },
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                for s in steps {
                    match s {
                        Step::SetPipeline { pipeline } => {
                            pass.set_pipeline(get!(self, *pipeline, Render))
                        }
                        Step::SetBindGroup { index, bind_group } => {
                            pass.set_bind_group(*index, get!(self, *bind_group, Group), &[])
                        }
                        Step::SetIndexBuffer {
                            buffer,
                            format,
                            offset,
                            size,
                        } => {
                            let b = get!(self, *buffer, Buffer);
                            let format = convert::index_format_from(format)
                                .ok_or_else(|| format!("index format {format:?}"))?;
                            let slice = match size {
                                Some(n) => b.slice(*offset..offset + n),
                                None => b.slice(*offset..),
                            };
                            pass.set_index_buffer(slice, format);
                        }
                        Step::Draw {
                            vertex_count,
                            instance_count,
                            first_vertex,
                            first_instance,
                        } => pass.draw(
                            *first_vertex..first_vertex + vertex_count,
                            *first_instance..first_instance + instance_count,
                        ),
                        Step::DrawIndexedIndirect { buffer, offset } => {
                            pass.draw_indexed_indirect(get!(self, *buffer, Buffer), *offset)
                        }
                        other => return Err(format!("{other:?} in a render pass")),
                    }
                }
            }
        }
        Ok(())
    }
}

fn extent([width, height, depth_or_array_layers]: [u32; 3]) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers,
    }
}

impl Executor for WgpuExecutor {
    fn execute(&mut self, op: &Op, data: &[u8]) -> Result<Reply, ExecError> {
        let reply = self
            .run(op, data)
            .map_err(|e| ExecError::Raised(vec![format!("{}: {e}", op.name())]))?;
        if op.replies() {
            let errors = self.unscoped_errors();
            if !errors.is_empty() {
                return Err(ExecError::Raised(errors));
            }
        }
        Ok(reply)
    }
}
