//! The Rgba16Float fallback target (adapters without FLOAT32_BLENDABLE), forced here on
//! whatever adapter runs the tests.

use ptkit::gpu::{self, GpuContext, TargetFormat};
use ptkit::{Camera, Method, Projection, TetMesh, TfPoint, TransferFunction};

#[test]
fn half_float_target_is_within_its_rounding() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return;
    }
    let ctx = GpuContext::new_half_float().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ctx.target_format, TargetFormat::Rgba16Float);
    eprintln!("adapter: {}", ctx.adapter);
    // Base in z = 0, apex over the centre of pixel (32, 32) at height 1.
    let (mesh, _) = TetMesh::new(
        vec![
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0 / 32.0, -1.0 / 32.0, 1.0],
        ],
        vec![0.0; 4],
        vec![[0, 1, 2, 3]],
    )
    .unwrap();
    let cam = Camera::look_at(
        [0.0, 0.0, 10.0],
        [0.0; 3],
        [0.0, 1.0, 0.0],
        64,
        64,
        Projection::Orthographic { half_height: 2.0 },
    );
    let k = [1.0, 0.5, 0.25];
    let tf = TransferFunction::new(vec![
        TfPoint {
            s: 0.0,
            k,
            tau: 2.0,
        },
        TfPoint {
            s: 1.0,
            k,
            tau: 2.0,
        },
    ])
    .unwrap();
    let r = gpu::render_gpu(
        &ctx,
        &mesh,
        &cam,
        &tf,
        Method::AverageColour,
        &Default::default(),
    )
    .unwrap();
    let alpha = 1.0 - (-2.0f64).exp();
    let px = r.image.get(32, 32);
    let want = [alpha, 0.5 * alpha, 0.25 * alpha, alpha];
    for c in 0..4 {
        // One rounding to half: relative 2^-11.
        let tol = want[c] * 2f64.powi(-11) + 1e-7;
        assert!(
            (px[c] as f64 - want[c]).abs() <= tol,
            "ch {c}: {} vs {}",
            px[c],
            want[c]
        );
    }
    assert_eq!(r.image.get(0, 0), [0.0; 4]);
}
