// The rasterizer probe (`gpu::coverage_probe`): triangles given in pixels (x right,
// y down) are handed to the rasterizer exactly as pass 2 hands over its fan vertices
// (`fan_point`: x / half − 1, 1 − y / half), each corner with an attribute interpolated
// as pass 2 interpolates its segment (perspective-correct, w = 1). Every covered pixel
// is written (1, attribute, 0, 1). The host compares the covered pixels with
// `raster_rule::CoverageRule`'s prediction and the attribute with the exact plane's.
// Not part of the gate's shader set: `--shaders DIR` and `ptkit mutants` leave it
// alone, since it measures the rasterizer, not ptkit's arithmetic.

struct Probe {
    // Half the viewport, pixels (pass 2's `camera.viewport.xy`).
    half: vec2<f32>,
    pad: vec2<f32>,
}

struct Corner {
    @builtin(position) position: vec4<f32>,
    @location(0) value: f32,
}

@group(0) @binding(0) var<storage, read> probe: Probe;
// Three corners per triangle: (x, y) in pixels, the attribute, unused.
@group(0) @binding(1) var<storage, read> corners: array<vec4<f32>>;

@vertex
fn probe_vs(@builtin(vertex_index) vid: u32) -> Corner {
    let c = corners[vid];
    var out: Corner;
    out.position = vec4<f32>(c.x / probe.half.x - 1.0, 1.0 - c.y / probe.half.y, 0.5, 1.0);
    out.value = c.z;
    return out;
}

@fragment
fn probe_fs(in: Corner) -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, in.value, 0.0, 1.0);
}
