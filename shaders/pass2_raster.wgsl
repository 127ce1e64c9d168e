// Pass 2 of the seed: each tet's record becomes its triangle fan (vertex pulling, no
// vertex buffers) and every fragment integrates its ray segment (l, s_front, s_back).
// Prepended: common.wgsl. Rust twin of Pass2Params: `ptkit::gpu::layout::Pass2Params`.
//
// Two draws of the same fans (docs/gpu.md "Pass 2"):
// * compacted (`raster_compact_vs`, the default): an indexed draw. Record r owns the
//   five vertex ids 5r..5r+4: 5r is its thick vertex, 5r+1+j the outer vertex in fan
//   slot j. `pass2_compact.wgsl` writes, in visibility order, three indices per
//   triangle a tet needs, wound positively, and the draw's index count (indirect
//   draw). A fan's triangles share their vertices, so each is shaded once, not once
//   per triangle (lavapipe runs the vertex stage on one thread);
// * full (`raster_vs`): 12 vertices per instance, one instance per record; triangles
//   past the class's count, and every triangle of a discarded tet, are moved outside
//   the clip volume so they produce no fragments.
// Triangle tri of a fan is (thick vertex, v[fan[tri]], v[fan[(tri + 1) % 4]]). Both
// emit the same triangles in the same order, so they blend to bit-identical images.
// Perspective views recompute the segment per fragment (`perspective_segment`).

struct Pass2Params {
    camera: Camera,
    tf_n: u32,
    tf_s0: f32,
    tf_s1: f32,
    psi_n: u32,
    pre_ns: u32,
    pre_nl: u32,
    pre_lmax: f32,
    // Control points in `tf_nodes` (split-partial-pre; 0 for the other methods).
    tf_nodes_n: u32,
}

const METHOD_AVERAGE_COLOUR: u32 = 0u;
const METHOD_AVERAGE_SCALAR: u32 = 1u;
const METHOD_PARTIAL_PRE: u32 = 2u;
const METHOD_PRE_INTEGRATED: u32 = 3u;
const METHOD_SPLIT_PARTIAL_PRE: u32 = 4u;

// Both stages are specialised per pipeline (`Renderer::pipeline`): with the method and
// the projection as runtime values, a SIMD rasterizer such as llvmpipe runs every arm of
// the method switch and the perspective clip for every fragment, and both projections
// for every vertex, under masks (pass 2 of a 1 M-tet mesh on llvmpipe: 3.0 s instead of
// 1.6-1.9 s, docs/performance.md). The compaction's compute pipelines, built from the
// same source, use neither constant.
override METHOD: u32 = METHOD_PARTIAL_PRE;
override PERSPECTIVE: bool = false;

@group(0) @binding(0) var<storage, read> params: Pass2Params;
@group(0) @binding(1) var<storage, read> vertices: array<vec4<f32>>;
// The chunk's tets in record order: records[i] belongs to tets[i].
@group(0) @binding(2) var<storage, read> tets: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read> records: array<TetRecord>;
// The TF table: texel i = (k, tau) at scalar tf_s0 + (tf_s1 - tf_s0) * i / (tf_n - 1).
// A texture read with textureLoad, not a storage buffer: llvmpipe gathers texels as
// vectors but loads storage data one component and lane at a time.
@group(0) @binding(4) var tf_table: texture_1d<f32>;
// Psi table, psi_n x psi_n, x = i_f, y = i_b, nodes gamma_i = i / (psi_n - 1), gamma = D / (D + 1).
@group(0) @binding(5) var psi_table: texture_2d<f32>;
// Pre-integration table (C, alpha), x = s_front node, y = s_back node, z = thickness node.
@group(0) @binding(6) var preint_table: texture_3d<f32>;
// Pass 1's draw hints per record (`DRAW_*`).
@group(0) @binding(7) var<storage, read> draw_flags: array<u32>;

