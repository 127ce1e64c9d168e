// TEMPORARY stand-in for shaders/pass1_classify.wgsl (owned by the `table` branch),
// used only until that file lands on main. Same bindings and record contract; it
// classifies by direct geometry instead of the 81-row table, handles only the generic
// classes 1 and 2 (classes 3 and 4 are discarded) and computes the thickness as the
// depth difference, which is exact for orthographic cameras only.

struct Pass1Params {
    camera: Camera,
    first: u32,
    count: u32,
    _pad: vec2<u32>,
}

@group(0) @binding(0) var<uniform> params: Pass1Params;
@group(0) @binding(1) var<storage, read> vertices: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> tets: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read> table: array<TableRow, 81>;
@group(0) @binding(4) var<storage, read> order: array<u32>;
@group(0) @binding(5) var<storage, read_write> records: array<TetRecord>;

fn cross2(a: vec2<f32>, b: vec2<f32>) -> f32 {
    return a.x * b.y - a.y * b.x;
}

@compute @workgroup_size(64)
fn classify_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.count {
        return;
    }
    let t = tets[order[params.first + i]];
    var p: array<vec3<f32>, 4>;
    var s: array<f32, 4>;
    var centroid = vec3<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        let v = vertices[t[k]];
        p[k] = project(params.camera, v.xyz);
        s[k] = v.w;
        centroid += 0.25 * v.xyz;
    }
    var rec: TetRecord;
    rec.class_id = 0u;
    rec.row = 0u;
    rec.depth_key = project(params.camera, centroid).z;
    var pairs = array<vec4<u32>, 3>(
        vec4<u32>(0u, 1u, 2u, 3u),
        vec4<u32>(0u, 2u, 1u, 3u),
        vec4<u32>(0u, 3u, 1u, 2u),
    );
    for (var q = 0u; q < 3u; q++) {
        let a = pairs[q].x;
        let b = pairs[q].y;
        let c = pairs[q].z;
        let d = pairs[q].w;
        let e1 = p[b].xy - p[a].xy;
        let e2 = p[d].xy - p[c].xy;
        let den = cross2(e1, e2);
        if den != 0.0 && rec.class_id == 0u {
            let ac = p[c].xy - p[a].xy;
            let u = cross2(ac, e2) / den;
            let w = cross2(ac, e1) / den;
            if u > 0.0 && u < 1.0 && w > 0.0 && w < 1.0 {
                let z1 = mix(p[a].z, p[b].z, u);
                let s1 = mix(s[a], s[b], u);
                let z2 = mix(p[c].z, p[d].z, w);
                let s2 = mix(s[c], s[d], w);
                rec.class_id = 2u;
                rec.thick_vertex = p[a].xy + u * e1;
                rec.s_front = select(s2, s1, z1 <= z2);
                rec.s_back = select(s1, s2, z1 <= z2);
                rec.thickness = abs(z2 - z1);
                rec.fan = vec4<u32>(a, c, b, d);
            }
        }
    }
    for (var k = 0u; k < 4u; k++) {
        let j = (k + 1u) % 4u;
        let l = (k + 2u) % 4u;
        let m = (k + 3u) % 4u;
        let area = cross2(p[l].xy - p[j].xy, p[m].xy - p[j].xy);
        if area != 0.0 && rec.class_id == 0u {
            let bl = cross2(p[k].xy - p[j].xy, p[m].xy - p[j].xy) / area;
            let bm = cross2(p[l].xy - p[j].xy, p[k].xy - p[j].xy) / area;
            let bj = 1.0 - bl - bm;
            if bj > 0.0 && bl > 0.0 && bm > 0.0 {
                let zo = bj * p[j].z + bl * p[l].z + bm * p[m].z;
                let so = bj * s[j] + bl * s[l] + bm * s[m];
                rec.class_id = 1u;
                rec.thick_vertex = p[k].xy;
                rec.s_front = select(so, s[k], p[k].z <= zo);
                rec.s_back = select(s[k], so, p[k].z <= zo);
                rec.thickness = abs(zo - p[k].z);
                rec.fan = vec4<u32>(j, l, m, j);
            }
        }
    }
    records[i] = rec;
}
