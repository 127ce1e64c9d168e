//! The checks every fuzz case meets: table path (f64 twin) and oracle side by side.
//!
//! Per case: no panic (caught and reported), no NaN/Inf in either record, a discarded
//! tet has thickness exactly 0, a zero-volume tet has thickness within the length
//! tolerance of 0, the table row of the *exact* orientation signs has the oracle's
//! class, the twin's row differs from the exact row only in tests within ε₆₄ of zero
//! (the consistency rule of docs/classification.md with f64's error bound), and when
//! both paths keep the tet with one class their records agree within the conditioned
//! tolerance of docs/fuzz.md. `NonFinite` cases instead check that NaN and Inf are
//! rejected by [`TetMesh::new`](ptkit_reference::TetMesh::new) and by every reader.

use super::families::{Case, Family};
use crate::cpu::pass1_classify::{self, TetRecordF64};
use crate::table::{row_of_signs, signs_of_row, TableRow};
use ptkit_reference::classify::orient2d;
use ptkit_reference::mesh::signed_volume;
use ptkit_reference::record::{tet_record, OracleRecord};

pub use super::outcome::{guarded, tolerances, Outcome, Tolerances, RECORD_ULPS, SLOW_CASE_S};

/// A discarded record's thick vertex is unused (no fragments) and is the projection of
/// vertex 0, which is not finite when that vertex is on the eye plane of a perspective
/// camera; every other field must be finite.
fn record_finite(r: &TetRecordF64) -> bool {
    (r.class_id == 0 || r.thick_vertex.iter().all(|x| x.is_finite()))
        && [r.s_front, r.s_back, r.thickness, r.depth_key]
            .iter()
            .all(|x| x.is_finite())
}

fn oracle_finite(r: &OracleRecord) -> bool {
    (r.class_id == 0 || r.thick_vertex.iter().all(|x| x.is_finite()))
        && [
            r.t_front,
            r.t_back,
            r.thickness,
            r.s_front,
            r.s_back,
            r.depth_key,
        ]
        .iter()
        .all(|x| x.is_finite())
}

/// Checks one case; never panics (a panic inside either path becomes a failure).
pub fn check_case(case: &Case, table: &[TableRow; 81]) -> Outcome {
    let start = std::time::Instant::now();
    let mut out = match guarded(|| check_inner(case, table)) {
        Ok(o) => o,
        Err(msg) => Outcome {
            failure: Some(format!("panic: {msg}")),
            ..Outcome::default()
        },
    };
    let secs = start.elapsed().as_secs_f64();
    if secs > SLOW_CASE_S {
        out.fail(format!("slow: {secs:.2} s for one case"));
    }
    out
}

fn check_inner(case: &Case, table: &[TableRow; 81]) -> Outcome {
    let mut out = Outcome::default();
    if case.family == Family::NonFinite {
        if let Some(f) = super::rejection::check_rejected(case) {
            out.fail(f);
        }
        return out;
    }
    let p = case.positions.map(|v| v.map(|c| c as f64));
    let s = case.scalars.map(|x| x as f64);
    let cam = &case.camera;

    let twin = match guarded(|| pass1_classify::classify(cam, &p, &s, table)) {
        Ok(r) => r,
        Err(m) => {
            out.fail(format!("panic: table path: {m}"));
            return out;
        }
    };
    let oracle = match guarded(|| tet_record(&p, &s, cam)) {
        Ok(r) => r,
        Err(m) => {
            out.fail(format!("panic: oracle: {m}"));
            return out;
        }
    };
    let mut out = judge(case, &twin, &oracle, table);
    if out.failure.is_none() {
        let g = geometry(case);
        super::pixels::check(case, &twin, &oracle, &g.tol, g.sliver, &mut out);
    }
    out
}

/// The projected points, the f64 tests, the world magnitude and the tolerances of a
/// case.
pub struct Geometry {
    pub q: [[f64; 2]; 4],
    pub c: [f64; 4],
    pub dist: f64,
    pub tol: Tolerances,
    /// An ε₆₄-sliver: Σ|cᵢ|/2 ≤ 4ε₆₄ (rule 2 of the consistency rule).
    pub sliver: bool,
}

