//! The eye inside the mesh: tets across the eye plane are drawn (`CLASS_STRADDLE`) and
//! the gate passes on such a view; with pass 1's old behaviour planted back (every tet
//! with a vertex at or behind the eye plane discarded) it fails at L2.
//!
//! Needs a GPU adapter (lavapipe in CI); `PTKIT_SKIP_GPU=1` skips loudly.

use crate::gpu_support::{has_l2_failure, ptkit_check};
use std::path::Path;

const PASS1: &str = include_str!("../../shaders/pass1_classify.wgsl");
const MESH: &str = "builtin:jittered:6";

/// Runs `ptkit check MESH --camera` on the eye-inside view; (exit code, stdout).
fn check(dir: &Path, shaders: Option<&Path>) -> (i32, String) {
    let mesh = ptkit::io::read_mesh(MESH, &Default::default())
        .expect("builtin mesh")
        .mesh;
    let cam = ptkit::check::corpus::eye_inside_sized(96, 64).camera(mesh.bounds());
    let cam_file = dir.join("inside.json");
    std::fs::write(&cam_file, serde_json::to_string(&cam).unwrap()).unwrap();
    let cam_arg = cam_file.to_str().expect("a UTF-8 temp path");
    ptkit_check(&[MESH, "--camera", cam_arg], shaders, &dir.join("out"))
}

#[test]
fn eye_inside_the_mesh_passes_and_the_old_discard_is_caught() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, eye-inside check not run");
        return;
    }
    let dir = std::env::temp_dir().join(format!("ptkit-eye-inside-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (code, stdout) = check(&dir, None);
    println!("{stdout}");
    assert_eq!(
        code, 0,
        "the gate fails with the eye inside the mesh:\n{stdout}"
    );
    assert!(stdout.contains("eye") || stdout.contains(MESH));

    let planted = dir.join("planted");
    std::fs::create_dir_all(&planted).unwrap();
    let from = "if behind_eye && before_eye {";
    assert_eq!(PASS1.matches(from).count(), 1);
    std::fs::write(
        planted.join("pass1_classify.wgsl"),
        PASS1.replace(from, "if false {"),
    )
    .unwrap();
    let (code, stdout) = check(&dir, Some(&planted));
    println!("{stdout}");
    assert_ne!(code, 0, "the gate passed tets across the eye plane dropped");
    assert!(has_l2_failure(&stdout), "expected an L2 failure:\n{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
