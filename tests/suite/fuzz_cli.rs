//! `ptkit fuzz` end to end: the per-family table, JSON output and the exit status.

use std::process::Command;

fn ptkit(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(args)
        .output()
        .expect("run ptkit")
}

#[test]
fn fuzz_prints_every_family_and_succeeds() {
    let out = ptkit(&["fuzz", "--cases", "1600", "--seed", "3", "--no-repro"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ptkit::fuzz::families::Family::ALL {
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(f.name()))
            .unwrap_or_else(|| panic!("no line for {} in\n{text}", f.name()));
        let cols: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(cols[1], "100", "{line}");
        assert_eq!(cols[2], "0", "{line}");
    }
    assert!(text.contains("total               1600        0"), "{text}");
}

#[test]
fn fuzz_json_counts_cases_per_family() {
    let out = ptkit(&[
        "fuzz",
        "--cases",
        "300",
        "--family",
        "sliver",
        "--family",
        "class3-exact",
        "--json",
        "--no-repro",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["cases"], 300);
    let fams = v["families"].as_array().expect("families");
    assert_eq!(fams.len(), 2);
    assert_eq!(fams[0]["family"], "sliver");
    assert_eq!(fams[0]["cases"], 150);
    assert_eq!(fams[1]["failures"], 0);
}