/// See [`Geometry`].
pub fn geometry(case: &Case) -> Geometry {
    let p = case.positions.map(|v| v.map(|c| c as f64));
    let s = case.scalars.map(|x| x as f64);
    let cam = &case.camera;
    let q = p.map(|v| {
        let r = cam.project(v);
        [r[0], r[1]]
    });
    let c = pass1_classify::orientation_tests(&q);
    let m = q.iter().flatten().fold(0.0f64, |a, &x| a.max(x.abs()));
    let dist = p.iter().fold(0.0f64, |a, &v| {
        let d = [0, 1, 2].map(|k| v[k] - cam.eye[k]);
        a.max((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
    });
    // Absolute rounding in world space follows the coordinates' magnitude (the clip
    // and the projection subtract absolute positions), not only the distance to the eye.
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let dist = p
        .iter()
        .fold(dist.max(norm(cam.eye)), |a, &v| a.max(norm(v)));
    let smax = s.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    let tol = tolerances(c, m, dist, smax);
    let sliver = c.iter().map(|x| x.abs()).sum::<f64>() / 2.0 <= 4.0 * tol.eps_test;
    Geometry {
        q,
        c,
        dist,
        tol,
        sliver,
    }
}

/// Holds the two records of `case` to the rules (everything after running the paths;
/// public so that tests can show that a wrong record is caught).
pub fn judge(
    case: &Case,
    twin: &TetRecordF64,
    oracle: &OracleRecord,
    table: &[TableRow; 81],
) -> Outcome {
    let mut out = Outcome::default();
    let p = case.positions.map(|v| v.map(|c| c as f64));
    let cam = &case.camera;
    if !finite_records(twin, oracle, &mut out) {
        return out;
    }
    let g = geometry(case);
    if signed_volume(&p) == 0.0 {
        for (name, l) in [("table path", twin.thickness), ("oracle", oracle.thickness)] {
            if l > g.tol.length {
                out.fail(format!(
                    "zero-volume: {name} thickness {l:e} > tolerance {:e}",
                    g.tol.length
                ));
            }
        }
    }

    let behind = !cam.is_orthographic() && p.iter().any(|&v| cam.view_depth(v) <= 0.0);
    if behind {
        // Across the eye plane the table path draws the tet as a straddler (pass 2
        // clips each fragment at the eye); wholly behind, it discards. The oracle's
        // record has no class for either (its rays are clipped one by one).
        let straddles = p.iter().any(|&v| cam.view_depth(v) > 0.0);
        let want = if straddles {
            crate::gpu::layout::CLASS_STRADDLE
        } else {
            0
        };
        if twin.class_id != want || oracle.class_id != 0 {
            out.fail(format!(
                "behind-eye: classes {} (table) / {} (oracle), expected {want} / 0",
                twin.class_id, oracle.class_id
            ));
        }
        // Neither has a thick ray: pass 2 clips every straddler fragment's own.
        if twin.thickness != 0.0 {
            out.fail(format!(
                "behind-eye: table path thickness {:e}, expected 0 (no thick ray)",
                twin.thickness
            ));
        }
        out.discarded = true;
        return out;
    }
    if !check_rows(&g, twin, oracle, table, &mut out) {
        return out;
    }
    if twin.class_id != oracle.class_id {
        class_mismatch(&g, twin, oracle, &mut out);
        out.near_degenerate = true;
        return out;
    }
    if twin.class_id == 0 {
        out.discarded = true;
        return out;
    }
    compare_fields(&g, twin, oracle, &mut out);
    // Thickness 0 with s_front ≠ s_back is harmless; thickness > 0 must be ordered.
    out
}

/// Both records finite, and a discard has thickness 0; false when judging must stop.
fn finite_records(twin: &TetRecordF64, oracle: &OracleRecord, out: &mut Outcome) -> bool {
    if !record_finite(twin) {
        out.fail(format!("nonfinite: table path record {twin:?}"));
    }
    if !oracle_finite(oracle) {
        out.fail(format!("nonfinite: oracle record {oracle:?}"));
    }
    if out.failure.is_some() {
        return false;
    }
    if twin.class_id == 0 && twin.thickness != 0.0 {
        out.fail(format!(
            "discard: table path discards with thickness {}",
            twin.thickness
        ));
    }
    if oracle.class_id == 0 && oracle.thickness != 0.0 {
        out.fail(format!(
            "discard: oracle discards with thickness {}",
            oracle.thickness
        ));
    }
    true
}

/// The table's class of the exact signs against the oracle's geometry, and the twin's
/// row against the exact signs (the consistency rule with f64's bound); false when the
/// twin's row is out of range.
fn check_rows(
    g: &Geometry,
    twin: &TetRecordF64,
    oracle: &OracleRecord,
    table: &[TableRow; 81],
    out: &mut Outcome,
) -> bool {
    let (q, c, tol) = (&g.q, &g.c, &g.tol);
    // Exact signs of the four tests, by the oracle's predicate on the same points.
    let exact = [
        orient2d(q[0], q[1], q[2]),
        orient2d(q[0], q[1], q[3]),
        orient2d(q[0], q[2], q[3]),
        orient2d(q[1], q[2], q[3]),
    ];
    let exact_row = row_of_signs(exact);
    let exact_class = table[exact_row].class_id;
    // A class-1/2 oracle discard with no segment is checked below; a table class of
    // the exact signs that differs from the oracle's geometry is a table bug.
    if exact_class != oracle.class_id && !zero_segment(oracle, exact_class) {
        out.fail(format!(
            "table: row {exact_row} of the exact signs {exact:?} has class {exact_class}, the oracle's geometry says {}",
            oracle.class_id
        ));
    }
    // The twin's row may differ from the exact one only in tests within ε₆₄ of 0, and
    // its class must be its row's (the consistency rule, with f64's bound).
    let row = twin.row as usize;
    if row >= 81 {
        out.fail(format!("class: table path row {row} out of range"));
        return false;
    }
    // A discarded record keeps the row it computed (eye plane, zero denominator).
    if twin.class_id != 0 && table[row].class_id != twin.class_id {
        out.fail(format!(
            "class: table path row {row} has class {} but the record says {}",
            table[row].class_id, twin.class_id
        ));
    }
    let signs = signs_of_row(row);
    if let Some(i) = (0..4).find(|&i| signs[i] != exact[i] && c[i].abs() > tol.eps_test) {
        out.fail(format!(
            "class: table path row {row} has sign {} for c{} = {:e} (exact sign {}), beyond ε₆₄ = {:e}",
            signs[i],
            i + 1,
            c[i],
            exact[i],
            tol.eps_test
        ));
    }
    true
}

/// The two paths disagree on the class: allowed only where one discards a sliver or a
/// tet whose kept segment is empty (both contribute nothing).
fn class_mismatch(g: &Geometry, twin: &TetRecordF64, oracle: &OracleRecord, out: &mut Outcome) {
    let c = &g.c;
    let one_discards = (twin.class_id == 0) != (oracle.class_id == 0);
    if one_discards {
        let sliver = g.sliver;
        let kept = if twin.class_id == 0 {
            oracle.thickness
        } else {
            twin.thickness
        };
        // A zero-volume tet with a non-zero projection: the clip finds no segment
        // (the oracle discards), the twin finds one of length ~0. Both contribute
        // nothing.
        let empty = kept <= g.tol.length;
        if !(sliver || empty) {
            out.fail(format!(
                "class: table class {} vs oracle class {}, Σ|c|/2 = {:e} > 4ε₆₄ and thickness {kept:e} > {:e}",
                twin.class_id,
                oracle.class_id,
                c.iter().map(|x| x.abs()).sum::<f64>() / 2.0,
                g.tol.length
            ));
        }
    }
}

/// Thick vertex, thickness, scalars and depth key within their tolerances.
fn compare_fields(g: &Geometry, twin: &TetRecordF64, oracle: &OracleRecord, out: &mut Outcome) {
    let (dist, tol) = (g.dist, &g.tol);
    // The scalars at the ends of the thick ray are interpolated at depth parameters
    // whose absolute error is ~u·dist: relative to a thickness l that is u·dist/l, so
    // the scalar tolerance widens by dist/l (a thin tet's scalars matter only in
    // proportion to l, so this loses nothing that reaches an image).
    let l = twin.thickness.max(oracle.thickness);
    let scalar_tol = tol.scalar * (1.0 + dist / l.max(f64::MIN_POSITIVE));
    let diffs = [
        (
            "thick vertex",
            (twin.thick_vertex[0] - oracle.thick_vertex[0])
                .abs()
                .max((twin.thick_vertex[1] - oracle.thick_vertex[1]).abs()),
            tol.pixels,
        ),
        (
            "thickness",
            (twin.thickness - oracle.thickness).abs(),
            tol.length,
        ),
        ("s_front", (twin.s_front - oracle.s_front).abs(), scalar_tol),
        ("s_back", (twin.s_back - oracle.s_back).abs(), scalar_tol),
        (
            "depth key",
            (twin.depth_key - oracle.depth_key).abs(),
            tol.length,
        ),
    ];
    for (name, d, t) in diffs {
        let ratio = d / t;
        out.disagreement = out.disagreement.max(ratio);
        if ratio > 1.0 {
            out.fail(format!(
                "record: {name} differs by {d:e} > tolerance {t:e} (class {})",
                twin.class_id
            ));
        }
    }
}

/// The oracle's classes 1 and 2 clip the thick ray; on a zero-volume tet the clip has
/// no segment and the oracle discards (class 0, thickness 0) where the table keeps it.
fn zero_segment(oracle: &OracleRecord, exact_class: u32) -> bool {
    oracle.class_id == 0 && matches!(exact_class, 1 | 2)
}

/// Checks a case that is not in the fuzz run (a reproducer) and returns the outcome.
pub fn replay(case: &Case) -> Outcome {
    check_case(case, crate::table::classification_table())
}
