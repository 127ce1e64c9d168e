//! The GPU pipeline on a real adapter (lavapipe in CI) against closed forms.

use crate::gpu_support::*;
use ptkit::gpu::{self, tables, GpuMesh, GpuRenderOptions, Pass1};
use ptkit::reference::clip::clip_ray_tet;
use ptkit::Method;

/// k = (1, 0.5, 0.25), τ = 2 everywhere.
fn constant_tf() -> ptkit::TransferFunction {
    tf(&[(0.0, [1.0, 0.5, 0.25], 2.0), (1.0, [1.0, 0.5, 0.25], 2.0)])
}

#[test]
fn single_tet_constant_tf_matches_closed_form() {
    let Some(ctx) = gpu() else { return };
    // Apex over the centre of pixel (32, 32): world (1/32, −1/32) at 16 px per unit.
    let mesh = single_tet(0.0, [1.0 / 32.0, -1.0 / 32.0], 1.0, 0.2, 0.7);
    let cam = top_camera(64, 2.0);
    let tf = constant_tf();
    // At the apex pixel the ray is inside for l = 1: α = 1 − e^{−2}, C = k·α.
    let alpha = 1.0 - (-2.0f64).exp();
    for method in Method::GPU {
        let r = gpu::render_gpu(&ctx, &mesh, &cam, &tf, method, &GpuRenderOptions::default())
            .expect("render");
        let px = r.image.get(32, 32);
        let want = [alpha, 0.5 * alpha, 0.25 * alpha, alpha];
        // f32 arithmetic: a few ulps; pre-integration also carries the table's
        // trilinear error in l (nodes 2.24/31 apart on a curve with |f''| ≤ 4e^{-2l}):
        // (Δl)²/8 · 4e^{-2} ≈ 3.5e-4.
        let tol = if method == Method::PreIntegrated {
            5e-4
        } else {
            2e-6
        };
        let got = px.map(f64::from);
        assert!(
            approx::abs_diff_eq!(&got[..], &want[..], epsilon = tol),
            "{method}: got {got:?} want {want:?} (adapter {})",
            r.adapter
        );
    }
    // Every pixel against the exact ray/tet clip: α = 1 − e^{−τ l(p)}. Coverage on the
    // silhouette can differ only where l → 0, so the bound holds everywhere.
    let r = gpu::render_gpu(
        &ctx,
        &mesh,
        &cam,
        &tf,
        Method::AverageScalar,
        &GpuRenderOptions::default(),
    )
    .expect("render");
    let p: [[f64; 3]; 4] = std::array::from_fn(|i| mesh.positions[i].map(|c| c as f64));
    let s = [0.2, 0.2, 0.2, 0.7];
    let mut covered = 0;
    let mut worst = 0.0f64;
    for y in 0..64 {
        for x in 0..64 {
            let ray = cam.pixel_ray(x as f64 + 0.5, y as f64 + 0.5);
            let l = clip_ray_tet(&ray, &p, &s).map_or(0.0, |seg| seg.length());
            let want = 1.0 - (-2.0 * l).exp();
            let got = r.image.get(x, y)[3] as f64;
            covered += (got > 0.0) as u32;
            worst = worst.max((got - want).abs());
        }
    }
    assert!(covered > 300, "only {covered} pixels covered");
    assert!(worst < 1e-5, "worst alpha error {worst}");
}

