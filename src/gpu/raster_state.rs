//! Pass 2's fixed-function state, which the coverage probe (`gpu::coverage_probe`) and
//! pass 2's floor (`gpu::floor`) draw with too (a leaf).

/// Pass 2's primitive state: the vertex
/// shader winds every fan triangle positively in pixel coordinates (x right, y down),
/// and culling the rest drops slivers that sub-pixel snapping turned inside out.
pub(crate) fn fan_primitive() -> wgpu::PrimitiveState {
    wgpu::PrimitiveState {
        topology: wgpu::PrimitiveTopology::TriangleList,
        front_face: wgpu::FrontFace::Cw,
        cull_mode: Some(wgpu::Face::Back),
        ..Default::default()
    }
}

/// Premultiplied "over", back to front: C = C_src + (1 − α_src)·C_dst, alike for α.
pub(crate) fn over_blend() -> wgpu::BlendState {
    let over = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    };
    wgpu::BlendState {
        color: over,
        alpha: over,
    }
}
