//! Property tests of the 81-row table and the table path against the oracle, covering
//! every one of the 50 valid rows with exact (integer/dyadic) coordinates.
//!
//! Construction: each valid row's integer witness (from the table's own search) is
//! mapped by a random integer affine map of positive determinant, which preserves every
//! orientation sign exactly, then scaled by 2^k and translated; the screen points are
//! lifted to world points with random dyadic depths under a top-down orthographic
//! camera of 1 pixel per world unit, so the projection reproduces them exactly.
//!
//! Bounds: all inputs are dyadic with magnitudes below 2^10, so every f64 operation of
//! both paths has relative error ≤ 2^-53 per step; the longest chain (class 2's crossing
//! followed by two lerps and a distance) has under 20 steps. The stated bound
//! |Δ| ≤ 1e-9 · (1 + extent), extent = the tet's largest coordinate magnitude, is
//! ~10^4 times looser than that worst case and ~10^6 times tighter than a wrong formula.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use ptkit::cpu::pass1_classify::{self, TetRecordF64};
use ptkit::table::{self, classification_table, table_rows, TableRow, N_TRI};
use ptkit_reference::classify::{classify_projection, polygon_area2};
use ptkit_reference::record::{tet_record, OracleRecord};
use ptkit_reference::{Camera, Projection};

fn camera() -> Camera {
    Camera::look_at(
        [0.0, 0.0, 100.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        64,
        64,
        Projection::Orthographic { half_height: 32.0 },
    )
}

#[derive(Clone, Debug)]
struct Case {
    row: usize,
    positions: [[f64; 3]; 4],
    scalars: [f64; 4],
}

fn signed_volume(p: &[[f64; 3]; 4]) -> f64 {
    let d = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let (a, b, c) = (d(p[1], p[0]), d(p[2], p[0]), d(p[3], p[0]));
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// Tets whose projection lands exactly in `row`.
fn tet_in_row(row: usize) -> impl Strategy<Value = Case> {
    let witness = table_rows()[row]
        .witness
        .expect("valid rows have a witness");
    (
        prop::array::uniform4(-3i64..=3),
        (-20i64..=20, -20i64..=20),
        -2i32..=2,
        prop::array::uniform4(-64i64..=64),
        prop::array::uniform4(-16i64..=16),
    )
        .prop_filter("orientation-preserving", |(m, _, _, _, _)| {
            m[0] * m[3] - m[1] * m[2] > 0
        })
        .prop_map(move |(m, (tx, ty), k, zs, ss)| {
            let scale = 2f64.powi(k);
            let mut positions = [[0.0; 3]; 4];
            for i in 0..4 {
                let [x, y] = witness[i];
                let sx = ((m[0] * x + m[1] * y) as f64) * scale + tx as f64;
                let sy = ((m[2] * x + m[3] * y) as f64) * scale + ty as f64;
                // World (x, y) projects to screen (32 + x, 32 − y): world y = −sy puts
                // the tet at screen (32 + sx, 32 + sy), a pure translation.
                positions[i] = [sx, -sy, zs[i] as f64 / 8.0];
            }
            Case {
                row,
                positions,
                scalars: ss.map(|s| s as f64 / 4.0),
            }
        })
        .prop_filter("non-zero volume", |c| signed_volume(&c.positions) != 0.0)
}

fn screen(cam: &Camera, p: &[[f64; 3]; 4]) -> [[f64; 2]; 4] {
    p.map(|v| {
        let q = cam.project(v);
        [q[0], q[1]]
    })
}

fn area2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Every check of one tet; `expect_row` when the construction fixes the row.
fn check_tet(
    cam: &Camera,
    p: &[[f64; 3]; 4],
    s: &[f64; 4],
    expect_row: Option<usize>,
) -> Result<(TetRecordF64, OracleRecord), TestCaseError> {
    let table: &[TableRow; 81] = classification_table();
    let rec = pass1_classify::classify(cam, p, s, table);
    let oracle = tet_record(p, s, cam);
    if let Some(row) = expect_row {
        prop_assert_eq!(rec.row as usize, row);
    }
    let entry = table[rec.row as usize];
    prop_assert!(entry.class_id != 0, "row {} is invalid", rec.row);
    prop_assert_eq!(rec.class_id, oracle.class_id, "row {}", rec.row);
    prop_assert_eq!(entry.n_tri, N_TRI[rec.class_id as usize]);

    let extent = p.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()))
        + s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let bound = 1e-9 * (1.0 + extent);
    let close = |a: f64, b: f64| approx::abs_diff_eq!(a, b, epsilon = bound);
    prop_assert!(
        close(rec.thick_vertex[0], oracle.thick_vertex[0])
            && close(rec.thick_vertex[1], oracle.thick_vertex[1]),
        "thick vertex {:?} vs oracle {:?}",
        rec.thick_vertex,
        oracle.thick_vertex
    );
    prop_assert!(
        close(rec.thickness, oracle.thickness),
        "thickness {} vs {}",
        rec.thickness,
        oracle.thickness
    );
    prop_assert!(
        close(rec.s_front, oracle.s_front),
        "s_front {} vs {}",
        rec.s_front,
        oracle.s_front
    );
    prop_assert!(
        close(rec.s_back, oracle.s_back),
        "s_back {} vs {}",
        rec.s_back,
        oracle.s_back
    );
    prop_assert!(close(rec.depth_key, oracle.depth_key));

    // The fan tiles the projected hull: every triangle has the same orientation, none
    // is flat, and their areas add up to the hull's.
    let q = screen(cam, p);
    let n = entry.n_tri as usize;
    let areas: Vec<f64> = (0..n)
        .map(|i| {
            let a = q[rec.fan[i] as usize];
            let b = q[rec.fan[(i + 1) % 4] as usize];
            area2(rec.thick_vertex, a, b)
        })
        .collect();
    let hull = polygon_area2(&q, &oracle.projection.hull).abs();
    prop_assert!(hull > 0.0);
    let same_side = areas.iter().all(|&a| a > bound) || areas.iter().all(|&a| a < -bound);
    prop_assert!(same_side, "fan areas {:?}", areas);
    let sum: f64 = areas.iter().map(|a| a.abs()).sum();
    prop_assert!(
        (sum - hull).abs() <= bound * hull.max(1.0),
        "fan {sum} vs hull {hull}"
    );
    Ok((rec, oracle))
}

