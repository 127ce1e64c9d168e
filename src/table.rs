//! The 81-row classification table of pass 1, generated from the geometric rules.
//!
//! A row is indexed by the four orientation tests of DESIGN.md "Pass 1",
//! c1 = (v1−v0)×(v2−v0), c2 = (v1−v0)×(v3−v0), c3 = (v2−v0)×(v3−v0),
//! c4 = (v2−v1)×(v3−v1), as row = 27·t1 + 9·t2 + 3·t3 + t4 with tᵢ = sign(cᵢ) + 1.
//! The four signs fix the order type of the four projected points, hence the
//! Shirley–Tuchman class and which vertices play which part. Rather than typing the seed's
//! table in by hand (andmax/ptint `tables.h`), every row is *realised*: a small exhaustive
//! search over integer configurations finds, for each sign pattern, configurations with
//! exactly those signs, and integer-exact rules (coincident points, a point strictly
//! between two others, a point inside a triangle, convex position) classify them. Rows no
//! configuration realises, and rows with three or more zero tests, are degenerate.

use bytemuck::{Pod, Zeroable};
use std::sync::OnceLock;

/// One row of the table. Pass 1 reads it packed into one word ([`TableRow::packed`]),
/// not as a WGSL struct, so no shader declares a twin of it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct TableRow {
    /// Basis-graph order: the thick vertex is the crossing of segments
    /// v[order[0]]'v[order[2]]' and v[order[1]]'v[order[3]]'.
    pub order: [u32; 4],
    /// 0: degenerate (discard), 1..4: Shirley–Tuchman class.
    pub class_id: u32,
    /// Triangles in the fan: 3, 4, 2, 1 for classes 1..4; 0 when degenerate.
    pub n_tri: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

/// A row with how it was derived, for `ptkit classify --table` and the docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowInfo {
    pub row: usize,
    /// Signs of c1..c4 (−1, 0, 1).
    pub signs: [i32; 4],
    pub gpu: TableRow,
    /// The first integer configuration found with these signs, if any.
    pub witness: Option<[[i64; 2]; 4]>,
    /// How many configurations of the search realise the row.
    pub witnesses: usize,
}

/// Triangles per class (index = class id).
pub const N_TRI: [u32; 5] = [0, 3, 4, 2, 1];

/// tᵢ = sign(cᵢ) + 1 → row.
pub fn row_of_signs(signs: [i32; 4]) -> usize {
    signs
        .iter()
        .fold(0usize, |acc, &s| acc * 3 + (s + 1) as usize)
}

/// Row → signs of c1..c4.
pub fn signs_of_row(row: usize) -> [i32; 4] {
    [27, 9, 3, 1].map(|w| ((row / w) % 3) as i32 - 1)
}

/// Whether signs can satisfy c1 − c2 + c3 − c4 = 0 (the identity holds because
/// c1 − c2 + c3 − c4 is twice the signed area of the projected tet's boundary, which is
/// zero): the positive and negative parts of (c1, −c2, c3, −c4) must both be present
/// or both absent.
pub fn consistent_with_identity(signs: [i32; 4]) -> bool {
    let terms = [signs[0], -signs[1], signs[2], -signs[3]];
    terms.contains(&1) == terms.contains(&-1)
}

/// The four orientation tests on integer points.
pub fn orientation_tests_i64(p: &[[i64; 2]; 4]) -> [i64; 4] {
    let cross = |a: [i64; 2], b: [i64; 2], c: [i64; 2]| {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    };
    [
        cross(p[0], p[1], p[2]),
        cross(p[0], p[1], p[3]),
        cross(p[0], p[2], p[3]),
        cross(p[1], p[2], p[3]),
    ]
}

fn orient(a: [i64; 2], b: [i64; 2], c: [i64; 2]) -> i64 {
    ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).signum()
}

fn between(p: [i64; 2], a: [i64; 2], b: [i64; 2]) -> bool {
    orient(a, b, p) == 0 && (p[0] - a[0]) * (p[0] - b[0]) + (p[1] - a[1]) * (p[1] - b[1]) < 0
}

