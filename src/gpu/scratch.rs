//! Pass 2's per-frame buffers, kept between frames (target, read-back staging,
//! timestamps, compaction lists), and the info read-back that reports each frame's
//! device times and triangle count.

use super::api;
use super::context::{GpuDevice, TargetFormat};
use super::layout::Pass2Params;
use super::pass1::{Pass1Chunk, Pass1Output};
use super::readback::{map_read, padded_row};
use super::Result;

/// Timestamp query slots: compaction pass begin/end, render pass begin/end.
pub(crate) const STAMP_COMPACT: u32 = 0;
pub(crate) const STAMP_DRAW: u32 = 2;
const STAMPS: u32 = 4;
const STAMP_BYTES: u64 = STAMPS as u64 * wgpu::QUERY_SIZE as u64;
/// Offset of the chunks' draw arguments in the info read-back buffer.
const INFO_ARGS: u64 = STAMP_BYTES;
/// Bytes of each chunk's slot there: the first four words of its
/// `DrawIndexedIndirectArgs` (index count, instance count, first index, base vertex).
/// Only the index count is read; a power-of-two slot keeps the offsets simple.
const INFO_ARGS_STRIDE: u64 = 16;

pub(crate) struct TargetBuffers {
    pub texture: api::Texture,
    pub staging: api::Buffer,
    size: (u32, u32),
    format: TargetFormat,
}

impl TargetBuffers {
    /// A `w`×`h` colour target of `format` and its read-back staging buffer (rows
    /// padded to the copy alignment, [`padded_row`]).
    pub(crate) fn new(ctx: &GpuDevice, format: TargetFormat, w: u32, h: u32) -> TargetBuffers {
        let dev = &ctx.device;
        let texture = dev.create_texture(&wgpu::TextureDescriptor {
            label: Some("target"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: format.wgpu(),
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let staging = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("target read-back"),
            size: padded_row(w, format) as u64 * h as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        TargetBuffers {
            texture,
            staging,
            size: (w, h),
            format,
        }
    }
}

pub(crate) struct Stamps {
    pub set: api::QuerySet,
    resolved: api::Buffer,
}

/// Pass 2's per-frame buffers, kept between frames ([`Renderer::render_with`]):
/// re-created only when the image size grows past them or a chunk outgrows its
/// compaction buffers.
#[derive(Default)]
pub struct Pass2Scratch {
    pub(crate) params: Option<api::Buffer>,
    pub(crate) target: Option<TargetBuffers>,
    pub(crate) stamps: Option<Stamps>,
    pub(crate) compact: Vec<super::compact::CompactBuffers>,
    /// Timestamps and draw arguments, mapped once per frame.
    info: Option<api::Buffer>,
    info_chunks: usize,
    /// Buffers and textures created by this scratch so far.
    pub allocations: usize,
}

impl Pass2Scratch {
    pub(crate) fn prepare(
        &mut self,
        ctx: &GpuDevice,
        format: TargetFormat,
        w: u32,
        h: u32,
        chunks: &[Pass1Chunk],
        compact: bool,
    ) {
        let dev = &ctx.device;
        if self.params.is_none() {
            self.params = Some(dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass2 params"),
                size: std::mem::size_of::<Pass2Params>() as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
            self.allocations += 1;
        }
        if !self
            .target
            .as_ref()
            .is_some_and(|t| t.size == (w, h) && t.format == format)
        {
            self.target = Some(TargetBuffers::new(ctx, format, w, h));
            self.allocations += 2;
        }
        if ctx.adapter_has_timestamps && self.stamps.is_none() {
            self.stamps = Some(Stamps {
                set: dev.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("pass2 timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: STAMPS,
                }),
                resolved: dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("pass2 timestamps"),
                    size: STAMP_BYTES,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
            });
            self.allocations += 2;
        }
        if compact {
            for (i, c) in chunks.iter().enumerate() {
                match self.compact.get(i) {
                    Some(b) if b.capacity() >= c.count => {}
                    _ => {
                        let b = super::compact::CompactBuffers::new(ctx, c.count);
                        if i < self.compact.len() {
                            self.compact[i] = b;
                        } else {
                            self.compact.push(b);
                        }
                        self.allocations += super::compact::CompactBuffers::BUFFERS;
                    }
                }
            }
        }
        if self.info.is_none() || self.info_chunks < chunks.len() {
            self.info = Some(dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass2 info read-back"),
                size: INFO_ARGS + INFO_ARGS_STRIDE * chunks.len().max(1) as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
            self.info_chunks = chunks.len().max(1);
            self.allocations += 1;
        }
    }

    /// Bytes of the buffers and textures held.
    pub fn bytes(&self) -> u64 {
        let target = self.target.as_ref().map_or(0, |t| {
            let (w, h) = t.size;
            w as u64 * h as u64 * t.format.bytes_per_pixel() as u64 + t.staging.size()
        });
        target + self.compact.iter().map(|b| b.bytes()).sum::<u64>()
    }
}

/// Copies the resolved timestamps and each chunk's drawn index count into the info
/// read-back buffer, so one map per frame reads both.
pub(crate) fn encode_info(
    enc: &mut api::CommandEncoder,
    scratch: &Pass2Scratch,
    chunks: usize,
    compact: bool,
) {
    let info = scratch.info.as_ref().expect("prepared");
    if let Some(s) = &scratch.stamps {
        enc.resolve_query_set(&s.set, 0..STAMPS, &s.resolved, 0);
        enc.copy_buffer_to_buffer(&s.resolved, 0, info, 0, STAMP_BYTES);
    }
    if compact {
        for (i, bufs) in scratch.compact.iter().take(chunks).enumerate() {
            let at = INFO_ARGS + INFO_ARGS_STRIDE * i as u64;
            enc.copy_buffer_to_buffer(&bufs.args, 0, info, at, INFO_ARGS_STRIDE);
        }
    }
}

/// Reads the info buffer back: (triangles the compacted draw sent, `None` for the full
/// draw; render pass seconds and compaction seconds on the device clock where it has
/// timestamps).
pub(crate) fn resolve_info(
    ctx: &GpuDevice,
    scratch: &Pass2Scratch,
    pass1: &Pass1Output,
    compact: bool,
) -> Result<(Option<u64>, Option<f64>, Option<f64>)> {
    let bytes = map_read(ctx, scratch.info.as_ref().expect("prepared"))?;
    let words: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
    // The first word of each chunk's draw arguments is its index count.
    let triangles = compact.then(|| {
        (0..pass1.chunks.len())
            .map(|i| words[((INFO_ARGS + INFO_ARGS_STRIDE * i as u64) / 4) as usize] as u64 / 3)
            .sum()
    });
    let (gpu, compact_gpu) = match scratch.stamps {
        Some(_) => {
            let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes[..STAMP_BYTES as usize]);
            let period_ns = ctx.queue.get_timestamp_period() as f64;
            let span = |i: u32| {
                ticks[i as usize + 1].saturating_sub(ticks[i as usize]) as f64 * period_ns * 1e-9
            };
            let compacted = compact && !pass1.chunks.is_empty();
            (
                Some(span(STAMP_DRAW)),
                compacted.then(|| span(STAMP_COMPACT)),
            )
        }
        None => (None, None),
    };
    Ok((triangles, gpu, compact_gpu))
}