#[test]
fn blending_is_back_to_front_in_the_given_order() {
    let Some(ctx) = gpu() else { return };
    // Two identical-footprint tets, one above the other: scalar 0 (red) at z = 2
    // (nearer the eye at z = 10), scalar 1 (blue) at z = 0.
    let near = single_tet(2.0, [1.0 / 32.0, -1.0 / 32.0], 1.0, 0.0, 0.0);
    let far = single_tet(0.0, [1.0 / 32.0, -1.0 / 32.0], 1.0, 1.0, 1.0);
    let mut positions = near.positions.clone();
    positions.extend(&far.positions);
    let mut scalars = near.scalars.clone();
    scalars.extend(&far.scalars);
    let (mesh, _) =
        ptkit::TetMesh::new(positions, scalars, vec![[0, 1, 2, 3], [4, 5, 6, 7]]).unwrap();
    let tf = tf(&[(0.0, [1.0, 0.0, 0.0], 1.0), (1.0, [0.0, 0.0, 1.0], 1.0)]);
    let cam = top_camera(64, 2.0);
    let a = 1.0 - (-1.0f64).exp();
    let r = gpu::render_gpu(
        &ctx,
        &mesh,
        &cam,
        &tf,
        Method::AverageScalar,
        &GpuRenderOptions::default(),
    )
    .expect("render");
    assert_eq!(r.order, vec![1, 0], "far tet first");
    // I = C_near + (1 − α_near)·C_far.
    let px = r.image.get(32, 32);
    let want = [a, 0.0, (1.0 - a) * a, a + (1.0 - a) * a];
    approx::assert_abs_diff_eq!(&px.map(f64::from)[..], &want[..], epsilon = 2e-6);
    // The wrong order puts blue in front: the image follows the order it is given.
    let opts = GpuRenderOptions {
        order: Some(vec![0, 1]),
        ..Default::default()
    };
    let r = gpu::render_gpu(&ctx, &mesh, &cam, &tf, Method::AverageScalar, &opts).expect("render");
    let px = r.image.get(32, 32);
    assert!(
        (px[2] as f64 - a).abs() < 2e-6 && (px[0] as f64 - (1.0 - a) * a).abs() < 2e-6,
        "{px:?}"
    );
}

#[test]
fn psi_table_lookup_on_gpu_matches_cpu() {
    let Some(ctx) = gpu() else { return };
    let n = tables::PSI_SIDE;
    let table = tables::psi_table(n);
    // Apex (front, s = 1) over pixel (32, 32), base (back, s = 0), l = 1.
    let mesh = single_tet(0.0, [1.0 / 32.0, -1.0 / 32.0], 1.0, 0.0, 1.0);
    let cam = top_camera(64, 2.0);
    let tf = tf(&[(0.0, [0.0, 0.0, 1.0], 1.0), (1.0, [1.0, 0.0, 0.0], 4.0)]);
    let r = gpu::render_gpu(
        &ctx,
        &mesh,
        &cam,
        &tf,
        Method::PartialPre,
        &GpuRenderOptions::default(),
    )
    .expect("render");
    let (d_f, d_b) = (4.0, 1.0);
    let zeta = (-(d_f + d_b) / 2.0f64).exp();
    let psi = psi_bilinear(&table, n, d_f, d_b);
    // Table interpolation against the exact Ψ(4, 1): the table's own resolution.
    assert!(
        (psi - ptkit_reference::psi::psi(d_f, d_b)).abs() < 1e-5,
        "{psi} vs {}",
        ptkit_reference::psi::psi(d_f, d_b)
    );
    let want = [1.0 - psi, 0.0, psi - zeta, 1.0 - zeta];
    let px = r.image.get(32, 32);
    approx::assert_abs_diff_eq!(&px.map(f64::from)[..], &want[..], epsilon = 3e-6);
}

#[test]
fn two_renders_are_identical() {
    let Some(ctx) = gpu() else { return };
    let mesh = jittered_grid(8);
    let cam = oblique_camera(96);
    let tf = tf(&[
        (-1.5, [0.1, 0.2, 1.0], 0.5),
        (0.5, [1.0, 1.0, 0.2], 3.0),
        (2.5, [1.0, 0.1, 0.0], 1.0),
    ]);
    for method in Method::GPU {
        let a = gpu::render_gpu(&ctx, &mesh, &cam, &tf, method, &Default::default()).unwrap();
        let b = gpu::render_gpu(&ctx, &mesh, &cam, &tf, method, &Default::default()).unwrap();
        assert_eq!(a.order, b.order);
        assert!(
            a.image.pixels.iter().any(|p| p[3] > 0.1),
            "{method}: image is empty"
        );
        assert!(a.image == b.image, "{method}: renders differ");
    }
}

