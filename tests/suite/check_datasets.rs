//! `ptkit check` on the three NASA data sets: the gate must pass on them in CI, on the
//! default adapter and on SwiftShader (where its ICD is installed; required under
//! PTKIT_REQUIRE_SWIFTSHADER=1). Needs `PTKIT_DATASETS` (or the default
//! `../shared/datasets`); with `PTKIT_REQUIRE_DATASETS=1` their absence fails,
//! otherwise the test skips loudly.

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
    let swiftshader = std::path::Path::new(ptkit::gpu::adapters::SWIFTSHADER_ICD).is_file();
    assert!(
        swiftshader || std::env::var("PTKIT_REQUIRE_SWIFTSHADER").as_deref() != Ok("1"),
        "PTKIT_REQUIRE_SWIFTSHADER=1 but {} is missing",
        ptkit::gpu::adapters::SWIFTSHADER_ICD
    );
    if !swiftshader {
        eprintln!("SKIPPED: the NASA sets on SwiftShader (no ICD; apt-get install chromium)");
    }
    for adapter in [None, Some("swiftshader")] {
        if adapter.is_some() && !swiftshader {
            continue;
        }
        check_nasa_on(&dir, adapter);
    }
}

fn check_nasa_on(dir: &std::path::Path, adapter: Option<&str>) {
    let out_dir = std::env::temp_dir().join(format!(
        "ptkit-check-nasa-{}-{}",
        adapter.unwrap_or("default"),
        std::process::id()
    ));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ptkit"));
    if let Some(a) = adapter {
        cmd.args(["--adapter", a]).env_remove("VK_ICD_FILENAMES");
    }
    let out = cmd
        .env("PTKIT_DATASETS", dir)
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
        "check failed on the NASA sets ({adapter:?}):\n{stdout}\n{}",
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
