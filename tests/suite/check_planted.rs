//! The gate must catch bugs: each test plants one real shader bug in a copy of the
//! shaders, runs `ptkit check --quick --shaders DIR`, and asserts that the gate fails
//! at the level that isolates that bug (DESIGN.md's ladder: L1 records, L2 images).
//! A control run with unmodified copies must pass.
//!
//! Needs a GPU adapter (lavapipe in CI); `PTKIT_SKIP_GPU=1` skips loudly.

use std::path::{Path, PathBuf};
use std::process::Command;

const PASS1: &str = include_str!("../../shaders/pass1_classify.wgsl");
const PASS2: &str = include_str!("../../shaders/pass2_raster.wgsl");

fn skip() -> bool {
    let skip = std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1");
    if skip {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, planted-bug test not run");
    }
    skip
}

/// Writes the (possibly mutated) shaders into a fresh folder.
fn shader_dir(name: &str, pass1: &str, pass2: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ptkit-planted-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("pass1_classify.wgsl"), pass1).unwrap();
    std::fs::write(dir.join("pass2_raster.wgsl"), pass2).unwrap();
    dir
}

fn mutate(src: &str, from: &str, to: &str) -> String {
    assert_eq!(
        src.matches(from).count(),
        1,
        "planting needs exactly one `{from}` in the shader"
    );
    src.replacen(from, to, 1)
}

/// Runs `ptkit check ARGS --json --shaders DIR`; returns (exit code, its JSON report).
fn check_json(dir: &Path, args: &[&str]) -> (i32, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .arg("check")
        .args(args)
        .args(["--json", "--shaders"])
        .arg(dir)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .expect("run ptkit");
    let doc = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "check printed no JSON ({e}); stderr:\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.code().unwrap_or(-1), doc)
}

/// Runs the quick gate; returns (exit code, failing (level, method) pairs).
fn run_check(dir: &Path) -> (i32, Vec<(String, String)>) {
    let (code, doc) = check_json(dir, &["--quick"]);
    let failing = doc["results"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["pass"] == false)
        .map(|r| {
            (
                r["level"].as_str().unwrap().to_string(),
                r["method"].as_str().unwrap_or("-").to_string(),
            )
        })
        .collect();
    (code, failing)
}

