//! Perspective fragments keep their own chord: a ray from the eye may cross a tet longer
//! than the ray through the thick vertex does, so pass 2 must not clamp a perspective
//! fragment's thickness to the record's (`fragment_thickness` in pass2_raster.wgsl).
//! The corpus's seed 2 draws such a tet (`persp-row68-c4-rot90-near`: with the clamp,
//! pre-integration lost 8.8e-3 at one pixel, 99 times its budget). The gate passes it,
//! and fails it with the clamp planted back.
//!
//! Needs a GPU adapter (lavapipe in CI); `PTKIT_SKIP_GPU=1` skips loudly.

use crate::gpu_support::{gate_holds_fix, ptkit_check};
use std::path::Path;

const PASS2: &str = include_str!("../../shaders/pass2_raster.wgsl");
const CASE: &str = "persp-row68-c4-rot90-near";

/// `ptkit check --seed 2 --only CASE`: (exit code, stdout).
fn check(dir: &Path, shaders: Option<&Path>) -> (i32, String) {
    ptkit_check(&["--seed", "2", "--only", CASE], shaders, &dir.join("out"))
}

#[test]
fn a_perspective_chord_longer_than_the_thick_vertex_ray_is_kept() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, perspective chord check not run");
        return;
    }
    let from = "    if PERSPECTIVE {\n        return l;\n    }\n";
    assert_eq!(PASS2.matches(from).count(), 1);
    gate_holds_fix(
        "persp-chord",
        check,
        CASE,
        "pass2_raster.wgsl",
        &PASS2.replace(from, ""),
        "perspective chords clamped short",
    );
}
