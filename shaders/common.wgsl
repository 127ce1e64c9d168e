// Shared declarations of ptkit's GPU passes. The Rust side concatenates this file in
// front of each pass's source (WGSL has no #include).
//
// Every struct here has a `#[repr(C)]` bytemuck twin in `src/gpu/layout.rs`, whose naga test checks
// sizes and offsets. Keep both in sync.

// The camera, DESIGN.md "Camera". Rust twin: `ptkit::gpu::layout::CameraUniform`.
// Screen space: x right, y down, pixel centres at +0.5. Positions, `eye` and depths are
// in the mesh frame (`ptkit::gpu::frame`): world = frame · `frame.x`.
struct Camera {
    eye: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    forward: vec4<f32>,
    // x: width / 2, y: height / 2 (pixels), z: pixel scale (pixels per world unit,
    // orthographic; focal length in pixels, perspective), w: 0 orthographic, 1 perspective.
    viewport: vec4<f32>,
    // x: world units per frame unit, a power of two (1 for world coordinates).
    frame: vec4<f32>,
    // The eye's (right, up, forward) coordinates, from the host's f64 (orthographic).
    eye_view: vec4<f32>,
}

// The per-tet record of DESIGN.md "Pass 1". Rust twin: `ptkit::gpu::layout::TetRecordGpu`.
struct TetRecord {
    // Screen position (pixels) of the thick vertex.
    thick_vertex: vec2<f32>,
    // Scalars where the ray through the thick vertex enters and leaves the tet.
    s_front: f32,
    s_back: f32,
    // Length of that ray inside the tet, world units, >= 0.
    thickness: f32,
    // Centroid depth: the visibility-order key (larger is farther).
    depth_key: f32,
    // 0: discarded (degenerate projection; emits no fragments), 1..4: class,
    // CLASS_STRADDLE: the tet straddles the eye plane (perspective only).
    class_id: u32,
    // Row of the 81-row table, 0..80.
    row: u32,
    // Local vertex indices (0..3) of the fan's outer vertices. Triangle i < n_tri is
    // (thick vertex, v[fan[i]], v[fan[(i + 1) % 4]]); outer vertices carry thickness 0
    // and s_front = s_back = their own scalar.
    fan: vec4<u32>,
}

// A tet with vertices on both sides of the eye plane (perspective, the eye inside or
// beside the mesh): its projection is unbounded, so it has no fan. Pass 2 draws it as
// the viewport's two triangles and every fragment clips its own ray at the eye and the
// tet's face planes (`perspective_segment`); a ray that misses the tet gets l = 0 and
// adds exactly nothing. It has no thick ray: `thickness` is 0 and no pass reads it.
// Rust twin: `ptkit::gpu::layout::CLASS_STRADDLE`.
const CLASS_STRADDLE: u32 = 5u;

// Pass 2's draw hints, one word per record, written by pass 1 (`draw_hints`).
// The projected hull winds negatively: pass 2 swaps two corners of every fan triangle
// so that all are wound positively.
const DRAW_HULL_NEGATIVE: u32 = 1u;
// Every fan vertex lies more than a pixel outside one side of the viewport, so the fan
// covers no pixel centre: the frustum cull drops it.
const DRAW_OFF_VIEWPORT: u32 = 2u;

// World point -> (x_px, y_px, depth). Mirrors `ptkit_reference::Camera::project`.
fn project(cam: Camera, p: vec3<f32>) -> vec3<f32> {
    if cam.viewport.w == 0.0 {
        return project_orthographic(cam, p);
    }
    return project_perspective(cam, p);
}

// `project` for a camera known to be orthographic (viewport.w == 0): the same arithmetic.
// The eye's own coordinates are subtracted after the dot products, not the eye from p
// before them: p is O(1) in the mesh frame while an orthographic eye sits outside the
// mesh (twice its radius for a fitted view), and each dot product rounds relative to
// the length of its operand, so this rounds by |p| where p − eye would by |p − eye|:
// 2-6 times less on a fitted view, whatever the zoom (docs/tolerances.md "Arithmetic").
fn project_orthographic(cam: Camera, p: vec3<f32>) -> vec3<f32> {
    let v = view_coordinates(cam, p) - cam.eye_view.xyz;
    let s = cam.viewport.z;
    return vec3<f32>(cam.viewport.x + v.x * s, cam.viewport.y - v.y * s, v.z);
}

// `project` for a camera known to be perspective (viewport.w == 1): the same arithmetic.
fn project_perspective(cam: Camera, p: vec3<f32>) -> vec3<f32> {
    let d = p - cam.eye.xyz;
    let v = view_coordinates(cam, d);
    let s = cam.viewport.z;
    return vec3<f32>(cam.viewport.x + s * v.x / v.z, cam.viewport.y - s * v.y / v.z, scaled_length(d));
}

// (right, up, forward) components of the offset d from the eye.
fn view_coordinates(cam: Camera, d: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(d, cam.right.xyz), dot(d, cam.up.xyz), dot(d, cam.forward.xyz));
}

// |v| without overflow or underflow of the squares: v is scaled by the power of two
// of its largest component first, which rounds nothing, so the result is bit-identical
// to `length(v)` wherever that is finite and normal. Needed where the eye may be far
// from the mesh in frame units (a perspective view of a tiny mesh: fuzz family `scales`).
fn scaled_length(v: vec3<f32>) -> f32 {
    let m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    if m == 0.0 {
        return 0.0;
    }
    let e = frexp(m).exp;
    return ldexp(length(ldexp(v, vec3<i32>(-e))), e);
}
