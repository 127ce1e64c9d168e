//! Exact orders through the GPU pipeline: `ptkit check --order mpvonc` on a mesh where
//! MPVO is exact, and the GPU image drawn in that order against the oracle's per-ray
//! exact order (so L2 and L3 together), with the centroid order as the contrast.

use ptkit::order::delaunay::graded_delaunay;
use ptkit::order::{visibility_order, Order, OrderOptions};
use ptkit::reference::integrate::PsiSource;
use ptkit::reference::psi::{PsiLookup, PsiTable};
use ptkit::reference::raycast::{self, RayOrder, RenderSettings};
use ptkit::{Camera, Method};

#[test]
fn gpu_in_an_exact_order_matches_the_per_ray_oracle() {
    let Some(ctx) = crate::gpu_support::gpu() else {
        return;
    };
    let mesh = graded_delaunay(150, 250, 3).unwrap();
    let cam = Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 96, 96, false);
    let tf = ptkit::tf_io::default_tf(mesh.scalar_range(), mesh.bounds()).unwrap();
    let method = Method::PartialPre;
    let opts = ptkit::gpu::GpuRenderOptions::default();
    let psi = PsiTable::build(opts.psi_size);
    let seen_tf = tf.table_tf(opts.tf_texels).unwrap();
    let settings = RenderSettings {
        method,
        psi: PsiSource::Table(&psi, PsiLookup::Bilinear),
        preint: None,
        order: RayOrder::Exact,
    };
    let oracle = raycast::render(&mesh, &cam, &seen_tf, &settings, None).unwrap();
    let max_err = |order: Order| {
        let o = visibility_order(order, &mesh, &cam, &OrderOptions::default()).unwrap();
        let gopts = ptkit::gpu::GpuRenderOptions {
            order: Some(o.order),
            ..Default::default()
        };
        let g = ptkit::gpu::render_gpu(&ctx, &mesh, &cam, &tf, method, &gopts).unwrap();
        let copts = ptkit::compare::CompareOptions {
            threshold: 1e-4,
            flip: false,
            ..Default::default()
        };
        let m = ptkit::compare::compare(&g.image, &oracle, &copts)
            .unwrap()
            .metrics;
        (m.overall.max_abs, m.over_threshold_fraction)
    };
    let (exact, centroid) = (max_err(Order::Mpvonc), max_err(Order::Centroid));
    eprintln!(
        "GPU vs per-ray oracle (max-abs, fraction > 1e-4): mpvonc {exact:?}, centroid {centroid:?}"
    );
    // What is left is L2 alone: f32 shading, plus the few pixels on projected edges
    // where rasterization coverage and the oracle's pixel-centre clip disagree (the L2
    // gate's bounded edge-pixel count), hence a max-abs well above f32 noise on < 1 %.
    assert!(exact.0 < 1e-3 && exact.1 < 0.01, "mpvonc: {exact:?}");
    // The centroid order's own L3 error on this mesh: 8.9e-3 max, 19 % of pixels
    // (tests/order_exact.rs).
    assert!(
        centroid.0 > 5e-3 && centroid.1 > 0.1,
        "centroid: {centroid:?}"
    );
}

#[test]
fn check_runs_with_an_exact_order() {
    if crate::gpu_support::gpu().is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("ptkit-order-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("graded.vtk");
    let mesh = graded_delaunay(150, 250, 3).unwrap();
    ptkit::io::write_mesh(&file, &mesh, "scalar").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ptkit"))
        .args([
            "check",
            "--order",
            "mpvonc",
            "--methods",
            "partial-pre",
            "--size",
            "96",
            "--json",
        ])
        .arg("--out")
        .arg(dir.join("out"))
        .arg(&file)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(doc["order"], "mpvonc");
    assert_eq!(doc["pass"], true);
    let levels: Vec<&str> = doc["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["level"].as_str().unwrap())
        .collect();
    assert_eq!(levels, ["L1", "sort", "draw", "L2"]);
    std::fs::remove_dir_all(&dir).ok();
}
