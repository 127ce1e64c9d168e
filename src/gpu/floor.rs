//! Pass 2's floor (`ptkit bench --floor`): the same compacted draw, target and blend with
//! the shading taken away stage by stage, so that pass 2's time reads as a multiple of
//! what the rasterizer itself needs (`shaders/pass2_floor.wgsl`).

use super::api;
use super::context::{GpuDevice, TargetFormat};
use std::sync::OnceLock;

/// What a floor frame keeps of pass 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Floor {
    /// Pass 2's vertex stage (every varying), a constant fragment, the blend.
    VertexStage,
    /// The fan positions alone, a constant fragment, the blend.
    Raster,
    /// The fan positions alone, a constant fragment written without blending.
    Unblended,
}

impl Floor {
    pub const ALL: [Floor; 3] = [Floor::VertexStage, Floor::Raster, Floor::Unblended];

    pub fn name(self) -> &'static str {
        match self {
            Floor::VertexStage => "floor-vertex-stage",
            Floor::Raster => "floor-raster",
            Floor::Unblended => "floor-unblended",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// The floor's pipelines, built on first use, per (floor, projection).
#[derive(Default)]
pub struct FloorPipelines {
    module: OnceLock<api::ShaderModule>,
    pipelines: [OnceLock<api::RenderPipeline>; 6],
}

impl FloorPipelines {
    /// The pipeline of `floor` on pass 2's `layout` (its bind group layout), the
    /// compacted draw's, for this projection and target.
    pub(crate) fn pipeline(
        &self,
        ctx: &GpuDevice,
        layout: &api::PipelineLayout,
        floor: Floor,
        perspective: bool,
        target: TargetFormat,
    ) -> &api::RenderPipeline {
        self.pipelines[floor.index() * 2 + perspective as usize].get_or_init(|| {
            let floor_module = self.module.get_or_init(|| {
                ctx.device
                    .create_shader_module(wgpu::ShaderModuleDescriptor {
                        label: Some("pass2_floor"),
                        source: wgpu::ShaderSource::Wgsl(
                            super::shaders::floor_source(&ctx.shaders().pass2).into(),
                        ),
                    })
            });
            // The floor module holds pass 2's, so `raster_compact_vs` is pass 2's own
            // vertex stage; `floor_fs` takes none of its varyings.
            let vertex_entry = match floor {
                Floor::VertexStage => "raster_compact_vs",
                Floor::Raster | Floor::Unblended => "floor_compact_vs",
            };
            ctx.device
                .create_render_pipeline(&api::RenderPipelineDescriptor {
                    label: Some(floor.name()),
                    layout,
                    module: floor_module,
                    vertex_entry,
                    fragment_entry: "floor_fs",
                    constants: &[
                        ("METHOD", super::layout::METHOD_PARTIAL_PRE as f64),
                        ("PERSPECTIVE", perspective as u32 as f64),
                    ],
                    primitive: super::raster_state::fan_primitive(),
                    target: wgpu::ColorTargetState {
                        format: target.wgpu(),
                        blend: (floor != Floor::Unblended).then(super::raster_state::over_blend),
                        write_mask: wgpu::ColorWrites::ALL,
                    },
                })
        })
    }
}