// One control point of the TF as the user gave it. Rust twin: `ptkit::gpu::layout::TfNode`.
struct TfNode {
    // (k, tau) at the node, as a table texel.
    k_tau: vec4<f32>,
    s: f32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}
// The TF's control points, increasing s (split-partial-pre): params.tf_nodes_n of them.
@group(0) @binding(8) var<storage, read> tf_nodes: array<TfNode>;

struct Fragment {
    @builtin(position) position: vec4<f32>,
    // (s_front, s_back, thickness): screen-space linear, exact for orthographic views.
    // Interpolated perspective-correctly, which with w = 1 at every vertex is the same
    // screen-linear arithmetic: lavapipe interpolates `linear` (noperspective) varyings
    // wrongly on triangles it clips at the viewport (a fan whose thick vertex lies a few
    // pixels off the image: thickness 17 % off, docs/tolerances.md "Fans across the
    // viewport's edge").
    @location(0) @interpolate(perspective) segment: vec3<f32>,
    // The record, for perspective views' per-fragment segment. Every flat varying
    // here is the same at the three corners of any triangle that has fragments (a
    // triangle is one tet's), so `either` (which WebGPU's compatibility mode requires:
    // OpenGL ES takes the last vertex's) reads what `first` would.
    @location(1) @interpolate(flat, either) record: u32,
    // The record's thickness, the bound of every ray through the tet (`raster_fs`): a
    // flat varying, set up once per triangle, not a storage load per fragment.
    @location(2) @interpolate(flat, either) thickness: f32,
}

// `Fragment` with the tet's TF-node range, for split-partial-pre's own entry points
// (`raster_split_vs`, `raster_split_compact_vs`, `raster_split_fs`): the other methods'
// pipelines keep their interface, so their code and images do not change.
struct SplitFragment {
    @builtin(position) position: vec4<f32>,
    @location(0) @interpolate(perspective) segment: vec3<f32>,
    @location(1) @interpolate(flat, either) record: u32,
    @location(2) @interpolate(flat, either) thickness: f32,
    // [first, end): the nodes strictly inside the tet's scalar range (`tet_node_range`),
    // the bound of the fragment's split loop.
    @location(3) @interpolate(flat, either) nodes: vec2<u32>,
}

fn fan_size(class_id: u32) -> u32 {
    switch class_id {
        case 1u: { return 3u; }
        case 2u: { return 4u; }
        case 3u: { return 2u; }
        case 4u: { return 1u; }
        case CLASS_STRADDLE: { return 2u; }
        default: { return 0u; }
    }
}

@vertex
fn raster_vs(@builtin(vertex_index) vid: u32, @builtin(instance_index) iid: u32) -> Fragment {
    return full_draw_vertex(vid, iid);
}

@vertex
fn raster_compact_vs(@builtin(vertex_index) vid: u32) -> Fragment {
    return compact_draw_vertex(vid);
}

// `raster_vs` (an entry point cannot be called: `raster_split_vs` calls this).
fn full_draw_vertex(vid: u32, iid: u32) -> Fragment {
    let rec = records[iid];
    let tri = vid / 3u;
    let corner = vid % 3u;
    if tri >= fan_size(rec.class_id) {
        var out: Fragment;
        out.record = iid;
        out.position = vec4<f32>(-2.0, -2.0, 0.5, 1.0);
        out.segment = vec3<f32>(0.0);
        out.thickness = 0.0;
        return out;
    }
    let negative = (draw_flags[iid] & DRAW_HULL_NEGATIVE) != 0u;
    return fan_vertex(iid, tri, corner, corner != 0u && negative);
}

// `raster_compact_vs`.
fn compact_draw_vertex(vid: u32) -> Fragment {
    let k = vid % 5u;
    return fan_point(vid / 5u, k == 0u, k - 1u);
}

