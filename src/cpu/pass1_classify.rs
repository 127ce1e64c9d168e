//! CPU twin of `shaders/pass1_classify.wgsl`: the table-based per-tet computation in f64
//! (the table path).
//!
//! Same stages, function names and field names as the shader (`classify`,
//! `thick_vertex`, `s_front`, `s_back`, `thickness`), so a difference between the GPU's
//! records and the oracle's can be split into "the table method" (this file vs. the
//! oracle, in f64) and "f32 on the GPU" (the shader vs. this file).
//!
//! The method (DESIGN.md "Pass 1", the seed's first shader): the four orientation tests
//! give a row of the 81-row table; the row reorders the vertices into basis-graph order,
//! so the thick vertex is the crossing of v0'v2' and v1'v3'. Crossing parameters u (on
//! v0'v2') and t (on v1'v3') place the two ends of the thick ray on the 3-D edges 02 and
//! 13. Class 1 shows as u > 1: the ray through the crossing is outside the tet at edge
//! 02's extension, and the true thick ray is the one through v2' itself; by similar
//! triangles its far end lies on the face (v0, v1, v3) at screen parameter 1/u from v0
//! towards the crossing, which under orthographic projection is exactly "thickness /= u,
//! far scalar interpolated towards v0 by 1/u". Screen parameters become 3-D parameters
//! by perspective-correct interpolation (identity when orthographic), so the record is
//! exact for both projections.
#![allow(
    clippy::needless_range_loop,
    reason = "keeps the code comparable to the WGSL"
)]

use crate::gpu::layout::CLASS_STRADDLE;
use crate::table::TableRow;
use ptkit_reference::Camera;

/// The per-tet record in f64: what the shader computes, before rounding to f32.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TetRecordF64 {
    pub thick_vertex: [f64; 2],
    pub s_front: f64,
    pub s_back: f64,
    pub thickness: f64,
    pub depth_key: f64,
    pub class_id: u32,
    pub row: u32,
    pub fan: [u32; 4],
}

fn cross2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn sub2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn lerp3(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| a[k] + t * (b[k] - a[k]))
}

