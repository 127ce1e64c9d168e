//! The fuzz families make what they say, and the checks catch what they should.

use ptkit::cpu::pass1_classify;
use ptkit::fuzz::checks::{check_case, judge, replay};
use ptkit::fuzz::families::{generate, top_camera, Case, Family};
use ptkit::fuzz::{run_family, shrink};
use ptkit::table::classification_table;
use ptkit_reference::record::tet_record;
use ptkit_reference::{TetMesh, TfPoint};

fn f64s(c: &Case) -> ([[f64; 3]; 4], [f64; 4]) {
    (
        c.positions.map(|v| v.map(|x| x as f64)),
        c.scalars.map(|x| x as f64),
    )
}

fn cases(f: Family, n: u64) -> impl Iterator<Item = Case> {
    (0..n).map(move |i| generate(f, 7, i))
}

#[test]
fn generation_is_reproducible() {
    for f in Family::ALL {
        let a = generate(f, 3, 11);
        let b = generate(f, 3, 11);
        // NaN != NaN, so compare the JSON-free debug text.
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{}", f.name());
        assert_ne!(a.seed, generate(f, 3, 12).seed);
    }
}

#[test]
fn exact_families_land_exactly() {
    let t = classification_table();
    // Class 4 unless the other two points are collinear with the pair (then degenerate).
    let mut class4 = 0;
    for c in cases(Family::Class4Exact, 500) {
        let (p, s) = f64s(&c);
        let r = tet_record(&p, &s, &c.camera);
        assert!(r.class_id == 4 || r.class_id == 0, "{c:?}");
        class4 += (r.class_id == 4) as u32;
        assert_eq!(
            pass1_classify::classify(&c.camera, &p, &s, t).class_id,
            r.class_id
        );
    }
    assert!(class4 > 450, "only {class4} of 500 class-4 cases");
    let mut class3 = 0;
    for c in cases(Family::Class3Exact, 500) {
        let (p, s) = f64s(&c);
        let r = tet_record(&p, &s, &c.camera);
        class3 += (r.class_id == 3) as u32;
        assert_eq!(
            pass1_classify::classify(&c.camera, &p, &s, t).class_id,
            r.class_id
        );
    }
    assert!(class3 > 450, "only {class3} of 500 class-3 cases");
    for c in cases(Family::MultiZero, 300) {
        let (p, s) = f64s(&c);
        let q = p.map(|v| {
            let r = c.camera.project(v);
            [r[0], r[1]]
        });
        let zeros = pass1_classify::orientation_tests(&q)
            .iter()
            .filter(|&&x| x == 0.0)
            .count();
        assert!(zeros >= 3, "{zeros} zero tests: {c:?}");
        assert_eq!(pass1_classify::classify(&c.camera, &p, &s, t).class_id, 0);
        assert_eq!(tet_record(&p, &s, &c.camera).class_id, 0);
    }
}

#[test]
fn special_families_have_their_property() {
    for c in cases(Family::BehindEye, 200) {
        let (p, _) = f64s(&c);
        assert!(p.iter().any(|&v| c.camera.view_depth(v) <= 0.0));
    }
    for c in cases(Family::Coincident, 200) {
        let p = c.positions;
        assert!((0..4).any(|i| (i + 1..4).any(|j| p[i] == p[j])));
    }
    // γ = D/(D+1) rounds to 1 in f32 once D > 2^24; τ ≥ 1e7 with l ~ 1 does that.
    let mut gamma_one = 0;
    for c in cases(Family::TauHuge, 200) {
        let tau = c.tf.iter().map(|p| p.tau).fold(0.0, f64::max);
        let d = (tau * 0.1) as f32;
        gamma_one += (d / (d + 1.0) == 1.0) as u32;
    }
    assert!(gamma_one > 150, "{gamma_one}");
    for c in cases(Family::NonFinite, 200) {
        let bad = c
            .positions
            .iter()
            .flatten()
            .chain(&c.scalars)
            .any(|x| !x.is_finite());
        assert!(bad);
        assert!(
            TetMesh::new(c.positions.to_vec(), c.scalars.to_vec(), vec![[0, 1, 2, 3]]).is_err()
        );
    }
    let mut min_e = 0i32;
    let mut max_e = 0i32;
    for c in cases(Family::Scales, 2000) {
        for x in c.positions.iter().flatten().filter(|x| **x != 0.0) {
            let e = x.abs().log10().floor() as i32;
            min_e = min_e.min(e);
            max_e = max_e.max(e);
        }
    }
    assert!(min_e <= -29 && max_e >= 29, "{min_e}..{max_e}");
}

