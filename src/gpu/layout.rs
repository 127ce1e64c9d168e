//! `#[repr(C)]` twins of the WGSL structs the GPU passes read. Each names its WGSL
//! struct; `tests` below checks every size and offset against naga's reflection.

use super::frame::MeshFrame;
use bytemuck::{Pod, Zeroable};
use ptkit_reference::Camera;

/// Keep in sync with `Camera` in `shaders/common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CameraUniform {
    pub eye: [f32; 4],
    pub right: [f32; 4],
    pub up: [f32; 4],
    pub forward: [f32; 4],
    /// (width/2, height/2, pixel scale, 0 orthographic | 1 perspective).
    pub viewport: [f32; 4],
    /// x: world units per frame unit (`MeshFrame::scale`, a power of two).
    pub frame: [f32; 4],
}

fn v4(v: [f64; 3]) -> [f32; 4] {
    [v[0] as f32, v[1] as f32, v[2] as f32, 0.0]
}

impl CameraUniform {
    /// f64 → f32 of the oracle's camera: the same frame and screen mapping, for
    /// vertices uploaded in world coordinates.
    pub fn from_camera(cam: &Camera) -> CameraUniform {
        CameraUniform::in_frame(cam, &MeshFrame::IDENTITY)
    }

    /// The camera for vertices uploaded in `frame` (`GpuMesh::upload`): the eye mapped
    /// like the vertices, the axes unchanged, and the orthographic pixel scale per
    /// frame unit; a perspective focal length in pixels is scale-free.
    pub fn in_frame(cam: &Camera, frame: &MeshFrame) -> CameraUniform {
        let to_frame = frame.to_frame(cam.eye);
        let pixel_scale = if cam.is_orthographic() {
            cam.pixel_scale() * frame.scale
        } else {
            cam.pixel_scale()
        };
        CameraUniform {
            eye: [to_frame[0], to_frame[1], to_frame[2], 0.0],
            right: v4(cam.right),
            up: v4(cam.up),
            forward: v4(cam.forward),
            viewport: [
                (0.5 * cam.width as f64) as f32,
                (0.5 * cam.height as f64) as f32,
                pixel_scale as f32,
                if cam.is_orthographic() { 0.0 } else { 1.0 },
            ],
            frame: [frame.scale as f32, 0.0, 0.0, 0.0],
        }
    }
}

/// Integration method ids shared with `shaders/pass2_raster.wgsl` (`METHOD_*`, the
/// values of its `METHOD` override constant).
pub const METHOD_AVERAGE_COLOUR: u32 = 0;
pub const METHOD_AVERAGE_SCALAR: u32 = 1;
pub const METHOD_PARTIAL_PRE: u32 = 2;
pub const METHOD_PRE_INTEGRATED: u32 = 3;
pub const METHOD_SPLIT_PARTIAL_PRE: u32 = 4;

/// Keep in sync with `Pass2Params` in `shaders/pass2_raster.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Pass2Params {
    pub camera: CameraUniform,
    /// Texels of the 1-D TF table.
    pub tf_n: u32,
    /// TF domain: texel 0 sits at `tf_s0`, texel `tf_n − 1` at `tf_s1`.
    pub tf_s0: f32,
    pub tf_s1: f32,
    /// Ψ table side (nodes γ_i = i/(N−1) per axis).
    pub psi_n: u32,
    /// Pre-integration table: scalar nodes per axis, thickness nodes, thickness range.
    pub pre_ns: u32,
    pub pre_nl: u32,
    pub pre_lmax: f32,
    /// Control points in the TF node buffer (split-partial-pre; 0 for the other
    /// methods). (The method is each pass-2 pipeline's `METHOD` override constant, not
    /// a field.)
    pub tf_nodes_n: u32,
}