fn distance3(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// c1..c4 of DESIGN.md "Pass 1" on the projected points.
pub fn orientation_tests(q: &[[f64; 2]; 4]) -> [f64; 4] {
    [
        cross2(sub2(q[1], q[0]), sub2(q[2], q[0])),
        cross2(sub2(q[1], q[0]), sub2(q[3], q[0])),
        cross2(sub2(q[2], q[0]), sub2(q[3], q[0])),
        cross2(sub2(q[2], q[1]), sub2(q[3], q[1])),
    ]
}

/// Row of the 81-row table: 27·t1 + 9·t2 + 3·t3 + t4, tᵢ = sign(cᵢ) + 1 (sign(0) = 0).
/// The basis-graph order pass 1 gives four projected points: their table row's.
pub fn basis_order(q: &[[f64; 2]; 4]) -> [usize; 4] {
    let row = table_row(orientation_tests(q));
    crate::table::classification_table()[row as usize]
        .order
        .map(|k| k as usize)
}

pub fn table_row(c: [f64; 4]) -> u32 {
    let t = |x: f64| -> u32 {
        if x > 0.0 {
            2
        } else if x < 0.0 {
            0
        } else {
            1
        }
    };
    27 * t(c[0]) + 9 * t(c[1]) + 3 * t(c[2]) + t(c[3])
}

/// Screen parameter `u` along a'b' → parameter along the 3-D segment ab, for view
/// depths `fa`, `fb` (1/f is linear in screen space under perspective).
fn segment_parameter(u: f64, fa: f64, fb: f64, orthographic: bool) -> f64 {
    if orthographic {
        u
    } else {
        u * fa / ((1.0 - u) * fb + u * fa)
    }
}

/// Local indices of the fan's outer vertices for a class and basis-graph order.
pub fn fan(class_id: u32, o: [u32; 4]) -> [u32; 4] {
    match class_id {
        // Order (a, b, i, c): the outer triangle a, b, c around the inner vertex.
        1 => [o[0], o[1], o[3], o[0]],
        // Order (0, e0, d, e1) is already the cyclic order of the quadrilateral.
        2 => o,
        // Order (a, k, b, c): triangles (k, a, c) and (k, c, b).
        3 => [o[0], o[3], o[2], o[2]],
        // Order (j, k, a, b): one triangle (j = k, a, b).
        4 => [o[2], o[3], o[3], o[3]],
        _ => [0; 4],
    }
}

/// The per-tet record by the table method: mirror of `classify` in the WGSL.
pub fn classify(
    cam: &Camera,
    p: &[[f64; 3]; 4],
    s: &[f64; 4],
    table: &[TableRow; 81],
) -> TetRecordF64 {
    let orthographic = cam.is_orthographic();
    let mut q = [[0.0; 2]; 4];
    let mut f = [0.0; 4];
    for i in 0..4 {
        let r = cam.project(p[i]);
        q[i] = [r[0], r[1]];
        f[i] = cam.view_depth(p[i]);
    }
    let centroid = [0, 1, 2].map(|k| 0.25 * (p[0][k] + p[1][k] + p[2][k] + p[3][k]));
    let depth_key = cam.project(centroid)[2];
    let c = orientation_tests(&q);
    let row = table_row(c);
    let entry = table[row as usize];
    let behind_eye = !orthographic && f.iter().any(|&x| x <= 0.0);
    let discarded = TetRecordF64 {
        // None behind the eye (straddling or wholly): a vertex on the eye plane
        // projects to infinity.
        thick_vertex: if behind_eye { [0.0; 2] } else { q[0] },
        s_front: s[0],
        s_back: s[0],
        thickness: 0.0,
        depth_key,
        class_id: 0,
        row,
        fan: [0; 4],
    };
    if behind_eye && f.iter().any(|&x| x > 0.0) {
        // No thick ray: thickness 0, as pass 1 writes (`CLASS_STRADDLE`).
        return TetRecordF64 {
            class_id: CLASS_STRADDLE,
            ..discarded
        };
    }
    if behind_eye || entry.class_id == 0 {
        return discarded;
    }
    // Reorder into basis-graph order.
    let o = entry.order.map(|i| i as usize);
    let v = o.map(|i| q[i]);
    let pw = o.map(|i| p[i]);
    let sv = o.map(|i| s[i]);
    let fv = o.map(|i| f[i]);
    let d02 = sub2(v[2], v[0]);
    let d13 = sub2(v[3], v[1]);
    let w = sub2(v[1], v[0]);
    // Crossing parameters: v0' + u·d02 = v1' + t·d13.
    let (u, t) = match entry.class_id {
        1 | 2 => {
            let den = cross2(d02, d13);
            if den == 0.0 {
                return discarded;
            }
            (cross2(w, d13) / den, cross2(w, d02) / den)
        }
        // v1' lies on v0'v2': t = 0 exactly, u its position along the edge.
        3 => (
            (w[0] * d02[0] + w[1] * d02[1]) / (d02[0] * d02[0] + d02[1] * d02[1]),
            0.0,
        ),
        // v0' = v1': both segments start at the crossing.
        _ => (0.0, 0.0),
    };
    // End of the thick ray on the 3-D edge 13.
    let lt = segment_parameter(t, fv[1], fv[3], orthographic);
    let p13 = lerp3(pw[1], pw[3], lt);
    let s13 = sv[1] + lt * (sv[3] - sv[1]);
    let (thick_vertex, near, s_near, far, s_far) = if u > 1.0 {
        // Class 1: the thick vertex is v2'; the far end is on face (v0, v1, v3), at
        // screen parameter 1/u from v0 towards the crossing.
        let f13 = fv[1] + lt * (fv[3] - fv[1]);
        let l = segment_parameter(1.0 / u, fv[0], f13, orthographic);
        (
            v[2],
            pw[2],
            sv[2],
            lerp3(pw[0], p13, l),
            sv[0] + l * (s13 - sv[0]),
        )
    } else {
        let lu = segment_parameter(u, fv[0], fv[2], orthographic);
        let thick_vertex = match entry.class_id {
            // Classes 3 and 4 use the vertex's own position, so the fan's shared edges
            // stay watertight with the neighbours'.
            3 => v[1],
            4 => v[0],
            _ => [v[0][0] + u * d02[0], v[0][1] + u * d02[1]],
        };
        (
            thick_vertex,
            lerp3(pw[0], pw[2], lu),
            sv[0] + lu * (sv[2] - sv[0]),
            p13,
            s13,
        )
    };
    let thickness = distance3(near, far);
    let (s_front, s_back) = if cam.project(near)[2] <= cam.project(far)[2] {
        (s_near, s_far)
    } else {
        (s_far, s_near)
    };
    TetRecordF64 {
        thick_vertex,
        s_front,
        s_back,
        thickness,
        depth_key,
        class_id: entry.class_id,
        row,
        fan: fan(entry.class_id, entry.order),
    }
}