/// The class and basis-graph order of an integer configuration, by the rules:
/// class 4 = exactly one coincident pair, the rest a proper triangle, order
/// (j, k, a, b) so both segments start at the coincident point; class 3 = a vertex k
/// strictly inside segment ab, the fourth vertex c off that line, order (a, k, b, c) so
/// segment kc starts on ab; class 1 = a vertex i strictly inside triangle abc, order
/// (a, b, i, c), so the segment from a through i must be extended (u > 1) to meet bc;
/// class 2 = convex position, order (0, e0, d, e1) with 0d and e0e1 the diagonals.
/// Within each part, vertices come in increasing index so the order is canonical.
pub fn classify_config(p: &[[i64; 2]; 4]) -> Option<(u32, [u32; 4])> {
    let all = [0usize, 1, 2, 3];
    let rest =
        |x: &[usize]| -> Vec<usize> { all.iter().copied().filter(|v| !x.contains(v)).collect() };
    let pairs: Vec<[usize; 2]> = (0..4)
        .flat_map(|i| (i + 1..4).map(move |j| [i, j]))
        .filter(|&[i, j]| p[i] == p[j])
        .collect();
    let o = |v: [usize; 4]| v.map(|x| x as u32);
    match pairs.len() {
        0 => {}
        1 => {
            let [j, k] = pairs[0];
            let r = rest(&[j, k]);
            if orient(p[j], p[r[0]], p[r[1]]) == 0 {
                return None;
            }
            return Some((4, o([j, k, r[0], r[1]])));
        }
        _ => return None,
    }
    for k in 0..4 {
        let r = rest(&[k]);
        for (a, b, c) in [(r[0], r[1], r[2]), (r[0], r[2], r[1]), (r[1], r[2], r[0])] {
            if between(p[k], p[a], p[b]) {
                if orient(p[a], p[b], p[c]) == 0 {
                    return None;
                }
                return Some((3, o([a, k, b, c])));
            }
        }
    }
    if (0..4).any(|k| {
        let r = rest(&[k]);
        orient(p[r[0]], p[r[1]], p[r[2]]) == 0
    }) {
        // Three distinct collinear points, none between the others, cannot happen; all
        // collinear was caught above. Kept as a guard.
        return None;
    }
    for i in 0..4 {
        let r = rest(&[i]);
        let (a, b, c) = (r[0], r[1], r[2]);
        let s = orient(p[a], p[b], p[c]);
        if orient(p[a], p[b], p[i]) == s
            && orient(p[b], p[c], p[i]) == s
            && orient(p[c], p[a], p[i]) == s
        {
            return Some((1, o([a, b, i, c])));
        }
    }
    // Convex: the diagonal through vertex 0 is the one whose line separates the others.
    for d in 1..4 {
        let e = rest(&[0, d]);
        if orient(p[0], p[d], p[e[0]]) != orient(p[0], p[d], p[e[1]]) {
            return Some((2, o([0, e[0], d, e[1]])));
        }
    }
    unreachable!("four points in general position with none inside are convex")
}

/// Half-width of the integer search box; v0 sits at the origin (the tests are
/// translation-invariant), v1..v3 range over [−R, R]².
pub const SEARCH_RADIUS: i64 = 2;

fn generate() -> [RowInfo; 81] {
    let mut rows: [RowInfo; 81] = std::array::from_fn(|row| RowInfo {
        row,
        signs: signs_of_row(row),
        gpu: TableRow::default(),
        witness: None,
        witnesses: 0,
    });
    let mut derived: [Option<(u32, [u32; 4])>; 81] = [None; 81];
    let r = SEARCH_RADIUS;
    let side = (2 * r + 1) as usize;
    for code in 0..side.pow(6) {
        let mut c = code;
        let mut q = [[0i64; 2]; 4];
        for v in q.iter_mut().skip(1) {
            for x in v.iter_mut() {
                *x = (c % side) as i64 - r;
                c /= side;
            }
        }
        let signs = orientation_tests_i64(&q).map(|x| x.signum() as i32);
        let row = row_of_signs(signs);
        let zeros = signs.iter().filter(|&&s| s == 0).count();
        let info = &mut rows[row];
        info.witnesses += 1;
        if info.witness.is_none() {
            info.witness = Some(q);
        }
        if zeros >= 3 {
            continue;
        }
        let got = classify_config(&q);
        match derived[row] {
            None => derived[row] = got,
            // The order type is a function of the signs; a disagreement would mean the
            // rules are wrong, and the table must not be built from them.
            Some(prev) => assert_eq!(Some(prev), got, "row {row}: configurations disagree"),
        }
    }
    for (info, d) in rows.iter_mut().zip(derived) {
        if let Some((class_id, order)) = d {
            info.gpu = TableRow {
                order,
                class_id,
                n_tri: N_TRI[class_id as usize],
                _pad0: 0,
                _pad1: 0,
            };
        }
    }
    rows
}

/// All 81 rows with their derivation (computed once).
pub fn table_rows() -> &'static [RowInfo; 81] {
    static ROWS: OnceLock<[RowInfo; 81]> = OnceLock::new();
    ROWS.get_or_init(generate)
}

