// The rasterizer's floor under pass 2 (`ptkit bench --floor`), composed after
// pass2_raster.wgsl: the compacted draw's triangles, with a fragment stage that only
// writes a constant through pass 2's blend. Not part of the gate (`--shaders DIR` and
// `ptkit mutants` leave it alone): it measures what the rasterizer itself costs.

struct FloorFragment {
    @builtin(position) position: vec4<f32>,
}

// The fan vertex's position alone: the compacted draw's positions, none of its
// varyings.
@vertex
fn floor_compact_vs(@builtin(vertex_index) vid: u32) -> FloorFragment {
    var out: FloorFragment;
    out.position = compact_draw_vertex(vid).position;
    return out;
}

// A premultiplied constant: every covered pixel blends one fragment per fan triangle
// over it, as pass 2 does, with no integration.
@fragment
fn floor_fs() -> @location(0) vec4<f32> {
    return vec4<f32>(0.00390625);
}
