//! Every `#[repr(C)]` twin of a WGSL struct, and every constant the host shares with a
//! shader, in one place. Each names its WGSL declaration; the one test below checks
//! every size, member offset and shared constant against naga's reflection of the
//! modules the pipelines compile. The passes (`gpu::pass1`, `pass2`, `compact`, `sort`)
//! and the CPU twin of pass 1 (`cpu::pass1_classify`) take their layouts from here.

use crate::frame::MeshFrame;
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
    /// The eye's (right, up, forward) coordinates in the frame, rounded once from f64:
    /// the orthographic projection subtracts them after its dot products.
    pub eye_view: [f32; 4],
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
        let eye = frame.to_frame_f64(cam.eye);
        let along = |axis: [f64; 3]| (0..3).map(|k| eye[k] * axis[k]).sum::<f64>() as f32;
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
            eye_view: [along(cam.right), along(cam.up), along(cam.forward), 0.0],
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
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

/// The record as the GPU writes it. Keep in sync with `TetRecord` in
/// `shaders/common.wgsl` (48 bytes; `fan` at offset 32 by vec4 alignment). Its f64
/// counterpart, before rounding, is `cpu::pass1_classify::TetRecordF64`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TetRecordGpu {
    pub thick_vertex: [f32; 2],
    pub s_front: f32,
    pub s_back: f32,
    pub thickness: f32,
    pub depth_key: f32,
    pub class_id: u32,
    pub row: u32,
    pub fan: [u32; 4],
}

/// The class of a tet with vertices on both sides of the eye plane (perspective): no
/// fan; pass 2 draws the viewport and clips each fragment's ray (`CLASS_STRADDLE` in
/// shaders/common.wgsl, which says why).
pub const CLASS_STRADDLE: u32 = 5;

/// Parameter block of pass 1 (binding 0, read-only storage). Keep in sync with
/// `Pass1Params` in `shaders/pass1_classify.wgsl` (112 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Pass1Params {
    pub camera: CameraUniform,
    /// Entries of the chunk's visibility order; record i of the output is tet `order[i]`.
    pub count: u32,
    /// The bound page of the tet buffer holds tets `page_first .. page_first + page_len`;
    /// the dispatch classifies the order's tets that lie in it.
    pub page_first: u32,
    pub page_len: u32,
    pub _pad: u32,
}

/// Invocations per workgroup of pass 1's `classify_main`.
pub const PASS1_WORKGROUP_SIZE: u32 = 64;

/// Keep in sync with `CompactParams` in `shaders/pass2_compact.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CompactParams {
    pub count: u32,
    pub frustum: u32,
    pub _pad: [u32; 2],
}

/// Records per workgroup of the compaction's scan (`SCAN_GROUP` in
/// `shaders/pass2_compact.wgsl`).
pub const SCAN_GROUP: u32 = 256;

/// Keep in sync with `CentroidKeyParams` in `shaders/centroid_keys.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CentroidKeyParams {
    pub page_first: u32,
    pub page_len: u32,
    pub perspective: u32,
    pub scale_exp: i32,
    /// `CentroidKey::dir_or_eye`, w unused.
    pub dir_or_eye: [i32; 4],
}

/// Invocations per workgroup of the key pass (`keys_main` in
/// `shaders/centroid_keys.wgsl`).
pub const KEY_WORKGROUP_SIZE: u32 = 256;

/// Keep in sync with `SortParams` in `shaders/radix_sort.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SortParams {
    pub n: u32,
    pub blocks: u32,
    /// Bit offset of this pass's 4-bit digit.
    pub shift: u32,
    /// 0: digit of the key; 1: the value's bit in the mask (a stable partition).
    pub mode: u32,
}

