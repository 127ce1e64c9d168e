//! Pass 2's draw paths change no pixel: the full draw (12 vertices per tet), the
//! compacted draw (only each fan's triangles, listed on the GPU by a prefix sum) and
//! the compacted draw with the view-frustum cull give bit-identical images, for every
//! GPU method, orthographic and perspective, fitted and zoomed (so that the frustum
//! cull bites), and with the eye inside the mesh (tets crossing the eye plane are
//! discarded by pass 1 in every path). A [`Scene`]'s repeated frame creates no buffer
//! and gives the same image.

use ptkit::gpu::{self, DrawOptions, GpuContext, GpuRenderOptions, Scene};
use ptkit::{Camera, Method};

use crate::gpu_support::same_image;

/// Σ n_tri over the records (3, 4, 2, 1 for classes 1..4, 2 for a straddler), and those of tets whose
/// projected vertices all lie more than a pixel off one side of the image, and the
/// number of tets with a vertex at or behind the eye plane (perspective).
fn expected_triangles(ctx: &GpuContext, mesh: &ptkit::TetMesh, cam: &Camera) -> (u64, u64, usize) {
    let records = gpu::dump_records(ctx, mesh, cam).expect("records");
    let mut all = 0;
    let mut off = 0;
    let mut behind = 0;
    for (t, r) in records.iter().enumerate() {
        let p = mesh.tet_positions(t);
        let mut straddles = false;
        if !cam.is_orthographic() && p.iter().any(|&v| cam.view_depth(v) <= 0.0) {
            behind += 1;
            // Drawn as the viewport (two triangles, never culled) when part of it lies
            // in front of the eye, discarded when all of it lies behind.
            straddles = p.iter().any(|&v| cam.view_depth(v) > 0.0);
            let want = if straddles {
                ptkit::gpu::layout::CLASS_STRADDLE
            } else {
                0
            };
            assert_eq!(r.class_id, want, "tet {t} at or behind the eye plane");
        }
        let n = [0u64, 3, 4, 2, 1, 2][r.class_id as usize];
        all += n;
        let q: Vec<[f64; 3]> = p.iter().map(|&v| cam.project(v)).collect();
        let (w, h) = (cam.width as f64, cam.height as f64);
        let outside = q.iter().all(|p| p[0] < -1.5)
            || q.iter().all(|p| p[0] > w + 1.5)
            || q.iter().all(|p| p[1] < -1.5)
            || q.iter().all(|p| p[1] > h + 1.5);
        if outside && !straddles {
            off += n;
        }
    }
    (all, off, behind)
}