@vertex
fn raster_split_vs(@builtin(vertex_index) vid: u32, @builtin(instance_index) iid: u32) -> SplitFragment {
    return with_node_range(full_draw_vertex(vid, iid));
}

@vertex
fn raster_split_compact_vs(@builtin(vertex_index) vid: u32) -> SplitFragment {
    return with_node_range(compact_draw_vertex(vid));
}

fn with_node_range(f: Fragment) -> SplitFragment {
    var out: SplitFragment;
    out.position = f.position;
    out.segment = f.segment;
    out.record = f.record;
    out.thickness = f.thickness;
    out.nodes = tet_node_range(f.record);
    return out;
}

// Partition point of the control points: the number with s <= x (`or_equal`) or s < x.
fn nodes_before(x: f32, or_equal: bool) -> u32 {
    var lo = 0u;
    var hi = params.tf_nodes_n;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        let s = tf_nodes[mid].s;
        if s < x || (or_equal && s == x) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return lo;
}

// The nodes strictly inside the scalar range of the tet of record `iid` (its four
// vertex scalars): every ray segment through the tet has its scalars in that range, so
// its split points are among these. Two binary searches per fan vertex; the fragment
// loop then visits only this range.
fn tet_node_range(iid: u32) -> vec2<u32> {
    let t = tets[iid];
    let s0 = vertices[t.x].w;
    let s1 = vertices[t.y].w;
    let s2 = vertices[t.z].w;
    let s3 = vertices[t.w].w;
    let lo = min(min(s0, s1), min(s2, s3));
    let hi = max(max(s0, s1), max(s2, s3));
    return vec2<u32>(nodes_before(lo, true), nodes_before(hi, false));
}

// Corner `corner` of fan triangle `tri` of record `iid`; `negative`: the tet's
// projected hull winds negatively (`DRAW_HULL_NEGATIVE`).
fn fan_vertex(iid: u32, tri: u32, corner: u32, negative: bool) -> Fragment {
    // Every fan triangle is emitted with the winding of the tet's projected hull made
    // positive, so the pipeline can cull back faces: a sliver triangle that the
    // rasterizer's sub-pixel snapping turns inside out would otherwise cover its
    // neighbour's pixels a second time (seen on near-class-3 tets of grid meshes).
    var k = corner;
    if corner != 0u && negative {
        k = 3u - corner;
    }
    return fan_point(iid, k == 0u, select((tri + 1u) % 4u, tri, k == 1u));
}

// The thick vertex of record `iid`, or the outer vertex in its fan slot `slot`.
// Reads only the record's fields it needs: lavapipe loads storage data one component
// at a time, and a whole record is twelve.
fn fan_point(iid: u32, thick: bool, slot: u32) -> Fragment {
    var out: Fragment;
    out.record = iid;
    out.thickness = records[iid].thickness;
    var xy: vec2<f32>;
    if PERSPECTIVE && records[iid].class_id == CLASS_STRADDLE {
        // The corners (x0, y0), (x1, y0), (x1, y1), (x0, y1) of the tet's screen
        // rectangle: the thick slot is the first, fan slot k the (k + 1)-th, so the two
        // triangles wind positively.
        let c = select(slot + 1u, 0u, thick);
        let r = straddle_rect(iid);
        xy = vec2<f32>(select(r.x, r.z, c == 1u || c == 2u), select(r.y, r.w, c >= 2u));
        out.segment = vec3<f32>(0.0);
    } else if thick {
        xy = records[iid].thick_vertex;
        out.segment = vec3<f32>(records[iid].s_front, records[iid].s_back, out.thickness);
    } else {
        let v = vertices[tets[iid][records[iid].fan[slot]]];
        // The same projection arithmetic as pass 1 on the same data: edges shared by
        // neighbouring tets get bit-identical end points, so the fans tile without
        // cracks. Specialised (`PERSPECTIVE`): llvmpipe would run both arms of
        // `project` for every vertex.
        if PERSPECTIVE {
            xy = project_perspective(params.camera, v.xyz).xy;
        } else {
            xy = project_orthographic(params.camera, v.xyz).xy;
        }
        out.segment = vec3<f32>(v.w, v.w, 0.0);
    }
    let half = params.camera.viewport.xy;
    out.position = vec4<f32>(xy.x / half.x - 1.0, 1.0 - xy.y / half.y, 0.5, 1.0);
    return out;
}

