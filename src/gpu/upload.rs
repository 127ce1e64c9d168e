//! The resident mesh: one vec4<f32> per vertex (x, y, z in the mesh frame, scalar) and
//! one vec4<u32> per tet. Nothing else stays on the GPU between views.

use super::api;
use super::context::GpuDevice;
use super::{GpuError, Result};
use crate::frame::MeshFrame;
use glam::DVec3;
use ptkit_reference::TetMesh;
use rayon::prelude::*;

/// Tets (16 bytes each) per storage offset alignment, a power of two of at least 16
/// bytes: every page of the tet buffer starts on a multiple of it.
fn tets_per_alignment(ctx: &GpuDevice) -> u32 {
    ctx.limits.min_storage_buffer_offset_alignment.max(16) / 16
}

pub struct GpuMesh {
    pub vertices: api::Buffer,
    pub tets: api::Buffer,
    pub n_vertices: u32,
    pub n_tets: u32,
    /// Tets per binding page of `tets` (the whole mesh when it fits one binding).
    pub page_tets: u32,
    /// Longest tet edge, world units: bounds the thickness axis of the
    /// pre-integration table.
    pub max_edge: f64,
    /// Where the resident positions live (`frame` module): the GPU never holds world
    /// coordinates.
    pub frame: MeshFrame,
}

impl GpuMesh {
    pub fn upload(ctx: &GpuDevice, mesh: &TetMesh) -> Result<GpuMesh> {
        let max_binding = ctx.max_storage_binding();
        let vertex_bytes = mesh.positions.len() as u64 * 16;
        let tet_bytes = mesh.tets.len() as u64 * 16;
        if vertex_bytes > max_binding {
            return Err(GpuError::VerticesOverBinding {
                vertices: mesh.positions.len(),
                bytes: vertex_bytes,
                adapter: ctx.adapter.name.clone(),
                max: max_binding,
            });
        }
        let max_buffer = ctx.limits.max_buffer_size;
        if tet_bytes > max_buffer {
            return Err(GpuError::TetsOverBuffer {
                tets: mesh.tets.len(),
                bytes: tet_bytes,
                adapter: ctx.adapter.name.clone(),
                max: max_buffer,
            });
        }
        if mesh.tets.len() > u32::MAX as usize / 2 {
            return Err(GpuError::TooManyTets {
                tets: mesh.tets.len(),
            });
        }
        let frame = MeshFrame::for_mesh(mesh);
        let packed: Vec<[f32; 4]> = mesh
            .positions
            .iter()
            .zip(&mesh.scalars)
            .map(|(p, s)| {
                let q = frame.to_frame(p.map(f64::from));
                [q[0], q[1], q[2], *s]
            })
            .collect();
        let vertices = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("vertices"),
                contents: bytemuck::cast_slice(&packed),
                usage: wgpu::BufferUsages::STORAGE,
            });
        let tets = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("tets"),
                contents: bytemuck::cast_slice(&mesh.tets),
                usage: wgpu::BufferUsages::STORAGE,
            });
        let align = u64::from(tets_per_alignment(ctx));
        let page_tets = (max_binding / 16 / align * align).min(mesh.tets.len() as u64) as u32;
        // Buffers created with contents sit in wgpu's pending writes until a submission;
        // submit now so that they, and any dropped earlier, are settled (without it a
        // loop of uploads with no other work never frees the dropped meshes).
        ctx.queue.submit([]);
        let max_edge = max_edge(mesh);
        Ok(GpuMesh {
            vertices,
            tets,
            n_vertices: mesh.positions.len() as u32,
            n_tets: mesh.tets.len() as u32,
            page_tets,
            max_edge,
            frame,
        })
    }

    /// Pages of about `max_tets` tets (rounded up to the adapter's storage offset
    /// alignment, never longer than the binding allows), as if one binding held no more:
    /// the gate's draw-path render pages its small meshes this way, so pass 1's paged
    /// dispatches (`page_first`) are checked without a mesh larger than a binding.
    pub fn limit_page_tets(&mut self, ctx: &GpuDevice, max_tets: u32) {
        let align = tets_per_alignment(ctx);
        self.page_tets = (max_tets.div_ceil(align) * align)
            .max(align)
            .min(self.page_tets);
    }

    /// Bytes that stay on the GPU for this mesh.
    pub fn resident_bytes(&self) -> u64 {
        self.vertices.size() + self.tets.size()
    }

    /// Resident bytes per tet: 16·V/T + 16.
    pub fn bytes_per_tet(&self) -> f64 {
        self.resident_bytes() as f64 / self.n_tets as f64
    }
}

/// Longest tet edge in f64: no chord of a tet is longer, so it bounds the thickness
/// axis of the pre-integration table.
pub fn max_edge(mesh: &TetMesh) -> f64 {
    mesh.tets
        .par_iter()
        .map(|t| {
            let p = t.map(|v| DVec3::from_array(mesh.positions[v as usize].map(|c| c as f64)));
            let mut m = 0.0f64;
            for a in 0..4 {
                for b in a + 1..4 {
                    m = m.max((p[a] - p[b]).length());
                }
            }
            m
        })
        .reduce(|| 0.0, f64::max)
}