/// One TF control point as split-partial-pre reads it. Keep in sync with `TfNode` in
/// `shaders/pass2_raster.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TfNode {
    /// (k, τ) at the node, rounded to f32 like a table texel.
    pub k_tau: [f32; 4],
    pub s: f32,
    pub _pad: [u32; 3],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::shaders;
    use crate::table_path::{Pass1Params, TetRecordGpu};
    use std::mem::{offset_of, size_of};

    /// (size, member offsets) of a named struct in a validated module.
    fn reflect(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("struct {name} not in module"));
        match &ty.inner {
            naga::TypeInner::Struct { members, .. } => (
                layouter[handle].size,
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
            ),
            other => panic!("{name} is not a struct: {other:?}"),
        }
    }

    fn validated(src: &str, what: &str) -> naga::Module {
        let module = naga::front::wgsl::parse_str(src)
            .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(src)));
        module
    }

    #[test]
    fn every_shader_parses_and_validates() {
        for (what, src) in shaders::all_sources() {
            validated(&src, what);
        }
    }

    #[test]
    fn rust_twins_match_naga_reflection() {
        let pass2 = validated(&shaders::pass2_source(), "pass2");
        let (size, members) = reflect(&pass2, "Camera");
        assert_eq!(size as usize, size_of::<CameraUniform>());
        let expect = [
            ("eye", offset_of!(CameraUniform, eye)),
            ("right", offset_of!(CameraUniform, right)),
            ("up", offset_of!(CameraUniform, up)),
            ("forward", offset_of!(CameraUniform, forward)),
            ("viewport", offset_of!(CameraUniform, viewport)),
            ("frame", offset_of!(CameraUniform, frame)),
        ];
        for ((n, o), (en, eo)) in members.iter().zip(expect) {
            assert_eq!((n.as_str(), *o as usize), (en, eo));
        }

        let (size, members) = reflect(&pass2, "Pass2Params");
        assert_eq!(size as usize, size_of::<Pass2Params>());
        let expect = [
            ("camera", offset_of!(Pass2Params, camera)),
            ("tf_n", offset_of!(Pass2Params, tf_n)),
            ("tf_s0", offset_of!(Pass2Params, tf_s0)),
            ("tf_s1", offset_of!(Pass2Params, tf_s1)),
            ("psi_n", offset_of!(Pass2Params, psi_n)),
            ("pre_ns", offset_of!(Pass2Params, pre_ns)),
            ("pre_nl", offset_of!(Pass2Params, pre_nl)),
            ("pre_lmax", offset_of!(Pass2Params, pre_lmax)),
            ("tf_nodes_n", offset_of!(Pass2Params, tf_nodes_n)),
        ];
        assert_eq!(members.len(), expect.len());
        for ((n, o), (en, eo)) in members.iter().zip(expect) {
            assert_eq!((n.as_str(), *o as usize), (en, eo));
        }

        let (size, members) = reflect(&pass2, "TfNode");
        assert_eq!(size as usize, size_of::<TfNode>());
        assert_eq!(
            (members[0].1 as usize, members[1].1 as usize),
            (offset_of!(TfNode, k_tau), offset_of!(TfNode, s))
        );

        // The record pass 2 reads is 48 bytes, as pass 1 writes it.
        let (size, members) = reflect(&pass2, "TetRecord");
        assert_eq!(size, 48);
        assert_eq!(members.last().map(|m| m.1), Some(32));

        let pass1 = validated(&shaders::pass1_source(), "pass1");
        let (size, members) = reflect(&pass1, "Pass1Params");
        assert_eq!(size as usize, size_of::<Pass1Params>());
        assert_eq!(members[1].1 as usize, offset_of!(Pass1Params, count));
        assert_eq!(members[2].1 as usize, offset_of!(Pass1Params, page_first));
        assert_eq!(members[3].1 as usize, offset_of!(Pass1Params, page_len));
        let (size, members) = reflect(&pass1, "TetRecord");
        assert_eq!(size as usize, size_of::<TetRecordGpu>());
        let expect = [
            ("thick_vertex", offset_of!(TetRecordGpu, thick_vertex)),
            ("s_front", offset_of!(TetRecordGpu, s_front)),
            ("s_back", offset_of!(TetRecordGpu, s_back)),
            ("thickness", offset_of!(TetRecordGpu, thickness)),
            ("depth_key", offset_of!(TetRecordGpu, depth_key)),
            ("class_id", offset_of!(TetRecordGpu, class_id)),
            ("row", offset_of!(TetRecordGpu, row)),
            ("fan", offset_of!(TetRecordGpu, fan)),
        ];
        for ((n, o), (en, eo)) in members.iter().zip(expect) {
            assert_eq!((n.as_str(), *o as usize), (en, eo));
        }
    }

    #[test]
    fn camera_uniform_is_the_f32_camera() {
        let cam = Camera::look_at(
            [0.0, 0.0, 10.0],
            [0.0; 3],
            [0.0, 1.0, 0.0],
            100,
            50,
            ptkit_reference::Projection::Orthographic { half_height: 1.0 },
        );
        let u = CameraUniform::from_camera(&cam);
        assert_eq!(u.viewport, [50.0, 25.0, 25.0, 0.0]);
        assert_eq!(u.forward, [0.0, 0.0, -1.0, 0.0]);
    }
}