// The rectangle (x0, y0, x1, y1), in pixels and inside the viewport, that holds the
// projection of straddler `iid`'s part in front of the eye. That part is the hull of
// its front vertices and of the points q where its edges cross the eye plane. Near q
// the projection runs off to infinity along q's offset from the view axis, so a
// crossing with q.x >= 0 opens the rectangle to the viewport's right side, and so on;
// a side no crossing opens is bounded by the front vertices' projections (a front
// point's x - c is then a weighted mean of theirs, the weights its barycentric
// coordinates times the depths). The rectangle only has to hold every pixel whose ray
// meets the tet, since each fragment clips its own ray: so a slack on the crossings'
// signs and a pixel of padding, both far above the f32 rounding. The whole viewport,
// which the straddlers drew before, cost a full-screen quad per tet across the eye
// plane: most of them lie off to the side, and their rectangles are small or empty.
fn straddle_rect(iid: u32) -> vec4<f32> {
    let cam = params.camera;
    let size = 2.0 * cam.viewport.xy;
    let t = tets[iid];
    let ids = array<u32, 4>(t.x, t.y, t.z, t.w);
    var v: array<vec3<f32>, 4>;
    for (var i = 0u; i < 4u; i++) {
        v[i] = view_coordinates(cam, vertices[ids[i]].xyz - cam.eye.xyz);
    }
    var lo = size;
    var hi = vec2<f32>(0.0);
    for (var i = 0u; i < 4u; i++) {
        let front = v[i].z > 0.0;
        if front {
            let p = cam.viewport.xy + cam.viewport.z * vec2<f32>(v[i].x, -v[i].y) / v[i].z;
            lo = min(lo, p);
            hi = max(hi, p);
        }
        for (var j = i + 1u; j < 4u; j++) {
            if front != (v[j].z > 0.0) {
                let q = mix(v[i].xy, v[j].xy, v[i].z / (v[i].z - v[j].z));
                let slack = (abs(v[i].xy) + abs(v[j].xy)) / 4096.0;
                // Screen x grows with q.x, screen y with -q.y.
                if q.x >= -slack.x {
                    hi.x = size.x;
                }
                if q.x <= slack.x {
                    lo.x = 0.0;
                }
                if q.y >= -slack.y {
                    lo.y = 0.0;
                }
                if q.y <= slack.y {
                    hi.y = size.y;
                }
            }
        }
    }
    lo = max(lo - 1.0, vec2<f32>(0.0));
    hi = max(min(hi + 1.0, size), lo);
    return vec4<f32>(lo, hi);
}

// (k, tau) at scalar s: linear between texels, clamped to the domain.
fn tf_at(s: f32) -> vec4<f32> {
    let n = params.tf_n;
    var u = 0.0;
    if params.tf_s1 > params.tf_s0 {
        u = clamp((s - params.tf_s0) / (params.tf_s1 - params.tf_s0), 0.0, 1.0) * f32(n - 1u);
    }
    let i = min(u32(floor(u)), n - 2u);
    let lo = textureLoad(tf_table, i32(i), 0);
    let hi = textureLoad(tf_table, i32(i) + 1, 0);
    return mix(lo, hi, u - f32(i));
}

// 1 - e^{-x} without the cancellation of the direct form for small x.
fn one_minus_exp_neg(x: f32) -> f32 {
    if x < 1.0e-3 {
        return x * (1.0 - x * (0.5 - x * (1.0 / 6.0)));
    }
    return 1.0 - exp(-x);
}

