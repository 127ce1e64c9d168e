//! Split partial pre-integration (`split-partial-pre`): the GPU method against its CPU
//! twin (`Integrator::SplitPartialPre` with the GPU's Ψ table, the GPU's order, the
//! control points), against the exact integral, and at its node limit.

use crate::gpu_support::*;
use ptkit::check::{budget, l2};
use ptkit::gpu::{self, GpuRenderOptions};
use ptkit::reference::integrate::Integrator;
use ptkit::reference::integrate::PsiSource;
use ptkit::reference::psi::{PsiLookup, PsiTable};
use ptkit::reference::raycast::{self, RayOrder, RenderSettings};
use ptkit::{Camera, Image, Method, TetMesh, TransferFunction};

/// Peaks narrower than a tet's scalar range: on the grid (scalar x + y² − z over
/// [-1, 1]³, range [-2, 3], tets ≈ 0.5 wide in s) most segments hold one or more nodes.
fn peaks_tf() -> TransferFunction {
    tf(&[
        (-2.0, [0.1, 0.2, 1.0], 0.0),
        (-0.6, [0.1, 0.2, 1.0], 0.2),
        (-0.45, [1.0, 1.0, 0.2], 6.0),
        (-0.3, [0.2, 1.0, 0.2], 0.1),
        (0.4, [1.0, 0.1, 0.0], 0.3),
        (0.5, [1.0, 0.6, 0.0], 8.0),
        (0.62, [0.5, 0.5, 0.5], 0.0),
        (3.0, [1.0, 1.0, 1.0], 0.5),
    ])
}

fn oracle(
    mesh: &TetMesh,
    cam: &Camera,
    tf: &TransferFunction,
    method: Method,
    psi: PsiSource,
    order: &[u32],
) -> Image {
    let settings = RenderSettings {
        method,
        psi,
        preint: None,
        order: RayOrder::Given(order),
    };
    raycast::render(mesh, cam, tf, &settings, None).expect("oracle")
}

/// (max-abs, mean-abs) over the pixels and channels.
fn errors(a: &Image, b: &Image) -> (f64, f64) {
    let mut worst = 0.0f64;
    let mut sum = 0.0;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        let d = (0..4)
            .map(|c| (p[c] as f64 - q[c] as f64).abs())
            .fold(0.0, f64::max);
        worst = worst.max(d);
        sum += d;
    }
    (worst, sum / a.pixels.len() as f64)
}

/// Split-partial-pre on the GPU, and its L2 outcome against the CPU twin (bilinear
/// `psi`, the GPU's order) under the gate's per-pixel budget, without the coverage rule.
fn gated_render(
    ctx: &ptkit::gpu::GpuContext,
    mesh: &TetMesh,
    cam: &Camera,
    tf: &TransferFunction,
    psi: &PsiTable,
) -> (gpu::GpuRender, l2::L2Outcome) {
    let r = gpu::render_gpu(
        ctx,
        mesh,
        cam,
        tf,
        Method::SplitPartialPre,
        &GpuRenderOptions::default(),
    )
    .expect("render");
    let source = PsiSource::Table(psi, PsiLookup::Bilinear);
    let twin = oracle(mesh, cam, tf, Method::SplitPartialPre, source, &r.order);
    let integrator = Integrator::new(Method::SplitPartialPre, source, None).unwrap();
    let budget = budget::budget_image(
        mesh,
        cam,
        tf,
        &integrator,
        &r.order,
        ptkit::raster_rule::RasterProperties::CONFORMANT,
    );
    let o = l2::compare_images(&r.image, &twin, &budget);
    (r, o)
}

/// L2 of the new method: GPU image vs. the CPU twin with the same Ψ table (512²,
/// bilinear), the GPU's order and the same control points, under the L2 gate's
/// per-pixel budget (`check::budget`: each segment's inputs perturbed by their f32 and
/// snapping errors through this integrator on the control points, blending, coverage
/// near projected edges). Both projections.
#[test]
fn split_partial_pre_matches_its_cpu_twin() {
    let Some(ctx) = gpu() else { return };
    let mesh = jittered_grid(6);
    let tf = peaks_tf();
    let psi = PsiTable::build(gpu::tables::PSI_SIDE);
    for perspective in [false, true] {
        let cam = Camera::fit(mesh.bounds(), 33.0, 21.0, 1.0, 96, 96, perspective);
        let (r, o) = gated_render(&ctx, &mesh, &cam, &tf, &psi);
        eprintln!(
            "split-partial-pre perspective={perspective}: max err {:.3e} (tol there {:.3e}), \
             worst err/budget {:.3}, {} of {} covered pixels over budget (adapter {})",
            o.worst_error,
            o.tolerance_there,
            o.worst_ratio,
            o.failing_pixels,
            o.covered_pixels,
            r.adapter
        );
        assert!(o.pass(), "perspective={perspective}: {o:?}");
        assert!(r.image.pixels.iter().any(|p| p[3] > 0.3), "image is empty");
    }
}