/// The table the GPU uploads (computed once).
pub fn classification_table() -> &'static [TableRow; 81] {
    static TABLE: OnceLock<[TableRow; 81]> = OnceLock::new();
    TABLE.get_or_init(|| table_rows().map(|r| r.gpu))
}

impl TableRow {
    /// The row in one word, as pass 1 reads it (`classify` in
    /// `shaders/pass1_classify.wgsl` unpacks it): `order[k]` in bits 2k..2k+2, `class_id`
    /// from bit 8; `n_tri` follows from the class.
    /// One word, not the 32-byte row: lavapipe loads storage data one component at a
    /// time, and the five used words of a row were 9 % of pass 1 (docs/performance.md).
    pub fn packed(&self) -> u32 {
        let order = self
            .order
            .iter()
            .enumerate()
            .fold(0, |w, (k, &v)| w | (v & 3) << (2 * k));
        order | self.class_id << 8
    }
}

/// [`classification_table`], each row [`TableRow::packed`]: pass 1's binding 3.
pub fn packed_classification_table() -> &'static [u32; 81] {
    static TABLE: OnceLock<[u32; 81]> = OnceLock::new();
    TABLE.get_or_init(|| classification_table().map(|r| r.packed()))
}

/// Human-readable table: one line per row.
pub fn format_table() -> String {
    let mut out = String::from("row  t1 t2 t3 t4  class  order    n_tri\n");
    for r in table_rows() {
        let t = r.signs.map(|s| s + 1);
        let class = if r.gpu.class_id == 0 {
            "-".to_string()
        } else {
            r.gpu.class_id.to_string()
        };
        let order = if r.gpu.class_id == 0 {
            "-      ".to_string()
        } else {
            let o = r.gpu.order;
            format!("{} {} {} {}", o[0], o[1], o[2], o[3])
        };
        out.push_str(&format!(
            "{:>3}  {:>2} {:>2} {:>2} {:>2}  {:>5}  {order}  {:>5}\n",
            r.row, t[0], t[1], t[2], t[3], class, r.gpu.n_tri
        ));
    }
    out
}

/// The rows a path may legitimately reach when tests `c` are known only within `eps`:
/// a test with |cᵢ| ≤ eps may take any sign (−, 0, +), the others keep theirs. The
/// consistency rule of docs/classification.md: a record whose row is in this set, with
/// the class of that row (degenerate for invalid rows), is accepted.
pub fn rows_within(c: [f64; 4], eps: f64) -> Vec<usize> {
    let mut rows = vec![0usize];
    for &ci in &c {
        let signs: &[i32] = if ci.abs() <= eps {
            &[-1, 0, 1]
        } else if ci > 0.0 {
            &[1]
        } else {
            &[-1]
        };
        rows = rows
            .iter()
            .flat_map(|&r| signs.iter().map(move |&s| r * 3 + (s + 1) as usize))
            .collect();
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_encoding_round_trips() {
        for row in 0..81 {
            assert_eq!(row_of_signs(signs_of_row(row)), row);
        }
        assert_eq!(row_of_signs([0, 0, 0, 0]), 40);
    }

    #[test]
    fn packed_rows_hold_order_and_class() {
        for (row, r) in classification_table().iter().enumerate() {
            let w = packed_classification_table()[row];
            let order: Vec<u32> = (0..4).map(|k| (w >> (2 * k)) & 3).collect();
            assert_eq!(order, r.order, "row {row}");
            assert_eq!(w >> 8, r.class_id, "row {row}");
        }
    }

    #[test]
    fn class1_witness_has_u_beyond_one() {
        for r in table_rows().iter().filter(|r| r.gpu.class_id == 1) {
            let p = r
                .witness
                .expect("valid rows have witnesses")
                .map(|v| v.map(|x| x as f64));
            let o = r.gpu.order.map(|i| p[i as usize]);
            let (d02, d13, w) = (
                [o[2][0] - o[0][0], o[2][1] - o[0][1]],
                [o[3][0] - o[1][0], o[3][1] - o[1][1]],
                [o[1][0] - o[0][0], o[1][1] - o[0][1]],
            );
            let den = d02[0] * d13[1] - d02[1] * d13[0];
            let u = (w[0] * d13[1] - w[1] * d13[0]) / den;
            let t = (w[0] * d02[1] - w[1] * d02[0]) / den;
            assert!(
                u > 1.0 && (0.0..=1.0).contains(&t),
                "row {}: u {u} t {t}",
                r.row
            );
        }
    }
}