// Manual bilinear in f32 (a filtering sampler's weights have ~8 bits).
fn psi_lookup(d_f: f32, d_b: f32) -> f32 {
    let n = params.psi_n;
    let last = f32(n - 1u);
    let uf = clamp(d_f / (d_f + 1.0), 0.0, 1.0) * last;
    let ub = clamp(d_b / (d_b + 1.0), 0.0, 1.0) * last;
    let i = min(u32(floor(uf)), n - 2u);
    let j = min(u32(floor(ub)), n - 2u);
    let wf = uf - f32(i);
    let wb = ub - f32(j);
    let ii = i32(i);
    let jj = i32(j);
    let p00 = textureLoad(psi_table, vec2<i32>(ii, jj), 0).x;
    let p10 = textureLoad(psi_table, vec2<i32>(ii + 1, jj), 0).x;
    let p01 = textureLoad(psi_table, vec2<i32>(ii, jj + 1), 0).x;
    let p11 = textureLoad(psi_table, vec2<i32>(ii + 1, jj + 1), 0).x;
    return mix(mix(p00, p10, wf), mix(p01, p11, wf), wb);
}

fn scalar_coord(s: f32, n: u32) -> f32 {
    if params.tf_s1 > params.tf_s0 {
        return clamp((s - params.tf_s0) / (params.tf_s1 - params.tf_s0), 0.0, 1.0) * f32(n - 1u);
    }
    return 0.0;
}

// Manual trilinear in f32.
fn preint_lookup(s_f: f32, s_b: f32, l: f32) -> vec4<f32> {
    let uf = scalar_coord(s_f, params.pre_ns);
    let ub = scalar_coord(s_b, params.pre_ns);
    let ul = clamp(l / params.pre_lmax, 0.0, 1.0) * f32(params.pre_nl - 1u);
    let i = min(u32(floor(uf)), params.pre_ns - 2u);
    let j = min(u32(floor(ub)), params.pre_ns - 2u);
    let k = min(u32(floor(ul)), params.pre_nl - 2u);
    let w = vec3<f32>(uf - f32(i), ub - f32(j), ul - f32(k));
    let c = vec3<i32>(i32(i), i32(j), i32(k));
    var acc = vec4<f32>(0.0);
    for (var corner = 0; corner < 8; corner++) {
        let o = vec3<i32>(corner & 1, (corner >> 1u) & 1, (corner >> 2u) & 1);
        let f = vec3<f32>(o);
        let wt = mix(1.0 - w.x, w.x, f.x) * mix(1.0 - w.y, w.y, f.y) * mix(1.0 - w.z, w.z, f.z);
        acc += wt * textureLoad(preint_table, c + o, 0);
    }
    return acc;
}

// (k, tau) at scalar s from the control points, linear between them, clamped outside;
// `range` is the tet's node range: every node before it lies at or below the tet's
// scalar range and every node from its end on at or above it, so the bracket of any
// s in the tet is found by scanning the range. The weight is clamped: a fragment whose
// scalar rounding puts it a hair outside the tet's range gets the nearest node's value.
fn tf_node_at(s: f32, range: vec2<u32>) -> vec4<f32> {
    let n = params.tf_nodes_n;
    var i = range.x;
    while i < range.y && tf_nodes[i].s <= s {
        i++;
    }
    if i == 0u {
        return tf_nodes[0].k_tau;
    }
    if i >= n {
        return tf_nodes[n - 1u].k_tau;
    }
    let a = tf_nodes[i - 1u];
    let b = tf_nodes[i];
    let w = clamp((s - a.s) / (b.s - a.s), 0.0, 1.0);
    return mix(a.k_tau, b.k_tau, w);
}