#[test]
fn every_family_passes_a_short_run() {
    for f in Family::ALL {
        let st = run_family(f, 2000, 42, &|_| {});
        assert_eq!(st.cases, 2000);
        assert_eq!(st.failures, 0, "{}: {:?}", f.name(), st.failing.first());
        assert!(st.worst_disagreement <= 1.0);
    }
}

/// Class 1 by hand (as in the oracle's record test): base in z = 0, apex above (1, 1).
fn class1_case() -> Case {
    Case {
        family: Family::Generic,
        seed: 0,
        positions: [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [0.0, 4.0, 0.0],
            [1.0, 1.0, 3.0],
        ],
        scalars: [0.0, 0.0, 0.0, 3.0],
        camera: top_camera(),
        tf: vec![
            TfPoint {
                s: 0.0,
                k: [1.0, 0.5, 0.0],
                tau: 0.5,
            },
            TfPoint {
                s: 3.0,
                k: [0.0, 0.5, 1.0],
                tau: 2.0,
            },
        ],
    }
}

#[test]
fn wrong_records_are_caught() {
    let t = classification_table();
    let c = class1_case();
    let (p, s) = f64s(&c);
    let twin = pass1_classify::classify(&c.camera, &p, &s, t);
    let oracle = tet_record(&p, &s, &c.camera);
    assert_eq!((twin.class_id, oracle.class_id), (1, 1));
    assert_eq!(twin.thickness, 3.0);
    assert!(replay(&c).failure.is_none());
    // A relative error of 1e-9 in any field is far beyond 256 ulps here.
    let mut bad = twin;
    bad.thickness *= 1.0 + 1e-9;
    let o = judge(&c, &bad, &oracle, t);
    assert_eq!(o.kind(), Some("record"), "{o:?}");
    let mut bad = twin;
    bad.s_back += 1e-9;
    assert_eq!(judge(&c, &bad, &oracle, t).kind(), Some("record"));
    let mut bad = twin;
    bad.class_id = 2;
    bad.row = 0;
    assert_eq!(judge(&c, &bad, &oracle, t).kind(), Some("class"));
    let mut bad = twin;
    bad.class_id = 0;
    assert_eq!(judge(&c, &bad, &oracle, t).kind(), Some("discard"));
    let mut bad = twin;
    bad.depth_key = f64::NAN;
    assert_eq!(judge(&c, &bad, &oracle, t).kind(), Some("nonfinite"));
    // Rounding-level differences pass.
    let mut ok = twin;
    ok.thickness *= 1.0 + 4.0 * f64::EPSILON;
    assert!(judge(&c, &ok, &oracle, t).failure.is_none());
}

#[test]
fn shrinking_keeps_the_failure_and_simplifies() {
    // A NaN camera makes every record non-finite: a failing case to shrink.
    let mut c = generate(Family::Generic, 1, 0);
    c.camera.forward = [f64::NAN; 3];
    let t = classification_table();
    let kind = check_case(&c, t).kind().map(str::to_string);
    assert_eq!(kind.as_deref(), Some("nonfinite"));
    let small = shrink::shrink(&c, "nonfinite", t);
    assert_eq!(check_case(&small, t).kind(), Some("nonfinite"));
    assert!(
        small.positions.iter().flatten().all(|&x| x == 0.0),
        "{small:?}"
    );
    assert!(small.scalars.iter().all(|&x| x == 0.0));
}

#[test]
fn reproducers_round_trip_including_non_finite_cases() {
    let dir = std::env::temp_dir().join(format!("ptkit-fuzz-repro-{}", std::process::id()));
    for f in [Family::Sliver, Family::Scales, Family::NonFinite] {
        let case = generate(f, 5, 3);
        let r = ptkit::fuzz::repro::Reproducer {
            case: case.clone(),
            failure: "kind: test".into(),
        };
        let path = ptkit::fuzz::repro::write(&dir, &r).expect("write");
        let back = ptkit::fuzz::repro::read(&path).expect("read");
        assert_eq!(
            format!("{:?}", back.case),
            format!("{case:?}"),
            "{}",
            f.name()
        );
        assert_eq!(back.failure, "kind: test");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