#[test]
fn chunks_and_pages_do_not_change_the_image() {
    let Some(ctx) = gpu() else { return };
    let mesh = jittered_grid(8);
    let cam = oblique_camera(96);
    let tf = tf(&[(-1.5, [0.1, 0.2, 1.0], 0.5), (2.5, [1.0, 0.1, 0.0], 2.0)]);
    let order = ptkit::order::centroid_order(&mesh, &cam);
    let pipes = ctx.pipelines();
    let gmesh = GpuMesh::upload(&ctx, &mesh).unwrap();
    let (table, _) = gpu::tf_tables(&ctx, &gmesh, &tf, Method::PartialPre, 256).unwrap();
    let whole = pipes.pass1.run(&ctx, &gmesh, &cam, &order).unwrap();
    assert_eq!(whole.chunks.len(), 1);
    let (reference, _, _) = pipes
        .renderer
        .render(&ctx, &gmesh, &whole, &table, Method::PartialPre, None)
        .unwrap();

    // 3072 tets in chunks of 500 (7 chunks), the tet buffer bound in pages of 352.
    let mut paged = GpuMesh::upload(&ctx, &mesh).unwrap();
    paged.page_tets = 352;
    let small = Pass1::with_chunk(&ctx, 500);
    let chunked = small.run(&ctx, &paged, &cam, &order).unwrap();
    assert_eq!(chunked.chunks.len(), 7);
    let records_whole = gpu::read_records(&ctx, &whole).unwrap();
    let records_chunked = gpu::read_records(&ctx, &chunked).unwrap();
    assert!(records_whole == records_chunked, "records differ");
    let (image, _, _) = pipes
        .renderer
        .render(&ctx, &paged, &chunked, &table, Method::PartialPre, None)
        .unwrap();
    assert!(image == reference, "chunked image differs");
}

#[test]
fn tf_change_reuses_pass1() {
    let Some(ctx) = gpu() else { return };
    let mesh = jittered_grid(6);
    let cam = oblique_camera(64);
    let tf_a = tf(&[(-1.5, [0.1, 0.2, 1.0], 0.5), (2.5, [1.0, 0.1, 0.0], 2.0)]);
    let tf_b = tf(&[
        (-1.5, [1.0, 1.0, 1.0], 2.0),
        (0.0, [0.0, 1.0, 0.0], 0.1),
        (2.5, [1.0, 0.0, 1.0], 1.0),
    ]);
    let pipes = ctx.pipelines();
    let gmesh = GpuMesh::upload(&ctx, &mesh).unwrap();
    let order = ptkit::order::centroid_order(&mesh, &cam);
    let records = pipes.pass1.run(&ctx, &gmesh, &cam, &order).unwrap();
    for method in Method::GPU {
        let (ta, pa) = gpu::tf_tables(&ctx, &gmesh, &tf_a, method, 256).unwrap();
        let _ = pipes
            .renderer
            .render(&ctx, &gmesh, &records, &ta, method, pa.as_ref())
            .unwrap();
        let (tb, pb) = gpu::tf_tables(&ctx, &gmesh, &tf_b, method, 256).unwrap();
        let (reused, _, _) = pipes
            .renderer
            .render(&ctx, &gmesh, &records, &tb, method, pb.as_ref())
            .unwrap();
        let fresh = gpu::render_gpu(&ctx, &mesh, &cam, &tf_b, method, &Default::default()).unwrap();
        assert!(
            reused == fresh.image,
            "{method}: TF change through kept records differs"
        );
    }
}

#[test]
fn dump_records_are_in_tet_order() {
    let Some(ctx) = gpu() else { return };
    let mesh = single_tet(0.0, [1.0 / 32.0, -1.0 / 32.0], 1.0, 0.2, 0.7);
    let cam = top_camera(64, 2.0);
    let recs = gpu::dump_records(&ctx, &mesh, &cam).unwrap();
    assert_eq!(recs.len(), 1);
    let r = recs[0];
    // Apex inside the base triangle: class 1, three triangles, thick vertex = apex.
    assert_eq!(r.class_id, 1);
    assert_eq!(r.thick_vertex, [32.5, 32.5]);
    approx::assert_abs_diff_eq!(r.thickness, 1.0, epsilon = 1e-6);
    assert!((r.s_front - 0.7).abs() < 1e-6 && (r.s_back - 0.2).abs() < 1e-6);
    let grid = jittered_grid(4);
    let recs = gpu::dump_records(&ctx, &grid, &oblique_camera(64)).unwrap();
    assert_eq!(recs.len(), grid.tets.len());
    assert!(
        recs.iter().all(|r| r.class_id == 1 || r.class_id == 2),
        "oblique view: generic classes only"
    );
}

