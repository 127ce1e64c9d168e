// Pass 1 (compute): per tet, project, classify with the 81-row table, and compute the
// thick vertex, thickness, front and back scalars and depth key (DESIGN.md "Pass 1").
// Concatenated after common.wgsl (`ptkit::gpu::shaders::pass1_source`). CPU twin, with the
// same names and the derivation of every step: `src/cpu/pass1_classify.rs`.

// Rust twin: `ptkit::gpu::layout::Pass1Params` (112 bytes).
struct Pass1Params {
    camera: Camera,
    // Entries of this chunk's `order`; records[i] is tet order[i].
    count: u32,
    // The bound page of the resident tet buffer holds tets page_first ..
    // page_first + page_len (one binding may not hold a whole large mesh); a dispatch
    // classifies the chunk's tets that lie in it, one dispatch per page.
    page_first: u32,
    page_len: u32,
    _pad: u32,
}

@group(0) @binding(0) var<storage, read> params: Pass1Params;
// x, y, z, scalar.
@group(0) @binding(1) var<storage, read> vertices: array<vec4<f32>>;
// One page of the resident tets (vertex ids).
@group(0) @binding(2) var<storage, read> tets: array<vec4<u32>>;
// `ptkit::table::packed_classification_table()`: row r of the 81-row table in one word
// (`TableRow::packed`): order[k] in bits 2k..2k+2, class_id from bit 8.
@group(0) @binding(3) var<storage, read> table: array<u32, 81>;
// This chunk's tet ids, in visibility order.
@group(0) @binding(4) var<storage, read> order: array<u32>;
@group(0) @binding(5) var<storage, read_write> records: array<TetRecord>;
// The chunk's tets in record order (chunk_tets[i] = tets of order[i]): pass 2 pulls
// its fan vertices through them.
@group(0) @binding(6) var<storage, read_write> chunk_tets: array<vec4<u32>>;
// Pass 2's draw hints per record (`DRAW_*` in common.wgsl), decided here where the
// projected vertices are at hand: projecting all four vertices again in pass 2's
// compaction costs as much as pass 1 (docs/performance.md "Lavapipe's costs and what they shaped").
@group(0) @binding(7) var<storage, read_write> draw_flags: array<u32>;

// The result of `classify`: the record and its draw hints.
struct Classified {
    record: TetRecord,
    draw_flags: u32,
}

fn cross2(a: vec2<f32>, b: vec2<f32>) -> f32 {
    return a.x * b.y - a.y * b.x;
}

// Element k (0..3) of four values, by selects. Indexing a function-local array with a
// per-tet value makes SIMD implementations (llvmpipe) spill it to per-lane scratch memory:
// pass 1 takes 11 % longer that way (docs/performance.md "Lavapipe's costs and what they shaped").
fn pick1(a: vec4<f32>, k: u32) -> f32 {
    return select(select(a.x, a.y, k == 1u), select(a.z, a.w, k == 3u), k >= 2u);
}

fn pick2(a: array<vec2<f32>, 4>, k: u32) -> vec2<f32> {
    return select(select(a[0], a[1], k == 1u), select(a[2], a[3], k == 3u), k >= 2u);
}

fn pick4(a: array<vec4<f32>, 4>, k: u32) -> vec4<f32> {
    return select(select(a[0], a[1], k == 1u), select(a[2], a[3], k == 3u), k >= 2u);
}

// tᵢ = sign(cᵢ) + 1; sign(0) = 0.
fn table_row(c: vec4<f32>) -> u32 {
    let t = vec4<u32>(sign(c) + vec4<f32>(1.0));
    return 27u * t.x + 9u * t.y + 3u * t.z + t.w;
}

// Screen parameter along a'b' -> parameter along the 3-D segment ab (view depths fa, fb).
fn segment_parameter(u: f32, fa: f32, fb: f32, orthographic: bool) -> f32 {
    if orthographic {
        return u;
    }
    return u * fa / ((1.0 - u) * fb + u * fa);
}

fn fan(class_id: u32, o: vec4<u32>) -> vec4<u32> {
    switch class_id {
        case 1u: { return vec4<u32>(o.x, o.y, o.w, o.x); }
        case 2u: { return o; }
        case 3u: { return vec4<u32>(o.x, o.w, o.z, o.z); }
        case 4u: { return vec4<u32>(o.z, o.w, o.w, o.w); }
        default: { return vec4<u32>(0u); }
    }
}

fn view_depth(cam: Camera, p: vec3<f32>) -> f32 {
    return dot(p - cam.eye.xyz, cam.forward.xyz);
}

