//! Exact empty-space culling changes no pixel: the same render with and without the
//! cull, on a TF with zero-τ ranges, for every GPU method and both projections.

use crate::gpu_support::same_image;
use ptkit::gpu::{self, GpuContext, GpuRenderOptions};
use ptkit::{Camera, Method, TfPoint, TransferFunction};

/// τ = 0 below 0.3 and on [0.55, 0.75]; the Marschner–Lobb field spans [0, 1].
fn gapped_tf() -> TransferFunction {
    let p = |s, k, tau| TfPoint { s, k, tau };
    TransferFunction::new(vec![
        p(0.0, [0.2, 0.3, 1.0], 0.0),
        p(0.3, [0.2, 0.3, 1.0], 0.0),
        p(0.4, [1.0, 0.8, 0.1], 6.0),
        p(0.5, [1.0, 0.2, 0.1], 2.0),
        p(0.55, [1.0, 0.2, 0.1], 0.0),
        p(0.75, [0.1, 1.0, 0.1], 0.0),
        p(0.9, [0.1, 1.0, 0.1], 4.0),
        p(1.0, [1.0, 1.0, 1.0], 1.0),
    ])
    .expect("tf")
}

#[test]
fn culling_changes_no_pixel() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return;
    }
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", ctx.adapter);
    let mesh = ptkit::io::read_mesh("builtin:marschner-lobb:10", &Default::default())
        .expect("builtin mesh")
        .mesh;
    let tf = gapped_tf();
    let b = mesh.bounds();
    for perspective in [false, true] {
        let cam = Camera::fit(b, 30.0, 20.0, 1.0, 96, 96, perspective);
        for method in Method::GPU {
            let render = |cull_empty| {
                let opts = GpuRenderOptions {
                    cull_empty,
                    ..Default::default()
                };
                gpu::render_gpu(&ctx, &mesh, &cam, &tf, method, &opts).expect("render")
            };
            let all = render(false);
            let culled = render(true);
            let t = culled.timings;
            eprintln!(
                "{} perspective={perspective}: drew {} of {} tets",
                method.name(),
                t.drawn,
                t.tets
            );
            assert_eq!(all.timings.drawn, mesh.tets.len());
            // The TF's gaps cover a large part of the field: the cull must bite (less
            // for pre-integration, whose 3-D table blends wider scalar cells).
            assert!(t.drawn * 10 < t.tets * 9, "drew {} of {}", t.drawn, t.tets);
            assert!(t.drawn > 0);
            let what = format!("{} perspective={perspective}", method.name());
            let lit = same_image(&all.image, &culled.image, &what);
            assert!(lit > 100, "only {lit} lit pixels");
        }
    }
}

/// The combustion chamber under three narrow τ peaks (transparent between, like
/// `builtin:peaks`): most tets are culled, the image must not change.
#[test]
fn culling_changes_no_pixel_on_comb() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return;
    }
    if ptkit::io::datasets_dir().is_none() {
        assert!(
            std::env::var("PTKIT_REQUIRE_DATASETS").as_deref() != Ok("1"),
            "PTKIT_REQUIRE_DATASETS=1 but no data-set folder"
        );
        eprintln!("SKIPPED: no data-set folder (PTKIT_DATASETS), comb cull test not run");
        return;
    }
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    let mesh = ptkit::io::read_mesh("nasa:comb", &Default::default())
        .expect("nasa:comb")
        .mesh;
    // builtin:peaks (the report's, half-width 0.02), τ 8 per world unit at the peaks:
    // three opaque bumps with τ = 0 between them, the cull's best case.
    let tf = ptkit::report::measure::peaks(0.02, mesh.scalar_range(), 1.0).expect("tf");
    let cam = Camera::fit(mesh.bounds(), 33.0, 21.0, 1.0, 128, 128, false);
    let render = |cull_empty| {
        let opts = GpuRenderOptions {
            cull_empty,
            ..Default::default()
        };
        gpu::render_gpu(&ctx, &mesh, &cam, &tf, Method::PartialPre, &opts).expect("render")
    };
    let (all, culled) = (render(false), render(true));
    eprintln!(
        "comb: drew {} of {} tets",
        culled.timings.drawn, culled.timings.tets
    );
    assert!(culled.timings.drawn * 2 < culled.timings.tets);
    let lit = same_image(&all.image, &culled.image, "comb");
    assert!(lit > 100, "only {lit} lit pixels");
}
