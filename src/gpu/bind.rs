//! Bind-group layout entries and bind-group entries shared by every pass (a leaf: wgpu's
//! layout types and [`super::api`]'s entries).

use super::api::{BindGroupEntry, BindingResource, Buffer, BufferBinding, TextureView};

/// A storage buffer binding, read-only or read-write, seen by the stages `vis`.
pub(crate) fn storage_entry(
    binding: u32,
    read_only: bool,
    vis: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: vis,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A pass's parameter block (camera, counts, TF domain, ...). It is a read-only
/// *storage* buffer, not a uniform one: lavapipe (Mesa 22) inlines uniform values that
/// steer control flow into the shader and JIT-compiles a new variant whenever they
/// change, which cost ≈ 0.4 s and ≈ 2.5 MB per frame whose camera, TF domain or chunk
/// size differed from the last (docs/gpu.md, "Parameter blocks").
pub(crate) fn params_entry(binding: u32, vis: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    storage_entry(binding, true, vis)
}

/// A non-filterable float texture read with `textureLoad` (the TF, Ψ and
/// pre-integration tables), seen by the fragment stage.
pub(crate) fn table_entry(
    binding: u32,
    view_dimension: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension,
            multisampled: false,
        },
        count: None,
    }
}

/// A whole buffer bound at `binding`.
pub(crate) fn buffer(binding: u32, buffer: &Buffer) -> BindGroupEntry<'_> {
    BindGroupEntry {
        binding,
        resource: buffer.as_entire_binding(),
    }
}

/// A texture view bound at `binding`.
pub(crate) fn texture(binding: u32, view: &TextureView) -> BindGroupEntry<'_> {
    BindGroupEntry {
        binding,
        resource: BindingResource::TextureView(view),
    }
}

/// The resident tet buffer's page of `len` tets from tet `first` (16 bytes per tet), bound
/// at `binding`: one binding-sized page per dispatch ([`super::upload::GpuMesh::page_tets`]).
pub(crate) fn tet_page(binding: u32, tets: &Buffer, first: u32, len: u32) -> BindGroupEntry<'_> {
    BindGroupEntry {
        binding,
        resource: BindingResource::Buffer(BufferBinding {
            buffer: tets,
            offset: first as u64 * 16,
            size: std::num::NonZeroU64::new(len as u64 * 16),
        }),
    }
}
