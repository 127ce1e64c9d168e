//! `ptkit mutants --quick` on a fixed small sample: the gate must kill nearly every
//! mutant of the two shaders that compute the picture (docs/tolerances.md "Mutants").
//!
//! Needs a GPU adapter (lavapipe in CI); `PTKIT_SKIP_GPU=1` skips loudly.

use std::process::Command;

#[test]
fn the_gate_kills_a_fixed_sample_of_shader_mutants() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, mutants test not run");
        return;
    }
    let out = std::env::temp_dir().join(format!("ptkit-mutants-test-{}", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args([
            "mutants", "--quick", "--sample", "8", "--seed", "6", "--jobs", "2", "--out",
        ])
        .arg(&out)
        .output()
        .expect("run ptkit mutants");
    assert!(
        run.status.success(),
        "ptkit mutants failed:\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("mutants.json")).unwrap()).unwrap();
    let mutants = doc["mutants"].as_array().unwrap();
    assert_eq!(mutants.len(), 8, "the sample has 8 mutants");
    let status = |s: &str| mutants.iter().filter(|m| m["status"] == s).count();
    let (killed, survived, equivalent) =
        (status("killed"), status("survived"), status("equivalent"));
    eprintln!(
        "killed {killed}, survived {survived}, equivalent {equivalent}, invalid {}, timeout {}",
        status("invalid"),
        status("timeout")
    );
    // The sample holds none of the catalogue's known gaps (docs/tolerances.md
    // "Mutants"; seed 3's sample holds one of `straddle_rect`'s slack mutants).
    // Every mutant of the sample is either killed or classified as equivalent in
    // shaders/mutants-equivalent.json (with its reason); none is invalid on lavapipe.
    // A new survivor is a gap in the gate, or an equivalent mutant to classify there.
    assert_eq!(
        survived,
        0,
        "the gate let {survived} unclassified mutants through: {:#?}",
        mutants
            .iter()
            .filter(|m| m["status"] == "survived")
            .map(|m| m["diff"].as_str().unwrap_or(""))
            .collect::<Vec<_>>()
    );
    assert_eq!(killed + equivalent + status("timeout"), 8, "{mutants:#?}");
    assert!(
        killed >= 5,
        "the sample's non-equivalent mutants are at least 5 of 8"
    );
    let _ = std::fs::remove_dir_all(&out);
}