const CASES_PER_ROW: u32 = 256;

#[test]
fn every_valid_row_agrees_with_the_oracle() {
    let cam = camera();
    let mut counts = Vec::new();
    for info in table_rows().iter().filter(|r| r.gpu.class_id != 0) {
        let mut runner = TestRunner::new(Config {
            cases: CASES_PER_ROW,
            failure_persistence: None,
            ..Config::default()
        });
        let ran = std::cell::Cell::new(0u32);
        let result = runner.run(&tet_in_row(info.row), |c| {
            ran.set(ran.get() + 1);
            check_tet(&cam, &c.positions, &c.scalars, Some(c.row)).map(|_| ())
        });
        if let Err(e) = result {
            panic!("row {}: {e}", info.row);
        }
        counts.push((info.row, info.gpu.class_id, ran.get()));
    }
    println!("row class cases");
    for (row, class, n) in &counts {
        println!("{row:>3} {class:>5} {n:>5}");
    }
    let total: u32 = counts.iter().map(|c| c.2).sum();
    println!("{} rows, {} cases", counts.len(), total);
    assert_eq!(counts.len(), 50);
    assert!(counts.iter().all(|c| c.2 >= CASES_PER_ROW));
}

#[test]
fn valid_rows_by_class_and_invalid_rows_by_rule() {
    let mut per_class = [0; 5];
    for info in table_rows() {
        per_class[info.gpu.class_id as usize] += 1;
        let zeros = info.signs.iter().filter(|&&s| s == 0).count();
        let invalid_by_rule = zeros >= 3 || !table::consistent_with_identity(info.signs);
        assert_eq!(info.gpu.class_id == 0, invalid_by_rule, "row {}", info.row);
        // Realisable exactly when consistent (the search realises rows with ≥ 3 zeros
        // only as row 40, all four points on a line).
        assert_eq!(
            info.witness.is_some(),
            table::consistent_with_identity(info.signs),
            "row {}",
            info.row
        );
    }
    assert_eq!(per_class, [31, 8, 6, 24, 12]);
    // Three or more zero tests force the fourth by the identity: only row 40 exists.
    for info in table_rows() {
        let zeros = info.signs.iter().filter(|&&s| s == 0).count();
        if zeros >= 3 {
            assert_eq!(info.witness.is_some(), info.row == 40, "row {}", info.row);
        }
    }
}

proptest! {
    #![proptest_config(Config { cases: 4096, failure_persistence: None, ..Config::default() })]

    /// c1 − c2 + c3 − c4 = 0 exactly (integers), and random small configurations, many
    /// degenerate, land only in valid rows or row 40, where the oracle agrees they are
    /// degenerate.
    #[test]
    fn identity_and_only_row_40_is_reached(
        pts in prop::array::uniform4(prop::array::uniform2(-2i64..=2)),
    ) {
        let c = table::orientation_tests_i64(&pts);
        prop_assert_eq!(c[0] - c[1] + c[2] - c[3], 0);
        let row = table::row_of_signs(c.map(|x| x.signum() as i32));
        let entry = classification_table()[row];
        let q = pts.map(|v| v.map(|x| x as f64));
        let oracle = classify_projection(&q);
        if entry.class_id == 0 {
            prop_assert_eq!(row, 40);
            prop_assert_eq!(oracle.class.id(), 0);
        } else {
            prop_assert_eq!(entry.class_id, oracle.class.id());
        }
        let zeros = c.iter().filter(|&&x| x == 0).count();
        if zeros >= 3 {
            prop_assert_eq!(oracle.class.id(), 0);
        }
    }

    /// General position under arbitrary cameras, orthographic and perspective: the table
    /// path still equals the oracle (classes 1 and 2 almost surely).
    #[test]
    fn random_tets_and_cameras(
        p in prop::array::uniform4(prop::array::uniform3(-1.0f64..1.0)),
        s in prop::array::uniform4(-2.0f64..2.0),
        az in 0.0f64..360.0,
        el in -80.0f64..80.0,
        perspective in any::<bool>(),
    ) {
        prop_assume!(signed_volume(&p).abs() > 1e-3);
        let cam = Camera::fit(([-1.0; 3], [1.0; 3]), az, el, 1.0, 256, 256, perspective);
        let q = screen(&cam, &p);
        // Keep clear of near-degenerate projections, where the f64 rounding of the
        // projection itself decides the class.
        let c = pass1_classify::orientation_tests(&q);
        prop_assume!(c.iter().all(|x| x.abs() > 1e-6));
        check_tet(&cam, &p, &s, None)?;
    }
}