fn assert_caught(name: &str, pass1: &str, pass2: &str, level: &str, method: Option<&str>) {
    if skip() {
        return;
    }
    let dir = shader_dir(name, pass1, pass2);
    let (code, failing) = run_check(&dir);
    eprintln!(
        "{name}: exit {code}, failing {:?}",
        failing.iter().take(8).collect::<Vec<_>>()
    );
    assert_ne!(code, 0, "{name}: the gate passed a planted bug");
    assert!(
        failing
            .iter()
            .any(|(l, m)| l == level && method.is_none_or(|want| m == want)),
        "{name}: expected a failure at {level} {method:?}, got {failing:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unmodified_copies_pass() {
    if skip() {
        return;
    }
    let dir = shader_dir("control", PASS1, PASS2);
    let (code, failing) = run_check(&dir);
    assert_eq!(code, 0, "control run failed: {failing:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn front_and_back_scalars_swapped_is_caught_by_l1() {
    let bug = mutate(
        PASS1,
        "        rec.s_front = s_near;\n        rec.s_back = s_far;",
        "        rec.s_front = s_far;\n        rec.s_back = s_near;",
    );
    assert_caught("swap", &bug, PASS2, "L1", None);
}

#[test]
fn front_and_back_scalars_swapped_is_caught_by_l2_partial_pre() {
    // Average colour and average scalar are symmetric in the two scalars; partial
    // pre-integration is not.
    let bug = mutate(
        PASS1,
        "        rec.s_front = s_near;\n        rec.s_back = s_far;",
        "        rec.s_front = s_far;\n        rec.s_back = s_near;",
    );
    assert_caught("swap-l2", &bug, PASS2, "L2", Some("partial-pre"));
}

#[test]
fn class_1_case_dropped_is_caught_by_l1() {
    let bug = mutate(PASS1, "if u > 1.0 {", "if false {");
    assert_caught("class1", &bug, PASS2, "L1", None);
}

#[test]
fn wrong_table_row_is_caught_by_l1() {
    let bug = mutate(PASS1, "27u * t.x + 9u * t.y", "27u * t.y + 9u * t.x");
    assert_caught("row", &bug, PASS2, "L1", None);
}

#[test]
fn thickness_off_by_a_factor_is_caught_by_l1_and_l2() {
    let bug = mutate(
        PASS1,
        "rec.thickness = distance(near, far) * cam.frame.x;",
        "rec.thickness = 1.25 * distance(near, far) * cam.frame.x;",
    );
    assert_caught("thickness-l1", &bug, PASS2, "L1", None);
    assert_caught("thickness-l2", &bug, PASS2, "L2", Some("average-scalar"));
}

#[test]
fn blend_factor_changed_is_caught_by_l2() {
    // The source colour no longer premultiplied by α: what a blend state of
    // (SrcAlpha, OneMinusSrcAlpha) instead of (One, OneMinusSrcAlpha) does to a
    // straight-alpha shader, planted in the shader so it travels with --shaders.
    let bug = mutate(
        PASS2,
        "return vec4<f32>(m.rgb * alpha, alpha);",
        "return vec4<f32>(m.rgb, alpha);",
    );
    assert_caught("blend", PASS1, &bug, "L2", Some("average-scalar"));
}

#[test]
fn psi_table_transposed_is_caught_by_l2() {
    // The METHOD_PARTIAL_PRE arm's lookup (the line after it is the arm's own return).
    let arm = "let psi = psi_lookup(d_f, d_b);\n            return vec4<f32>(f.rgb";
    let bug = mutate(
        PASS2,
        arm,
        &arm.replace("psi_lookup(d_f, d_b)", "psi_lookup(d_b, d_f)"),
    );
    assert_caught("psi", PASS1, &bug, "L2", Some("partial-pre"));
}

#[test]
fn split_piece_psi_transposed_is_caught_by_l2() {
    // The same bug in `linear_piece`, which only split-partial-pre calls.
    let piece = "let psi = psi_lookup(d_f, d_b);\n    return vec4<f32>(max(";
    let bug = mutate(
        PASS2,
        piece,
        &piece.replace("psi_lookup(d_f, d_b)", "psi_lookup(d_b, d_f)"),
    );
    assert_caught("split-psi", PASS1, &bug, "L2", Some("split-partial-pre"));
}

#[test]
fn tf_texel_index_rounded_is_caught_by_l2() {
    // Issue 15's example: the texel index rounded, so the weight runs over [−0.5, 0.5).
    // Off by up to half a texel's change of k and τ: the old global-Lipschitz budget
    // passed it at 0.73 of itself.
    let bug = mutate(
        PASS2,
        "let i = min(u32(floor(u)), n - 2u);",
        "let i = min(u32(floor(u + 0.5)), n - 2u);",
    );
    assert_caught("tf-round", PASS1, &bug, "L2", None);
}

#[test]
fn perspective_fragment_thickness_is_caught_by_l2() {
    // Perspective views were never gated: the per-fragment clip could be broken at will.
    let bug = mutate(
        PASS2,
        "return vec3<f32>(s_front, s_back, (t_out - t_in) * cam.frame.x);",
        "return vec3<f32>(s_front, s_back, 1.01 * (t_out - t_in) * cam.frame.x);",
    );
    assert_caught("persp-l2", PASS1, &bug, "L2", None);
}

#[test]
fn perspective_segment_parameter_is_caught_by_l1() {
    // Pass 1's perspective branch (screen parameter → 3-D parameter) with the two
    // depths swapped.
    let bug = mutate(
        PASS1,
        "return u * fa / ((1.0 - u) * fb + u * fa);",
        "return u * fb / ((1.0 - u) * fa + u * fb);",
    );
    assert_caught("persp-l1", &bug, PASS2, "L1", None);
}

/// Runs `ptkit check ARGS` with shader `file` replaced by `src` (the others shipped);
/// returns its exit code and its first result at `level`.
fn check_level_with(
    name: &str,
    file: &str,
    src: &str,
    args: &[&str],
    level: &str,
) -> (i32, serde_json::Value) {
    let dir = shader_dir(name, PASS1, PASS2);
    std::fs::write(dir.join(file), src).unwrap();
    let (code, doc) = check_json(&dir, args);
    let _ = std::fs::remove_dir_all(&dir);
    let result = doc["results"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["level"] == level)
        .unwrap_or_else(|| panic!("a {level} result"))
        .clone();
    (code, result)
}

/// `ptkit check ARGS` with the shipped `file` (`shipped`) passes, and with each
/// `(name, before, after)` planted in it fails at `level`. Returns the control's result
/// at `level`.
fn assert_each_planted_fails_at(
    file: &str,
    shipped: &str,
    args: &[&str],
    level: &str,
    bugs: &[(&str, &str, &str)],
) -> serde_json::Value {
    let (code, control) = check_level_with(&format!("{level}-control"), file, shipped, args, level);
    assert_eq!(code, 0, "control: {control}");
    for &(name, before, after) in bugs {
        let (code, result) =
            check_level_with(name, file, &mutate(shipped, before, after), args, level);
        eprintln!("{name}: {result}");
        assert_ne!(code, 0, "{name}: the gate passed a planted bug");
        assert_eq!(result["pass"], false, "{name}: {result}");
    }
    control
}

/// Level `draw`'s frames on kept buffers (sessions 15, 16): scatter_main also running
/// record `count`, one past the chunk, reads the previous frame's scan entry there and
/// writes its stale triangles (#838); one scan block too many where the count is ≡ 0 or
/// 255 mod 256 reads the total the previous frame left in the block past the count
/// (#798; the draw level picks a culled frame's cut to land on that residue). Fresh
/// buffers hold zeroes at those entries, so only a frame on buffers kept from a longer
/// one shows them. The jittered mesh (20,480 tets) is in the draw level's size range;
/// the same command with the shipped shaders passes.
#[test]
fn compaction_past_the_count_is_caught_by_level_draw_on_kept_buffers() {
    if skip() {
        return;
    }
    let control = assert_each_planted_fails_at(
        "pass2_compact.wgsl",
        include_str!("../../shaders/pass2_compact.wgsl"),
        &["builtin:jittered", "--size", "96"],
        "draw",
        &[
            (
                "compact-past-count",
                "if i >= compact.count {",
                "if i > compact.count {",
            ),
            (
                "compact-extra-block",
                "let blocks = (compact.count + SCAN_GROUP - 1u) / SCAN_GROUP;",
                "let blocks = (compact.count + SCAN_GROUP + 1u) / SCAN_GROUP;",
            ),
        ],
    );
    let detail = control["detail"].as_str().unwrap();
    assert!(detail.contains("on the kept buffers"), "{detail}");
}

/// Level `sort` on the centroid keys' case: the lattice seen along −z with
/// its centre vertex 1.5·2⁻³⁶ off its plane. Three slips in `centroid_keys.wgsl`'s exact
/// integer arithmetic that no other view reaches: the negation's low word off by two
/// (#896), its carry subtracted (#898), and the quantisation's shift of −32 taken as a
/// shift (#866, which WGSL reduces modulo 32). The same case with the shipped shaders
/// passes.
#[test]
fn centroid_key_integer_edges_are_caught_by_level_sort() {
    if skip() {
        return;
    }
    assert_each_planted_fails_at(
        "centroid_keys.wgsl",
        include_str!("../../shaders/centroid_keys.wgsl"),
        &["--quick", "--only", "ortho along -z"],
        "sort",
        &[
            (
                "keys-negation-low",
                "let lo = ~m.lo + 1u;",
                "let lo = ~m.lo - 1u;",
            ),
            (
                "keys-negation-carry",
                "return U64(~m.hi + select(0u, 1u, lo == 0u), lo);",
                "return U64(~m.hi - select(0u, 1u, lo == 0u), lo);",
            ),
            (
                "keys-shift-32",
                "} else if s > -32 {",
                "} else if s >= -32 {",
            ),
        ],
    );
}

/// L2 on the straddler whose eye-plane crossing lies 0.07 units right of the view axis,
/// inside `straddle_rect`'s slack (the catalogue's mutant #410): a slack of
/// (|v_i| − |v_j|)/4096 is negative there, so the crossing opens neither side of the
/// rectangle and the pixels right of the front vertices lose the tet's thin wedge
/// (2,496 of 4,096 pixels over budget on lavapipe). The same case with the shipped
/// shaders passes.
#[test]
fn straddle_slack_difference_is_caught_by_l2() {
    if skip() {
        return;
    }
    let control = assert_each_planted_fails_at(
        "pass2_raster.wgsl",
        PASS2,
        &["--quick", "--only", "straddle-slack-axis"],
        "L2",
        &[(
            "straddle-slack-difference",
            "let slack = (abs(v[i].xy) + abs(v[j].xy)) / 4096.0;",
            "let slack = (abs(v[i].xy) - abs(v[j].xy)) / 4096.0;",
        )],
    );
    assert_eq!(control["pass"], true, "{control}");
}