/// Elements per radix workgroup (`BLOCK` in `shaders/radix_sort.wgsl`).
pub const RADIX_BLOCK: u32 = 4096;
/// Bins of one radix digit (`BINS` there): 2^4, a 4-bit digit per pass.
pub const RADIX_BINS: u32 = 16;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::shaders::{self, ShaderSet};
    use std::mem::{offset_of, size_of};

    /// A Rust twin as the test sees it: (WGSL name, size, members in order).
    type Twin = (&'static str, usize, Vec<(&'static str, usize)>);

    /// `twin!(Type as "WgslName" { field, … })`: the size and the offset of every member,
    /// in declaration order, which must be the WGSL struct's member order too.
    macro_rules! twin {
        ($t:ty as $name:literal { $($f:ident),* $(,)? }) => {
            ($name, size_of::<$t>(), vec![$((stringify!($f), offset_of!($t, $f))),*])
        };
    }

    /// (size, members) of the WGSL struct `name` by naga's layouter.
    fn reflect(module: &naga::Module, name: &str) -> (usize, Vec<(String, usize)>) {
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("struct {name} not in the module"));
        match &ty.inner {
            naga::TypeInner::Struct { members, .. } => (
                layouter[handle].size as usize,
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
                    .collect(),
            ),
            other => panic!("{name} is not a struct: {other:?}"),
        }
    }

    /// The value of the WGSL `const name` of a module (a u32 literal).
    fn constant(module: &naga::Module, name: &str) -> u32 {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("const {name} not in the module"));
        match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref other => panic!("const {name} is not a u32 literal: {other:?}"),
        }
    }

    fn workgroup_size(module: &naga::Module, entry: &str) -> [u32; 3] {
        module
            .entry_points
            .iter()
            .find(|e| e.name == entry)
            .unwrap_or_else(|| panic!("no entry point {entry}"))
            .workgroup_size
    }

    /// Every twin of this module against the WGSL it mirrors, in the composed modules
    /// the pipelines compile (so a struct of `common.wgsl` is checked in each pass that
    /// includes it), and every shared constant.
    #[test]
    fn rust_twins_match_naga_reflection() {
        let modules: Vec<(&str, naga::Module)> = ShaderSet::built_in()
            .modules()
            .into_iter()
            .map(|(name, src)| (name, shaders::module(&src).expect(name)))
            .collect();
        let module = |file: &str| {
            &modules
                .iter()
                .find(|(n, _)| *n == file)
                .unwrap_or_else(|| panic!("no module {file}"))
                .1
        };
        let camera =
            twin!(CameraUniform as "Camera" { eye, right, up, forward, viewport, frame, eye_view });
        let record = twin!(TetRecordGpu as "TetRecord" {
            thick_vertex, s_front, s_back, thickness, depth_key, class_id, row, fan
        });
        let twins: Vec<(&str, Twin)> = vec![
            ("pass1_classify.wgsl", camera.clone()),
            ("pass1_classify.wgsl", record.clone()),
            (
                "pass1_classify.wgsl",
                twin!(Pass1Params as "Pass1Params" { camera, count, page_first, page_len, _pad }),
            ),
            ("pass2_raster.wgsl", camera),
            ("pass2_raster.wgsl", record.clone()),
            (
                "pass2_raster.wgsl",
                twin!(Pass2Params as "Pass2Params" {
                    camera, tf_n, tf_s0, tf_s1, psi_n, pre_ns, pre_nl, pre_lmax, tf_nodes_n
                }),
            ),
            (
                "pass2_raster.wgsl",
                twin!(TfNode as "TfNode" { k_tau, s, _pad0, _pad1, _pad2 }),
            ),
            ("pass2_compact.wgsl", record),
            (
                "pass2_compact.wgsl",
                twin!(CompactParams as "CompactParams" { count, frustum, _pad }),
            ),
            (
                "centroid_keys.wgsl",
                twin!(CentroidKeyParams as "CentroidKeyParams" {
                    page_first, page_len, perspective, scale_exp, dir_or_eye
                }),
            ),
            (
                "radix_sort.wgsl",
                twin!(SortParams as "SortParams" { n, blocks, shift, mode }),
            ),
        ];
        for (file, (name, size, members)) in twins {
            let (wgsl_size, wgsl_members) = reflect(module(file), name);
            let rust: Vec<(String, usize)> =
                members.iter().map(|&(n, o)| (n.to_string(), o)).collect();
            assert_eq!(
                (wgsl_size, wgsl_members),
                (size, rust),
                "{name} in {file}: (size, members) WGSL left, Rust right"
            );
        }

        let constants = [
            ("pass1_classify.wgsl", "CLASS_STRADDLE", CLASS_STRADDLE),
            (
                "pass2_raster.wgsl",
                "METHOD_AVERAGE_COLOUR",
                METHOD_AVERAGE_COLOUR,
            ),
            (
                "pass2_raster.wgsl",
                "METHOD_AVERAGE_SCALAR",
                METHOD_AVERAGE_SCALAR,
            ),
            (
                "pass2_raster.wgsl",
                "METHOD_PARTIAL_PRE",
                METHOD_PARTIAL_PRE,
            ),
            (
                "pass2_raster.wgsl",
                "METHOD_PRE_INTEGRATED",
                METHOD_PRE_INTEGRATED,
            ),
            (
                "pass2_raster.wgsl",
                "METHOD_SPLIT_PARTIAL_PRE",
                METHOD_SPLIT_PARTIAL_PRE,
            ),
            ("pass2_compact.wgsl", "SCAN_GROUP", SCAN_GROUP),
            ("radix_sort.wgsl", "BLOCK", RADIX_BLOCK),
            ("radix_sort.wgsl", "BINS", RADIX_BINS),
        ];
        for (file, name, rust) in constants {
            assert_eq!(constant(module(file), name), rust, "{name} in {file}");
        }
        let workgroups = [
            ("pass1_classify.wgsl", "classify_main", PASS1_WORKGROUP_SIZE),
            ("centroid_keys.wgsl", "keys_main", KEY_WORKGROUP_SIZE),
        ];
        for (file, entry, rust) in workgroups {
            assert_eq!(workgroup_size(module(file), entry), [rust, 1, 1], "{entry}");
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
