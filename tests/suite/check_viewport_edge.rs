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

use crate::gpu_support::{gate_holds_fix, ptkit_check};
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
    let from = "@interpolate(perspective) segment";
    assert_eq!(PASS2.matches(from).count(), 2);
    gate_holds_fix(
        "viewport-edge",
        check,
        CASE,
        "pass2_raster.wgsl",
        &PASS2.replace(from, "@interpolate(linear) segment"),
        "linear interpolation across the viewport's edge",
    );
}