// One piece on which k and tau are linear: partial pre-integration (Moreland & Angel
// 2004), the METHOD_PARTIAL_PRE arm's arithmetic. (C, zeta) with C clamped to >= 0 as
// the CPU twin (`linear_piece`) clamps a table Psi that falls below zeta.
fn linear_piece(f: vec4<f32>, b: vec4<f32>, l: f32) -> vec4<f32> {
    let d_f = f.w * l;
    let d_b = b.w * l;
    let alpha = one_minus_exp_neg(0.5 * (d_f + d_b));
    let zeta = 1.0 - alpha;
    let psi = psi_lookup(d_f, d_b);
    return vec4<f32>(max(f.rgb * (1.0 - psi) + b.rgb * (psi - zeta), vec3<f32>(0.0)), zeta);
}

// Split partial pre-integration (Moreland & Angel 2004, section 4; VTK's
// vtkUnstructuredGridPartialPreIntegration): the segment is split at every control
// point strictly between s_f and s_b, in ray order; each piece is a linear piece; the
// pieces composite front to back inside the fragment, C += T·C_piece, T *= zeta_piece,
// and alpha = 1 - e^{-sum D} from the summed optical depth. CPU twin:
// `ptkit_reference::integrate::split_segment`.
fn split_partial_pre(s_f: f32, s_b: f32, l: f32, range: vec2<u32>) -> vec4<f32> {
    let f = tf_node_at(s_f, range);
    let b = tf_node_at(s_b, range);
    let lo = min(s_f, s_b);
    let hi = max(s_f, s_b);
    let ds = s_b - s_f;
    let descending = s_f > s_b;
    var acc = vec3<f32>(0.0);
    var trans = 1.0;
    var depth = 0.0;
    var prev = f;
    var prev_s = s_f;
    let count = range.y - min(range.x, range.y);
    for (var j = 0u; j < count; j++) {
        let i = select(range.x + j, range.y - 1u - j, descending);
        let s = tf_nodes[i].s;
        if s <= lo || s >= hi {
            continue;
        }
        let next = tf_nodes[i].k_tau;
        let lp = l * abs((s - prev_s) / ds);
        let p = linear_piece(prev, next, lp);
        acc += trans * p.rgb;
        trans *= p.w;
        depth += 0.5 * (prev.w + next.w) * lp;
        prev = next;
        prev_s = s;
    }
    let lp = l * select(1.0, abs((s_b - prev_s) / ds), ds != 0.0);
    let p = linear_piece(prev, b, lp);
    acc += trans * p.rgb;
    depth += 0.5 * (prev.w + b.w) * lp;
    return vec4<f32>(acc, one_minus_exp_neg(depth));
}

// Perspective views: entry and exit depths along a ray are hyperbolic in screen
// position, so screen-linear (l, s_f, s_b) is only approximate. There the fan decides
// coverage and the segment is clipped exactly against the tet's four face planes.
fn perspective_segment(record: u32, pixel: vec2<f32>) -> vec3<f32> {
    let cam = params.camera;
    let t = tets[record];
    var p: array<vec3<f32>, 4>;
    var s: array<f32, 4>;
    for (var k = 0u; k < 4u; k++) {
        let v = vertices[t[k]];
        p[k] = v.xyz;
        s[k] = v.w;
    }
    let eye = cam.eye.xyz;
    let dir = normalize(
        cam.forward.xyz * cam.viewport.z + cam.right.xyz * (pixel.x - cam.viewport.x)
            + cam.up.xyz * (cam.viewport.y - pixel.y),
    );
    var t_in = 0.0;
    var t_out = 3.0e38;
    for (var f = 0u; f < 4u; f++) {
        let a = p[(f + 1u) % 4u];
        let b = p[(f + 2u) % 4u];
        let c = p[(f + 3u) % 4u];
        var n = cross(b - a, c - a);
        if dot(n, p[f] - a) > 0.0 {
            n = -n;
        }
        let denom = dot(n, dir);
        let num = dot(n, a - eye);
        if denom < 0.0 {
            t_in = max(t_in, num / denom);
        } else if denom > 0.0 {
            t_out = min(t_out, num / denom);
        } else if num < 0.0 {
            t_out = -1.0;
        }
    }
    if t_out <= t_in {
        return vec3<f32>(s[0], s[0], 0.0);
    }
    // Scalar gradient: s(x) = s0 + g·(x − p0).
    let e1 = p[1] - p[0];
    let e2 = p[2] - p[0];
    let e3 = p[3] - p[0];
    let det = dot(e1, cross(e2, e3));
    if det == 0.0 {
        return vec3<f32>(s[0], s[0], 0.0);
    }
    let g = ((s[1] - s[0]) * cross(e2, e3) + (s[2] - s[0]) * cross(e3, e1)
        + (s[3] - s[0]) * cross(e1, e2)) / det;
    let s_front = s[0] + dot(g, eye + t_in * dir - p[0]);
    let s_back = s[0] + dot(g, eye + t_out * dir - p[0]);
    // Frame units to world units (a power of two: exact).
    return vec3<f32>(s_front, s_back, (t_out - t_in) * cam.frame.x);
}

