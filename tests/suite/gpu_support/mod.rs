//! Shared by the tests/gpu_*.rs targets: the adapter gate and small meshes.
#![allow(dead_code)]

use ptkit::gpu::GpuContext;
use ptkit::{Camera, Image, Projection, TetMesh, TfPoint, TransferFunction};
use std::path::Path;
use std::process::Command;

mod grid;
pub use grid::jittered_grid;

/// The adapter, or `None` (printed loudly) when `PTKIT_SKIP_GPU=1`. No adapter
/// otherwise is a failure.
pub fn gpu() -> Option<GpuContext> {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return None;
    }
    match GpuContext::new() {
        Ok(ctx) => {
            eprintln!("adapter: {} target {:?}", ctx.adapter, ctx.target_format);
            Some(ctx)
        }
        Err(e) => panic!("{e} (set PTKIT_SKIP_GPU=1 to skip GPU tests)"),
    }
}

/// Orthographic camera on the z axis looking down −z, `n`×`n` pixels,
/// `n / (2·half_height)` pixels per world unit, image centre at world (0, 0).
pub fn top_camera(n: u32, half_height: f64) -> Camera {
    Camera::look_at(
        [0.0, 0.0, 10.0],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        n,
        n,
        Projection::Orthographic { half_height },
    )
}

pub fn tf(points: &[(f64, [f64; 3], f64)]) -> TransferFunction {
    TransferFunction::new(
        points
            .iter()
            .map(|&(s, k, tau)| TfPoint { s, k, tau })
            .collect(),
    )
    .expect("valid TF")
}

/// A pyramid-like tet: base triangle in z = z0, apex at (ax, ay, z0 + h). Vertex 3 is
/// the apex.
pub fn single_tet(z0: f32, apex: [f32; 2], h: f32, s_base: f32, s_apex: f32) -> TetMesh {
    TetMesh::new(
        vec![
            [-1.0, -1.0, z0],
            [1.0, -1.0, z0],
            [0.0, 1.0, z0],
            [apex[0], apex[1], z0 + h],
        ],
        vec![s_base, s_base, s_base, s_apex],
        vec![[0, 1, 2, 3]],
    )
    .expect("valid tet")
    .0
}

/// A camera looking at the grid from an oblique direction (no face-on views).
pub fn oblique_camera(n: u32) -> Camera {
    Camera::fit(([-1.0; 3], [1.0; 3]), 33.0, 21.0, 1.0, n, n, false)
}

/// The CPU twin of the shader's `psi_lookup`: bilinear in γ = D/(D+1).
pub fn psi_bilinear(table: &[f32], n: usize, d_f: f64, d_b: f64) -> f64 {
    let coord = |d: f64| (d / (d + 1.0)).clamp(0.0, 1.0) * (n - 1) as f64;
    let (uf, ub) = (coord(d_f), coord(d_b));
    let (i, j) = (
        (uf.floor() as usize).min(n - 2),
        (ub.floor() as usize).min(n - 2),
    );
    let (wf, wb) = (uf - i as f64, ub - j as f64);
    let t = |i: usize, j: usize| table[j * n + i] as f64;
    (t(i, j) * (1.0 - wf) + t(i + 1, j) * wf) * (1.0 - wb)
        + (t(i, j + 1) * (1.0 - wf) + t(i + 1, j + 1) * wf) * wb
}

/// Asserts `a` and `b` bit-identical pixel by pixel (naming `what` and the pixel);
/// returns the count of lit pixels (α > 0), so a test can check it saw something.
pub fn same_image(a: &Image, b: &Image, what: &str) -> usize {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let mut lit = 0;
    for y in 0..a.height {
        for x in 0..a.width {
            let (p, q) = (a.get(x, y), b.get(x, y));
            assert_eq!(
                p.map(f32::to_bits),
                q.map(f32::to_bits),
                "{what}: pixel ({x}, {y}): {p:?} vs {q:?}"
            );
            lit += usize::from(p[3] > 0.0);
        }
    }
    lit
}

/// `ptkit check ARGS [--shaders DIR] --out OUT`, as a user runs it: (exit code, stdout,
/// which holds the table).
pub fn ptkit_check(args: &[&str], shaders: Option<&Path>, out: &Path) -> (i32, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_ptkit"));
    cmd.arg("check").args(args);
    if let Some(s) = shaders {
        cmd.arg("--shaders").arg(s);
    }
    let run = cmd.arg("--out").arg(out).output().expect("run ptkit");
    (
        run.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&run.stdout).into_owned(),
    )
}

/// Whether `ptkit check`'s table has a failing L2 line.
pub fn has_l2_failure(table: &str) -> bool {
    table
        .lines()
        .any(|l| l.contains(" L2 ") && l.contains("FAIL"))
}

/// The gate holds a fix: `check(dir, None)` (the built-in shaders) passes and its table
/// names `case`, and `check(dir, Some(planted))` fails at L2, where `planted` holds shader
/// `file` with the bug put back (`buggy`). `slug` names the temp folder; `bug` says what
/// the planted shader does wrong.
pub fn gate_holds_fix(
    slug: &str,
    check: impl Fn(&Path, Option<&Path>) -> (i32, String),
    case: &str,
    file: &str,
    buggy: &str,
    bug: &str,
) {
    let dir = std::env::temp_dir().join(format!("ptkit-{slug}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (code, stdout) = check(&dir, None);
    println!("{stdout}");
    assert_eq!(code, 0, "the gate fails {case}:\n{stdout}");
    assert!(stdout.contains(case), "the case ran:\n{stdout}");

    let planted = dir.join("planted");
    std::fs::create_dir_all(&planted).unwrap();
    std::fs::write(planted.join(file), buggy).unwrap();
    let (code, stdout) = check(&dir, Some(&planted));
    println!("{stdout}");
    assert_ne!(code, 0, "the gate passed {bug}");
    assert!(has_l2_failure(&stdout), "expected an L2 failure:\n{stdout}");
    let _ = std::fs::remove_dir_all(&dir);
}
