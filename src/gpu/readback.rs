//! Read-back: buffers and the render target copied into host memory (a leaf: the
//! context only).

use super::api::{Buffer, Texture};
use super::context::{GpuDevice, TargetFormat};
use super::Result;
use half::f16;
use ptkit_reference::Image;

/// Copies a buffer into host memory.
pub fn read_buffer(ctx: &GpuDevice, src: &Buffer) -> Result<Vec<u8>> {
    read_buffer_range(ctx, src, src.size())
}

/// Copies the first `size` bytes of a buffer into host memory.
pub fn read_buffer_range(ctx: &GpuDevice, src: &Buffer, size: u64) -> Result<Vec<u8>> {
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("staging"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
    ctx.queue.submit([enc.finish()]);
    map_read(ctx, &staging)
}

pub(crate) fn map_read(ctx: &GpuDevice, staging: &Buffer) -> Result<Vec<u8>> {
    map_read_range(ctx, staging, staging.size())
}

/// The first `size` bytes of a MAP_READ buffer, once the work submitted before is done.
pub(crate) fn map_read_range(ctx: &GpuDevice, staging: &Buffer, size: u64) -> Result<Vec<u8>> {
    ctx.queue
        .map_read(staging, size)
        .map_err(|e| ctx.exec_error(e))
}

/// Bytes per row of a `w`-pixel read-back (rows padded to wgpu's copy alignment).
pub fn padded_row(w: u32, fmt: TargetFormat) -> u32 {
    (w * fmt.bytes_per_pixel()).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// Copies the `w`×`h` target `tex` through `staging` (sized by [`padded_row`]) into an
/// [`Image`].
pub(crate) fn read_target(
    ctx: &GpuDevice,
    tex: &Texture,
    staging: &Buffer,
    fmt: TargetFormat,
    w: u32,
    h: u32,
) -> Result<Image> {
    let row = padded_row(w, fmt);
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        tex,
        staging,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(row),
            rows_per_image: Some(h),
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    ctx.queue.submit([enc.finish()]);
    Ok(decode_target(&map_read(ctx, staging)?, fmt, w, h))
}

/// The [`Image`] in a `w`×`h` target's read-back bytes (rows padded as by
/// [`padded_row`]).
pub fn decode_target(bytes: &[u8], fmt: TargetFormat, w: u32, h: u32) -> Image {
    let bpp = fmt.bytes_per_pixel();
    let row = padded_row(w, fmt);
    let mut image = Image::new(w, h);
    for y in 0..h {
        let line = &bytes[(y * row) as usize..(y * row + w * bpp) as usize];
        for x in 0..w {
            let px = &line[(x * bpp) as usize..((x + 1) * bpp) as usize];
            let v = match fmt {
                TargetFormat::Rgba32Float => {
                    let c = |i: usize| {
                        f32::from_le_bytes([px[4 * i], px[4 * i + 1], px[4 * i + 2], px[4 * i + 3]])
                    };
                    [c(0), c(1), c(2), c(3)]
                }
                TargetFormat::Rgba16Float => {
                    let c = |i: usize| f16::from_le_bytes([px[2 * i], px[2 * i + 1]]).to_f32();
                    [c(0), c(1), c(2), c(3)]
                }
            };
            image.set(x, y, v);
        }
    }
    image
}