// The fragment's thickness from its segment. Orthographic: no ray through a tet is
// longer than the thick vertex's, and a pixel centre the rasterizer gives to a sliver
// fan triangle it lies a hair outside of (sub-pixel snapping) extrapolates the
// thickness beyond that; the clamp bounds the error by the thickness change across the
// snapping distance. Perspective: the segment is the fragment's own ray clipped against
// the face planes, never extrapolated, and a ray from the eye may cross the tet longer
// than the ray through the thick vertex does (the chord is not linear on the screen),
// so that clamp cut true segments short (`ptkit check --seed 2`: up to 8.8e-3 on a
// near perspective tet, docs/tolerances.md).
fn fragment_thickness(l: f32, record_thickness: f32) -> f32 {
    if PERSPECTIVE {
        return l;
    }
    return clamp(l, 0.0, record_thickness);
}

@fragment
fn raster_fs(in: Fragment) -> @location(0) vec4<f32> {
    var seg = in.segment;
    if PERSPECTIVE {
        seg = perspective_segment(in.record, in.position.xy);
    }
    let s_f = seg.x;
    let s_b = seg.y;
    let l = fragment_thickness(seg.z, in.thickness);
    switch METHOD {
        case METHOD_AVERAGE_COLOUR: {
            let f = tf_at(s_f);
            let b = tf_at(s_b);
            let alpha = one_minus_exp_neg(0.5 * (f.w + b.w) * l);
            return vec4<f32>(0.5 * (f.rgb + b.rgb) * alpha, alpha);
        }
        case METHOD_AVERAGE_SCALAR: {
            let m = tf_at(0.5 * (s_f + s_b));
            let alpha = one_minus_exp_neg(m.w * l);
            return vec4<f32>(m.rgb * alpha, alpha);
        }
        case METHOD_PARTIAL_PRE: {
            let f = tf_at(s_f);
            let b = tf_at(s_b);
            let d_f = f.w * l;
            let d_b = b.w * l;
            let alpha = one_minus_exp_neg(0.5 * (d_f + d_b));
            let zeta = 1.0 - alpha;
            let psi = psi_lookup(d_f, d_b);
            return vec4<f32>(f.rgb * (1.0 - psi) + b.rgb * (psi - zeta), alpha);
        }
        default: {
            return preint_lookup(s_f, s_b, l);
        }
    }
}

@fragment
fn raster_split_fs(in: SplitFragment) -> @location(0) vec4<f32> {
    var seg = in.segment;
    if PERSPECTIVE {
        seg = perspective_segment(in.record, in.position.xy);
    }
    let l = fragment_thickness(seg.z, in.thickness);
    return split_partial_pre(seg.x, seg.y, l, in.nodes);
}
