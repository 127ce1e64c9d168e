//! The same WGSL through the browser's compiler: Dawn (Chromium's WebGPU) compiles it
//! with Tint, on SwiftShader's Vulkan (Tint → SPIR-V) and on Mesa's OpenGL ES (Tint
//! → GLSL, compatibility mode). The quick gate must pass on both with the budgets of
//! their own rasterizers, and a captured case must replay bit for bit where it was
//! captured. Without node or `npm ci --prefix dawn` these tests skip loudly, and fail
//! under PTKIT_REQUIRE_DAWN=1 (CI).

use std::path::{Path, PathBuf};
use std::process::Command;

fn dawn_present() -> bool {
    match ptkit::gpu::api::dawn::missing() {
        None => true,
        Some(why) if std::env::var("PTKIT_REQUIRE_DAWN").as_deref() == Ok("1") => {
            panic!("PTKIT_REQUIRE_DAWN=1 but {why}")
        }
        Some(why) => {
            eprintln!("SKIPPED: {why}");
            false
        }
    }
}

fn ptkit(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args(args)
        .env_remove("WGPU_ADAPTER_NAME")
        .env("NODEVICE_SELECT", "1")
        .output()
        .expect("run ptkit");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("ptkit-dawn-{name}-{}", std::process::id()))
}