// Pass 2's draw hints of a classified tet: `q` its projected vertices (pixels) and
// `thick` its thick vertex, both at the same power-of-two scale (which changes no sign
// or comparison with zero); `e` that scale's exponent.
fn draw_hints(cam: Camera, rec: TetRecord, q: array<vec2<f32>, 4>, thick: vec2<f32>, e: i32) -> u32 {
    // Winding of the hull: its first three fan vertices are distinct hull corners in
    // cycle order for classes 1-3; class 4's single triangle has the thick vertex as one.
    let a = pick2(q, rec.fan.x);
    let b = pick2(q, rec.fan.y);
    var c = thick;
    if rec.class_id != 4u {
        c = pick2(q, rec.fan.z);
    }
    var flags = select(0u, DRAW_HULL_NEGATIVE, cross2(b - a, c - a) < 0.0);
    // Off the viewport, in unscaled pixels; NaN coordinates never cull.
    let s = vec2<i32>(e);
    var lo = ldexp(thick, s);
    var hi = lo;
    var finite = all(lo == lo);
    for (var k = 0u; k < 4u; k++) {
        let p = ldexp(q[k], s);
        finite = finite && all(p == p);
        lo = min(lo, p);
        hi = max(hi, p);
    }
    let size = 2.0 * cam.viewport.xy;
    let outside = any(hi < vec2<f32>(-1.0)) || any(lo > size + vec2<f32>(1.0));
    if finite && outside {
        flags |= DRAW_OFF_VIEWPORT;
    }
    return flags;
}

