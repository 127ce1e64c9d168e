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
            "mutants", "--quick", "--sample", "8", "--seed", "3", "--jobs", "2", "--out",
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
    let (killed, survived, invalid) = (status("killed"), status("survived"), status("invalid"));
    eprintln!(
        "killed {killed}, survived {survived}, invalid {invalid}, timeout {}",
        status("timeout")
    );
    // The quick run kills 22 of 24 (92 %, one survivor equivalent); a sample of 8 may
    // hold one more equivalent mutant, not three.
    assert!(
        killed + status("timeout") >= 6,
        "the gate let {survived} of 8 mutants through: {:#?}",
        mutants
            .iter()
            .filter(|m| m["status"] != "killed")
            .map(|m| m["diff"].as_str().unwrap_or(""))
            .collect::<Vec<_>>()
    );
    let _ = std::fs::remove_dir_all(&out);
}