/// `ptkit check --quick` on `adapter`: PASS, on Dawn, with the probe's properties.
fn quick_gate(adapter: &str, lines: &[&str]) {
    let dir = scratch(&adapter.replace(':', "-"));
    let out = dir.to_string_lossy().into_owned();
    let (ok, stdout, stderr) = ptkit(&["--adapter", adapter, "check", "--quick", "--out", &out]);
    let tail: String = stdout.lines().rev().take(3).collect::<Vec<_>>().join("\n");
    assert!(ok, "{tail}\n{stderr}");
    assert!(stderr.contains(&format!("adapter: {adapter}")), "{stderr}");
    for line in lines {
        assert!(stderr.contains(line), "no `{line}` in\n{stderr}");
    }
    assert!(stdout.ends_with("PASS\n"), "{tail}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("check.json")).expect("report"))
            .expect("json");
    assert_eq!(doc["pass"], true);
    assert_eq!(doc["results"].as_array().map(Vec::len), Some(3791));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_quick_gate_passes_on_dawn_swiftshader() {
    if dawn_present() {
        quick_gate(
            "dawn:swiftshader",
            &[
                "sub-pixel precision: 4 bits (probe)",
                "attribute planes: from snapped vertices (probe)",
            ],
        );
    }
}

#[test]
fn the_quick_gate_passes_on_dawn_gles() {
    if dawn_present() {
        quick_gate(
            "dawn:gles",
            &[
                "sub-pixel precision: 8 bits (probe)",
                "attribute planes: from unsnapped vertices (probe)",
            ],
        );
    }
}

fn capture(adapter: &str, dir: &Path) {
    let out = dir.to_string_lossy().into_owned();
    let (ok, stdout, stderr) = ptkit(&[
        "--adapter",
        adapter,
        "capture",
        "row15-c3-rot0-0",
        "--out",
        &out,
    ]);
    assert!(ok, "{stdout}\n{stderr}");
    assert!(
        stdout.starts_with("captured row15-c3-rot0-0 (partial-pre)"),
        "{stdout}"
    );
}

fn replay(adapter: &str, dir: &Path) -> (bool, String, String) {
    ptkit(&["--adapter", adapter, "replay", &dir.to_string_lossy()])
}

/// A bundle replays bit for bit on the adapter that captured it, on wgpu and on Dawn,
/// and passes the gate on the other runtime.
#[test]
fn a_captured_case_replays_bit_for_bit_where_it_was_captured() {
    let dir = scratch("capture-lavapipe");
    capture("llvmpipe", &dir);
    let (ok, stdout, stderr) = replay("llvmpipe", &dir);
    assert!(ok, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("image: bit for bit the captured one"),
        "{stdout}"
    );
    if dawn_present() {
        let (ok, stdout, stderr) = replay("dawn:gles", &dir);
        assert!(ok && stdout.ends_with("PASS\n"), "{stdout}\n{stderr}");
        let own = scratch("capture-dawn");
        capture("dawn:swiftshader", &own);
        let (ok, stdout, stderr) = replay("dawn:swiftshader", &own);
        assert!(ok, "{stdout}\n{stderr}");
        assert!(
            stdout.contains("image: bit for bit the captured one"),
            "{stdout}"
        );
        let _ = std::fs::remove_dir_all(&own);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A truncated, an edited and another version's bundle are refused, naming the file.
#[test]
fn a_damaged_bundle_is_refused_by_name() {
    let dir = scratch("capture-damaged");
    capture("llvmpipe", &dir);
    let expect_refusal = |file: &str, what: &str| {
        let (ok, stdout, stderr) = replay("llvmpipe", &dir);
        assert!(!ok, "{stdout}");
        assert!(stderr.contains(file) && stderr.contains(what), "{stderr}");
    };
    let data = dir.join("data.bin");
    let bytes = std::fs::read(&data).unwrap();
    std::fs::write(&data, &bytes[..bytes.len() / 2]).unwrap();
    expect_refusal("data.bin", "truncated");
    let mut edited = bytes.clone();
    edited[100] ^= 1;
    std::fs::write(&data, &edited).unwrap();
    expect_refusal("data.bin", "SHA-256");
    std::fs::write(&data, &bytes).unwrap();
    let manifest = dir.join("manifest.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let old = format!("\"ptkit\": \"{}\"", env!("CARGO_PKG_VERSION"));
    assert!(text.contains(&old), "{text}");
    std::fs::write(&manifest, text.replace(&old, "\"ptkit\": \"0.0.0\"")).unwrap();
    expect_refusal("manifest.json", "written by ptkit 0.0.0");
    std::fs::write(&manifest, &text[..text.len() / 2]).unwrap();
    expect_refusal("manifest.json", "not a capture manifest");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A name that is no Dawn adapter is refused with the two that are.
#[test]
fn an_unknown_dawn_adapter_lists_the_known_ones() {
    let (ok, _, stderr) = ptkit(&["--adapter", "dawn:metal", "check", "--quick"]);
    assert!(!ok);
    assert!(
        stderr.contains("dawn:swiftshader") && stderr.contains("dawn:gles"),
        "{stderr}"
    );
}

/// A frame drawn window by window (each window's render pass drawing over the last:
/// WebGPU's `loadOp: "load"`) is bit for bit the frame drawn in one window, on both Dawn
/// adapters.
#[test]
fn windowed_frames_draw_the_one_window_image_on_dawn() {
    use ptkit::gpu::api::dawn::DawnAdapter;
    use ptkit::gpu::{GpuContext, GpuDevice, GpuRenderOptions};
    if !dawn_present() {
        return;
    }
    let mesh = ptkit::io::read_mesh("builtin:marschner-lobb:8", &Default::default())
        .unwrap()
        .mesh;
    let cam = ptkit::Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 48, 48, false);
    let (s0, s1) = mesh.scalar_range();
    let tf = crate::gpu_support::tf(&[(s0, [0.2, 0.4, 1.0], 1.0), (s1, [1.0, 0.5, 0.1], 6.0)]);
    for adapter in DawnAdapter::ALL {
        let ctx = GpuContext::on(GpuDevice::open_dawn(adapter, None).expect("Dawn adapter"));
        let render = |window_tets| {
            let opts = GpuRenderOptions {
                window_tets,
                ..Default::default()
            };
            ptkit::gpu::render_gpu(&ctx, &mesh, &cam, &tf, ptkit::Method::PartialPre, &opts)
                .unwrap()
        };
        let (whole, windowed) = (render(None), render(Some(301)));
        assert_eq!(whole.timings.chunks, 1);
        assert_eq!(windowed.timings.chunks, mesh.num_tets().div_ceil(301));
        let bits = |i: &ptkit::Image| -> Vec<u32> {
            i.pixels.iter().flatten().map(|v| v.to_bits()).collect()
        };
        assert!(
            bits(&whole.image) == bits(&windowed.image),
            "{}",
            adapter.name()
        );
        assert!(whole.image.pixels.iter().any(|p| p[3] > 0.0));
    }
}
