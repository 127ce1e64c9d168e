//! `ptkit check` on the three NASA data sets: the gate must pass on them in CI.
//! Needs `PTKIT_DATASETS` (or the default `../shared/datasets`); with
//! `PTKIT_REQUIRE_DATASETS=1` their absence fails, otherwise the test skips loudly.

use std::process::Command;

#[test]
fn check_passes_on_the_nasa_data_sets() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, check on the NASA sets not run");
        return;
    }
    let Some(dir) = ptkit::io::datasets_dir() else {
        assert_ne!(
            std::env::var("PTKIT_REQUIRE_DATASETS").as_deref(),
            Ok("1"),
            "PTKIT_REQUIRE_DATASETS=1 but the data sets are missing (set PTKIT_DATASETS)"
        );
        eprintln!("SKIPPED: NASA data sets not found (set PTKIT_DATASETS)");
        return;
    };
    let out_dir = std::env::temp_dir().join(format!("ptkit-check-nasa-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .env("PTKIT_DATASETS", &dir)
        .args([
            "check",
            "nasa:bluntfin",
            "nasa:comb",
            "nasa:post",
            "--size",
            "256",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .expect("run ptkit check");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "check failed on the NASA sets:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("PASS"));
    for name in ["bluntfin", "comb", "post"] {
        assert!(
            stdout.contains(name),
            "no result line for {name}:\n{stdout}"
        );
    }
}
