//! Fans across the image's edge keep their interpolation: lavapipe interpolated a
//! `@interpolate(linear)` varying wrongly on fan triangles it clips at the viewport
//! (a `builtin:jittered` tet whose thick vertex lies just above the top edge in the
//! fitted orthographic view at zoom 16: thickness 17 % too large, the whole mesh view
//! failing L2 at 4.5× its budget from zoom 16 on). Pass 2 interpolates the segment
//! perspective-correctly instead, which with w = 1 at every vertex is the same
//! arithmetic. The gate passes the corpus's `fan-across-viewport-edge` cases, and fails
//! them with `linear` planted back (docs/tolerances.md "Fans across the viewport's edge").
//!
//! Needs a GPU adapter (lavapipe in CI); `PTKIT_SKIP_GPU=1` skips loudly.

use crate::gpu_support::{has_l2_failure, ptkit_check};
use std::path::Path;

const PASS2: &str = include_str!("../../shaders/pass2_raster.wgsl");
const CASE: &str = "fan-across-viewport-edge";

/// `ptkit check --corpus sample --only CASE`: (exit code, stdout).
fn check(dir: &Path, shaders: Option<&Path>) -> (i32, String) {
    ptkit_check(
        &["--corpus", "sample", "--only", CASE],
        shaders,
        &dir.join("out"),
    )
}

#[test]
fn fans_across_the_viewport_edge_are_interpolated_right() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, viewport-edge check not run");
        return;
    }
    let dir = std::env::temp_dir().join(format!("ptkit-viewport-edge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (code, stdout) = check(&dir, None);
    println!("{stdout}");
    assert_eq!(code, 0, "the gate fails {CASE}:\n{stdout}");
    assert!(stdout.contains(CASE), "the case ran:\n{stdout}");

    let planted = dir.join("planted");
    std::fs::create_dir_all(&planted).unwrap();
    let from = "@interpolate(perspective) segment";
    assert_eq!(PASS2.matches(from).count(), 2);
    let linear = PASS2.replace(from, "@interpolate(linear) segment");
    std::fs::write(planted.join("pass2_raster.wgsl"), linear).unwrap();
    let (code, stdout) = check(&dir, Some(&planted));
    println!("{stdout}");
    assert_ne!(
        code, 0,
        "the gate passed linear interpolation across the viewport's edge"
    );
    assert!(has_l2_failure(&stdout), "expected an L2 failure:\n{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