// `pv[i]` = (x, y, z, scalar) of local vertex i.
fn classify(cam: Camera, pv: array<vec4<f32>, 4>) -> Classified {
    let orthographic = cam.viewport.w == 0.0;
    var q: array<vec2<f32>, 4>;
    var f: array<f32, 4>;
    var behind_eye = false;
    var before_eye = false;
    for (var i = 0u; i < 4u; i++) {
        q[i] = project(cam, pv[i].xyz).xy;
        f[i] = view_depth(cam, pv[i].xyz);
        behind_eye = behind_eye || (!orthographic && f[i] <= 0.0);
        before_eye = before_eye || f[i] > 0.0;
    }
    // The tests and the crossing parameters are ratios of screen-space products, so a
    // power of two common to the four points changes none of them. It keeps the products
    // finite when a projection is ~10^19 px wide (a huge tet seen close: fuzz family
    // `scales`), where M^2 would overflow f32: q is held at 2^-e scale with the largest
    // |coordinate| below 2^61 (differences < 2^62, products < 2^125). e = 0, and nothing
    // changes, for every projection narrower than 2^60 px.
    let m = max(max(abs(q[0]), abs(q[1])), max(abs(q[2]), abs(q[3])));
    let e = max(frexp(max(m.x, m.y)).exp - 61, 0);
    for (var i = 0u; i < 4u; i++) {
        q[i] = ldexp(q[i], vec2<i32>(-e));
    }
    let centroid = 0.25 * (pv[0].xyz + pv[1].xyz + pv[2].xyz + pv[3].xyz);
    // World units: scaling by the frame's power of two rounds nothing.
    let depth_key = project(cam, centroid).z * cam.frame.x;
    let c = vec4<f32>(
        cross2(q[1] - q[0], q[2] - q[0]),
        cross2(q[1] - q[0], q[3] - q[0]),
        cross2(q[2] - q[0], q[3] - q[0]),
        cross2(q[2] - q[1], q[3] - q[1]),
    );
    let row = table_row(c);
    let packed = table[row];
    // Basis-graph order of the local vertices.
    let o = (vec4<u32>(packed) >> vec4<u32>(0u, 2u, 4u, 6u)) & vec4<u32>(3u);
    let class_id = packed >> 8u;
    var rec: TetRecord;
    rec.thick_vertex = ldexp(q[0], vec2<i32>(e));
    rec.s_front = pv[0].w;
    rec.s_back = pv[0].w;
    rec.thickness = 0.0;
    rec.depth_key = depth_key;
    rec.class_id = 0u;
    rec.row = row;
    rec.fan = vec4<u32>(0u);
    if behind_eye && before_eye {
        rec.class_id = CLASS_STRADDLE;
        // No thick ray, so thickness stays 0: every fragment clips its own.
        // No thick vertex: vertex 0's projection may be at infinity (on the eye plane).
        rec.thick_vertex = vec2<f32>(0.0);
        return Classified(rec, 0u);
    }
    if behind_eye {
        // Wholly behind the eye: discarded. No thick vertex, as for a straddler: a
        // vertex on the eye plane projects to infinity.
        rec.thick_vertex = vec2<f32>(0.0);
        return Classified(rec, 0u);
    }
    if class_id == 0u {
        return Classified(rec, 0u);
    }
    // Reorder into basis-graph order.
    let v = array<vec2<f32>, 4>(pick2(q, o.x), pick2(q, o.y), pick2(q, o.z), pick2(q, o.w));
    let p = array<vec4<f32>, 4>(pick4(pv, o.x), pick4(pv, o.y), pick4(pv, o.z), pick4(pv, o.w));
    let pw = array<vec3<f32>, 4>(p[0].xyz, p[1].xyz, p[2].xyz, p[3].xyz);
    let sv = vec4<f32>(p[0].w, p[1].w, p[2].w, p[3].w);
    let f4 = vec4<f32>(f[0], f[1], f[2], f[3]);
    let fv = vec4<f32>(pick1(f4, o.x), pick1(f4, o.y), pick1(f4, o.z), pick1(f4, o.w));
    let d02 = v[2] - v[0];
    let d13 = v[3] - v[1];
    let w = v[1] - v[0];
    // Crossing parameters: v0' + u d02 = v1' + t d13.
    var u = 0.0;
    var t = 0.0;
    if class_id <= 2u {
        let den = cross2(d02, d13);
        if den == 0.0 {
            return Classified(rec, 0u);
        }
        u = cross2(w, d13) / den;
        t = cross2(w, d02) / den;
    } else if class_id == 3u {
        u = dot(w, d02) / dot(d02, d02);
    }
    // End of the thick ray on the 3-D edge 13.
    let lt = segment_parameter(t, fv.y, fv.w, orthographic);
    let p13 = mix(pw[1], pw[3], lt);
    let s13 = mix(sv.y, sv.w, lt);
    var near: vec3<f32>;
    var far: vec3<f32>;
    var s_near: f32;
    var s_far: f32;
    if u > 1.0 {
        // Class 1: thick vertex v2'; far end on face (v0, v1, v3) at 1/u from v0.
        let f13 = mix(fv.y, fv.w, lt);
        let l = segment_parameter(1.0 / u, fv.x, f13, orthographic);
        rec.thick_vertex = ldexp(v[2], vec2<i32>(e));
        near = pw[2];
        s_near = sv.z;
        far = mix(pw[0], p13, l);
        s_far = mix(sv.x, s13, l);
    } else {
        let lu = segment_parameter(u, fv.x, fv.z, orthographic);
        if class_id == 3u {
            rec.thick_vertex = ldexp(v[1], vec2<i32>(e));
        } else if class_id == 4u {
            rec.thick_vertex = ldexp(v[0], vec2<i32>(e));
        } else {
            rec.thick_vertex = ldexp(v[0] + u * d02, vec2<i32>(e));
        }
        near = mix(pw[0], pw[2], lu);
        s_near = mix(sv.x, sv.z, lu);
        far = p13;
        s_far = s13;
    }
    rec.thickness = distance(near, far) * cam.frame.x;
    if project(cam, near).z <= project(cam, far).z {
        rec.s_front = s_near;
        rec.s_back = s_far;
    } else {
        rec.s_front = s_far;
        rec.s_back = s_near;
    }
    rec.class_id = class_id;
    rec.fan = fan(class_id, o);
    let thick = ldexp(rec.thick_vertex, vec2<i32>(-e));
    return Classified(rec, draw_hints(cam, rec, q, thick, e));
}

// One invocation per entry of the chunk's order. Dispatch (ceil(count / 64), 1, 1), or
// for more than 65535 * 64 tets a 2-D grid (x, y): invocation i = gid.x + gid.y *
// (64 * num_workgroups.x). Tets outside the bound page are left to that page's dispatch.
@compute @workgroup_size(64)
fn classify_main(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = gid.x + gid.y * (64u * groups.x);
    if i >= params.count {
        return;
    }
    let t = order[i];
    if t < params.page_first || t - params.page_first >= params.page_len {
        return;
    }
    let tet = tets[t - params.page_first];
    chunk_tets[i] = tet;
    let pv = array<vec4<f32>, 4>(
        vertices[tet.x],
        vertices[tet.y],
        vertices[tet.z],
        vertices[tet.w],
    );
    let classified = classify(params.camera, pv);
    records[i] = classified.record;
    draw_flags[i] = classified.draw_flags;
}
