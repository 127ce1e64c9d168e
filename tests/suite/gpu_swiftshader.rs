//! The gate on a second conformant Vulkan implementation: SwiftShader (Debian's
//! chromium package), whose rasterizer has Vulkan's minimum sub-pixel precision (4
//! bits) and sets its attribute planes up from snapped vertices, where lavapipe has 8
//! bits and unsnapped planes. The budgets come from the adapter the check runs on, so
//! the quick gate must pass there with no false alarm, the probe must find those
//! properties, and `ptkit adapters` must list both. Without the ICD file these tests
//! skip loudly, and fail under PTKIT_REQUIRE_SWIFTSHADER=1 (CI).

use std::process::Command;

fn swiftshader_present() -> bool {
    if std::path::Path::new(ptkit::gpu::adapters::SWIFTSHADER_ICD).is_file() {
        return true;
    }
    if std::env::var("PTKIT_REQUIRE_SWIFTSHADER").as_deref() == Ok("1") {
        panic!(
            "PTKIT_REQUIRE_SWIFTSHADER=1 but {} is missing (apt-get install chromium)",
            ptkit::gpu::adapters::SWIFTSHADER_ICD
        );
    }
    eprintln!("SKIPPED: no SwiftShader ICD; `apt-get install chromium` brings it");
    false
}

fn ptkit(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(args)
        .env_remove("VK_ICD_FILENAMES")
        .env_remove("WGPU_ADAPTER_NAME")
        .output()
        .expect("run ptkit");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_quick_gate_passes_on_swiftshader_with_its_own_budgets() {
    if !swiftshader_present() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("ptkit-swiftshader-{}", std::process::id()));
    let out = dir.to_string_lossy().into_owned();
    let (ok, stdout, stderr) = ptkit(&[
        "--adapter",
        "swiftshader",
        "check",
        "--quick",
        "--out",
        &out,
    ]);
    let tail: String = stdout.lines().rev().take(3).collect::<Vec<_>>().join("\n");
    assert!(ok, "{tail}\n{stderr}");
    assert!(stderr.contains("adapter: SwiftShader"), "{stderr}");
    for line in [
        "sub-pixel precision: 4 bits (probe)",
        "coverage rule: nearest-4bit (probe)",
        "attribute planes: from snapped vertices (probe)",
    ] {
        assert!(stderr.contains(line), "no `{line}` in\n{stderr}");
    }
    assert!(!stderr.contains("DEVIATION"), "{stderr}");
    assert!(stdout.ends_with("PASS\n"), "{tail}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("check.json")).expect("report"))
            .expect("json");
    assert_eq!(
        doc["rasterizer"]["subpixel_bits"], 4,
        "{}",
        doc["rasterizer"]
    );
    assert_eq!(doc["rasterizer"]["planes"], "snapped");
    assert_eq!(doc["rasterizer"]["planes_from"], "probe");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn adapters_lists_lavapipe_and_swiftshader_with_their_properties() {
    if !swiftshader_present() {
        return;
    }
    let (ok, stdout, stderr) = ptkit(&["adapters"]);
    assert!(ok, "{stdout}\n{stderr}");
    assert!(stdout.contains("SwiftShader"), "{stdout}");
    assert!(stdout.contains("llvmpipe"), "{stdout}");
    assert!(
        stdout.contains("sub-pixel precision: 8 bits (probe)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("sub-pixel precision: 4 bits (probe)"),
        "{stdout}"
    );
}

#[test]
fn an_adapter_that_matches_nothing_is_a_clear_error() {
    let (ok, stdout, stderr) = ptkit(&["--adapter", "no-such-gpu", "check", "--quick"]);
    assert!(!ok, "{stdout}");
    assert!(
        stderr.contains("\"no-such-gpu\" matches none of the adapters found"),
        "{stderr}"
    );
    assert!(stderr.contains("ptkit adapters"), "{stderr}");
}
