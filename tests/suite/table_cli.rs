//! `ptkit classify`: the printed table and the two-method classification of one tet.

use std::process::Command;

fn ptkit(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(args)
        .output()
        .expect("run ptkit");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn table_has_81_rows_with_50_valid() {
    let (ok, out) = ptkit(&["classify", "--table"]);
    assert!(ok);
    let rows: Vec<&str> = out.lines().skip(1).collect();
    assert_eq!(rows.len(), 81);
    let class_of = |l: &str| l.split_whitespace().nth(5).unwrap_or("").to_string();
    let count = |c: &str| rows.iter().filter(|l| class_of(l) == c).count();
    assert_eq!(
        [count("1"), count("2"), count("3"), count("4"), count("-")],
        [8, 6, 24, 12, 31]
    );
    // Row 40 is all tests zero: degenerate.
    assert!(
        rows[40].starts_with(" 40   1  1  1  1      -"),
        "{}",
        rows[40]
    );
}

#[test]
fn one_tet_by_both_methods() {
    // Vertex 3 inside the triangle of the others: class 1, thick vertex (1, 1).
    let (ok, out) = ptkit(&["classify", "0", "0", "4", "0", "0", "4", "1", "1", "--json"]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["agree"], true);
    assert_eq!(v["table"]["class"], 1);
    assert_eq!(v["geometry"]["class"]["inner"], 3);
    assert_eq!(v["table"]["thick_vertex"], serde_json::json!([1.0, 1.0]));
    // Negative coordinates parse; vertex 2 at the middle of edge 01: class 3.
    let (ok, out) = ptkit(&["classify", "-2", "0", "2", "0", "0", "0", "0", "-3"]);
    assert!(ok, "{out}");
    assert!(out.contains("class 3") && out.contains("agree"), "{out}");
}

#[test]
fn wrong_arity_is_an_error() {
    let (ok, _) = ptkit(&["classify", "1", "2", "3"]);
    assert!(!ok);
}
