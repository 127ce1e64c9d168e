// The coverage probe (`gpu::coverage_probe`): triangles given in pixels (x right,
// y down) are handed to the rasterizer exactly as pass 2 hands over its fan vertices
// (`fan_point`: x / half − 1, 1 − y / half), and every covered pixel is written 1.
// The host compares the covered pixels with `raster_rule::CoverageRule`'s prediction.
// Not part of the gate's shader set: `--shaders DIR` and `ptkit mutants` leave it
// alone, since it measures the rasterizer, not ptkit's arithmetic.

struct Probe {
    // Half the viewport, pixels (pass 2's `camera.viewport.xy`).
    half: vec2<f32>,
    pad: vec2<f32>,
}

@group(0) @binding(0) var<storage, read> probe: Probe;
// Three corners per triangle, pixels.
@group(0) @binding(1) var<storage, read> corners: array<vec2<f32>>;

@vertex
fn probe_vs(@builtin(vertex_index) vid: u32) -> @builtin(position) vec4<f32> {
    let xy = corners[vid];
    return vec4<f32>(xy.x / probe.half.x - 1.0, 1.0 - xy.y / probe.half.y, 0.5, 1.0);
}

@fragment
fn probe_fs() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0);
}