/// Against the exact integral of the control points (same order, so only the method
/// differs): partial-pre integrates each segment as one linear piece and misses the
/// peaks inside it. Split-partial-pre's error splits in two: GPU vs. its twin (L2, the
/// test above) and the twin vs. exact, the Ψ table's bilinear error, asserted here:
/// ≤ 5.5e-6 per piece for D ≤ 10 (docs/integration.md; here τ ≤ 8 and pieces shorter
/// than a tet's 0.6, so D < 5) with k ≤ 1, times the pieces on a ray: at most ~20 tets
/// deep on this 6³ grid and 3 pieces each (two peaks' nodes inside a tet's range), so
/// ≤ 60 × 5.5e-6 = 3.3e-4. The GPU images are compared as they come, coverage
/// differences on projected edges included (the L2 gate's business), by max and mean.
#[test]
fn split_partial_pre_beats_partial_pre_against_exact() {
    let Some(ctx) = gpu() else { return };
    let mesh = jittered_grid(6);
    let tf = peaks_tf();
    let cam = oblique_camera(96);
    let opts = GpuRenderOptions::default();
    let split = gpu::render_gpu(&ctx, &mesh, &cam, &tf, Method::SplitPartialPre, &opts).unwrap();
    let plain = gpu::render_gpu(&ctx, &mesh, &cam, &tf, Method::PartialPre, &opts).unwrap();
    assert_eq!(split.order, plain.order);
    let exact = oracle(
        &mesh,
        &cam,
        &tf,
        Method::Exact,
        PsiSource::Exact,
        &split.order,
    );
    let psi = PsiTable::build(gpu::tables::PSI_SIDE);
    let twin = oracle(
        &mesh,
        &cam,
        &tf,
        Method::SplitPartialPre,
        PsiSource::Table(&psi, PsiLookup::Bilinear),
        &split.order,
    );
    let (t_max, t_mean) = errors(&twin, &exact);
    let (s_max, s_mean) = errors(&split.image, &exact);
    let (p_max, p_mean) = errors(&plain.image, &exact);
    eprintln!(
        "vs exact: CPU twin (Ψ 512² bilinear) max {t_max:.3e} mean {t_mean:.3e}; GPU \
         split-partial-pre max {s_max:.3e} mean {s_mean:.3e}; GPU partial-pre max \
         {p_max:.3e} mean {p_mean:.3e} (adapter {})",
        split.adapter
    );
    assert!(t_max < 3.3e-4, "twin vs exact max-abs {t_max}");
    assert!(
        p_max > 100.0 * s_max,
        "partial-pre {p_max} vs split {s_max}"
    );
    assert!(
        p_mean > 100.0 * s_mean,
        "partial-pre {p_mean} vs split {s_mean}"
    );
}

/// A TF with many nodes (the 256 texels of the peaks TF as control points, so that
/// many nodes fall inside each tet's range): the per-tet node range and the loop
/// bound hold, and the image matches the twin under the same budget.
#[test]
fn many_nodes_stay_inside_the_tet_range() {
    let Some(ctx) = gpu() else { return };
    let mesh = jittered_grid(4);
    let tf = peaks_tf().table_tf(256).unwrap();
    let cam = oblique_camera(64);
    let psi = PsiTable::build(gpu::tables::PSI_SIDE);
    let (_, o) = gated_render(&ctx, &mesh, &cam, &tf, &psi);
    eprintln!(
        "256 nodes: max err {:.3e}, worst err/budget {:.3}",
        o.worst_error, o.worst_ratio
    );
    assert!(o.pass(), "{o:?}");
}

/// Past `MAX_TF_NODES`, or with two nodes that round to one f32 scalar, the method is a
/// clear error; the other methods still render such a TF from its table.
#[test]
fn node_limit_and_f32_collisions_are_clear_errors() {
    let Some(ctx) = gpu() else { return };
    let mesh = jittered_grid(2);
    let cam = oblique_camera(16);
    let n = gpu::tables::MAX_TF_NODES + 1;
    let pts: Vec<(f64, [f64; 3], f64)> = (0..n)
        .map(|i| (i as f64 / n as f64 * 5.0 - 2.0, [1.0; 3], 1.0))
        .collect();
    let many = tf(&pts);
    let opts = GpuRenderOptions::default();
    let e = gpu::render_gpu(&ctx, &mesh, &cam, &many, Method::SplitPartialPre, &opts)
        .err()
        .expect("too many nodes")
        .to_string();
    assert!(e.contains("65536") && e.contains("65537"), "{e}");
    gpu::render_gpu(&ctx, &mesh, &cam, &many, Method::PartialPre, &opts).expect("partial-pre");
    let close = tf(&[
        (-2.0, [1.0; 3], 1.0),
        (0.5, [1.0; 3], 2.0),
        (0.5 + 1e-12, [1.0; 3], 3.0),
        (3.0, [1.0; 3], 1.0),
    ]);
    let e = gpu::render_gpu(&ctx, &mesh, &cam, &close, Method::SplitPartialPre, &opts)
        .err()
        .expect("nodes one f32 apart")
        .to_string();
    assert!(e.contains("points 1 and 2"), "{e}");
}