#[test]
fn draw_paths_change_no_pixel() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return;
    }
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", ctx.adapter);
    let mesh = ptkit::io::read_mesh("builtin:marschner-lobb:10", &Default::default())
        .expect("builtin mesh")
        .mesh;
    let tf = rainbow(&mesh);
    let b = mesh.bounds();
    // (perspective, zoom): zoom 4 puts most of the mesh off screen; zoom 0 stands
    // for an eye inside the mesh, looking past its centre (perspective).
    let views = [
        (false, 1.0),
        (true, 1.0),
        (false, 4.0),
        (true, 4.0),
        (true, 0.0),
    ];
    for (perspective, zoom) in views {
        let cam = if zoom == 0.0 {
            let (lo, hi) = b;
            let eye = [0, 1, 2].map(|a| lo[a] + 0.3 * (hi[a] - lo[a]));
            let centre = [0, 1, 2].map(|a| lo[a] + 0.6 * (hi[a] - lo[a]));
            Camera::look_at(
                eye,
                centre,
                [0.0, 1.0, 0.0],
                80,
                64,
                ptkit::reference::camera::Projection::Perspective { fov_y_deg: 70.0 },
            )
        } else {
            Camera::fit(b, 30.0, 20.0, zoom, 80, 64, perspective)
        };
        let (all_tri, off_tri, behind) = expected_triangles(&ctx, &mesh, &cam);
        for method in Method::GPU {
            let render = |compact, frustum| {
                let opts = GpuRenderOptions {
                    draw: DrawOptions { compact, frustum },
                    ..Default::default()
                };
                gpu::render_gpu(&ctx, &mesh, &cam, &tf, method, &opts).expect("render")
            };
            let full = render(false, false);
            let compact = render(true, false);
            let culled = render(true, true);
            let what = format!("{} perspective={perspective} zoom={zoom}", method.name());
            eprintln!(
                "{what}: triangles full {} compact {} frustum {}",
                full.timings.triangles, compact.timings.triangles, culled.timings.triangles
            );
            assert_eq!(full.timings.triangles, 4 * mesh.tets.len() as u64);
            assert_eq!(compact.timings.triangles, all_tri, "{what}");
            // The host's test is stricter (1.5 px) than the shader's (1 px), so it
            // finds a subset of the culled triangles.
            assert!(culled.timings.triangles <= all_tri - off_tri, "{what}");
            if zoom == 4.0 {
                assert!(
                    culled.timings.triangles * 2 < compact.timings.triangles,
                    "{what}: the frustum cull should drop most of a 4× zoom"
                );
            }
            if zoom == 0.0 {
                // Pass 1 discards the tets at or behind the eye plane in every path.
                assert!(
                    behind > 50,
                    "{what}: only {behind} tets cross the eye plane"
                );
            }
            let lit = same_image(&full.image, &compact.image, &format!("{what} compact"));
            same_image(&full.image, &culled.image, &format!("{what} frustum"));
            assert!(lit > 200, "{what}: only {lit} lit pixels");
        }
    }
}

#[test]
fn scene_frames_reuse_every_buffer() {
    if std::env::var("PTKIT_SKIP_GPU").as_deref() == Ok("1") {
        eprintln!("SKIPPED: PTKIT_SKIP_GPU=1, GPU test not run");
        return;
    }
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e}"));
    let mesh = ptkit::io::read_mesh("builtin:marschner-lobb:8", &Default::default())
        .expect("builtin mesh")
        .mesh;
    let tf = rainbow(&mesh);
    let b = mesh.bounds();
    let cam = Camera::fit(b, 30.0, 20.0, 1.0, 48, 40, false);
    let other = Camera::fit(b, 70.0, -10.0, 1.3, 48, 40, false);
    let opts = GpuRenderOptions::default();
    let once = gpu::render_gpu(&ctx, &mesh, &cam, &tf, Method::PartialPre, &opts).expect("render");
    assert!(once.timings.allocations > 0);
    let mut scene = Scene::new(&ctx, &mesh).expect("scene");
    let first = scene
        .render(&cam, &tf, Method::PartialPre, &opts)
        .expect("frame 1");
    assert_eq!(first.timings.allocations, once.timings.allocations);
    // A new view and a new method reuse the same buffers; back to the first view
    // gives the one-shot image bit for bit.
    let turned = scene
        .render(&other, &tf, Method::AverageColour, &opts)
        .expect("frame 2");
    assert_eq!(turned.timings.allocations, 0);
    let again = scene
        .render(&cam, &tf, Method::PartialPre, &opts)
        .expect("frame 3");
    assert_eq!(again.timings.allocations, 0);
    same_image(&once.image, &again.image, "scene frame 3");
    same_image(&once.image, &first.image, "scene frame 1");
    let fresh =
        gpu::render_gpu(&ctx, &mesh, &other, &tf, Method::AverageColour, &opts).expect("render");
    same_image(&fresh.image, &turned.image, "scene frame 2");
}

/// The CLI's default TF (rainbow over the mesh's scalar range, τ > 0 everywhere).
fn rainbow(mesh: &ptkit::TetMesh) -> ptkit::TransferFunction {
    ptkit::tf_io::default_tf(mesh.scalar_range(), mesh.bounds()).expect("rainbow")
}