/// 10M tets: the tet buffer (160 MB) exceeds lavapipe's 128 MiB binding, so pass 1
/// gathers from two pages, in 10 chunks. Minutes on lavapipe: run by hand with
/// `cargo test --release --test gpu_pipeline -- --ignored ten_million`.
#[test]
#[ignore]
fn ten_million_tets_render() {
    let Some(ctx) = gpu() else { return };
    let mesh = jittered_grid(119);
    assert!(mesh.tets.len() >= 10_000_000);
    let cam = oblique_camera(512);
    let tf = tf(&[(-1.5, [0.1, 0.2, 1.0], 0.05), (2.5, [1.0, 0.1, 0.0], 0.2)]);
    let r = gpu::render_gpu(
        &ctx,
        &mesh,
        &cam,
        &tf,
        Method::AverageScalar,
        &Default::default(),
    )
    .unwrap();
    eprintln!("10M tets on {}: {:?}", r.adapter, r.timings);
    assert!(r.timings.chunks >= 10);
    assert!(
        r.timings.resident_bytes_per_tet < 20.0,
        "{}",
        r.timings.resident_bytes_per_tet
    );
    let centre = r.image.get(256, 256);
    assert!(
        centre[3] > 0.1 && centre.iter().all(|c| c.is_finite()),
        "{centre:?}"
    );
}

#[test]
fn external_psi_and_preint_tables_are_sampled_as_given() {
    let Some(ctx) = gpu() else { return };
    // Apex (front, s = 1) over pixel (32, 32), base (back, s = 0), l = 1.
    let mesh = single_tet(0.0, [1.0 / 32.0, -1.0 / 32.0], 1.0, 0.0, 1.0);
    let cam = top_camera(64, 2.0);
    let tf = tf(&[(0.0, [0.0, 0.0, 1.0], 1.0), (1.0, [1.0, 0.0, 0.0], 4.0)]);
    let gmesh = GpuMesh::upload(&ctx, &mesh).unwrap();
    let order = ptkit::order::centroid_order(&mesh, &cam);
    let records = ctx
        .pipelines()
        .pass1
        .run(&ctx, &gmesh, &cam, &order)
        .unwrap();
    let (table, _) = gpu::tf_tables(&ctx, &gmesh, &tf, Method::PartialPre, 256).unwrap();

    // A Ψ table that is 0.25 everywhere: C = k_f·0.75 + k_b·(0.25 − ζ), ζ = e^{−5/2}.
    let renderer = gpu::Renderer::with_psi_table(&ctx, &[0.25; 16], 4).unwrap();
    let (image, _, _) = renderer
        .render(&ctx, &gmesh, &records, &table, Method::PartialPre, None)
        .unwrap();
    let zeta = (-2.5f64).exp();
    let want = [0.75, 0.0, 0.25 - zeta, 1.0 - zeta];
    let px = image.get(32, 32);
    approx::assert_abs_diff_eq!(&px.map(f64::from)[..], &want[..], epsilon = 2e-6);
    assert!(gpu::Renderer::with_psi_table(&ctx, &[0.25; 15], 4).is_err());

    // A pre-integration table holding one value: every covered pixel shows it.
    let v = [0.125f32, 0.25, 0.375, 0.5];
    let pre = gpu::PreintTable::from_data(&ctx, &vec![v; 3 * 3 * 2], 3, 2, 2.0).unwrap();
    let (image, _, _) = ctx
        .pipelines()
        .renderer
        .render(
            &ctx,
            &gmesh,
            &records,
            &table,
            Method::PreIntegrated,
            Some(&pre),
        )
        .unwrap();
    assert_eq!(image.get(32, 32), v);
    assert!(gpu::PreintTable::from_data(&ctx, &[v; 3], 3, 2, 2.0).is_err());
}
