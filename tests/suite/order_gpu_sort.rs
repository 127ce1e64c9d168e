//! The GPU centroid sort (`--sort gpu`, src/gpu/sort.rs) against the CPU's
//! `order::centroid_order`: the same permutation entry for entry (so the same image
//! bit for bit), on jittered, Marschner–Lobb and NASA meshes, both projections, on a
//! grid built so that most centroids tie, with culling, with a paged tet buffer and
//! with pass 1 in many chunks.

use ptkit::gpu::sort::culled_mask;
use ptkit::gpu::{cull, GpuContext, GpuMesh, GpuRenderOptions, OrderSource, Pass1, SortBackend};
use ptkit::io::{datasets_dir, read_mesh, ReadOptions};
use ptkit::order::{centroid_keys, centroid_order, CentroidKey};
use ptkit::{Camera, Method, Projection, TetMesh};

fn gpu_order(ctx: &GpuContext, mesh: &TetMesh, cam: &Camera, page_tets: Option<u32>) -> Vec<u32> {
    let mut g = GpuMesh::upload(ctx, mesh).unwrap();
    if let Some(p) = page_tets {
        g.page_tets = p;
    }
    let s = ctx.pipelines().gpu_sort(ctx);
    let sorted = s
        .centroid_order(ctx, &g, &CentroidKey::new(mesh, cam), None)
        .unwrap();
    sorted.read_order(ctx).unwrap()
}

fn views(mesh: &TetMesh) -> Vec<(&'static str, Camera)> {
    let b = mesh.bounds();
    vec![
        (
            "ortho 30/20",
            Camera::fit(b, 30.0, 20.0, 1.0, 64, 64, false),
        ),
        (
            "ortho -70/45",
            Camera::fit(b, -70.0, 45.0, 1.0, 64, 64, false),
        ),
        ("persp 30/20", Camera::fit(b, 30.0, 20.0, 1.0, 64, 64, true)),
    ]
}

fn assert_same_order(ctx: &GpuContext, spec: &str, mesh: &TetMesh) {
    for (view, cam) in views(mesh) {
        let cpu = centroid_order(mesh, &cam);
        let gpu = gpu_order(ctx, mesh, &cam, None);
        let first_diff = cpu.iter().zip(&gpu).position(|(a, b)| a != b);
        assert_eq!(first_diff, None, "{spec} {view}: orders differ");
        assert_eq!(cpu.len(), gpu.len());
        eprintln!("{spec} {view}: {} tets, GPU order = CPU order", cpu.len());
    }
}

#[test]
fn gpu_sort_is_the_cpu_centroid_order() {
    let Some(ctx) = crate::gpu_support::gpu() else {
        return;
    };
    let mut specs = vec!["builtin:jittered", "builtin:marschner-lobb:24"];
    if datasets_dir().is_some() {
        specs.push("nasa:bluntfin");
    } else if std::env::var("PTKIT_REQUIRE_DATASETS").as_deref() == Ok("1") {
        panic!("PTKIT_REQUIRE_DATASETS=1 but the data-set folder was not found");
    } else {
        eprintln!("SKIPPED nasa:bluntfin: data-set folder not found (set PTKIT_DATASETS)");
    }
    for spec in specs {
        let mesh = read_mesh(spec, &ReadOptions::default()).unwrap().mesh;
        assert_same_order(&ctx, spec, &mesh);
    }
}

/// An n³-cell grid of unit cubes on integer coordinates, six tets per cube (all with
/// the same split), so every cube's tets repeat its neighbours' centroids shifted by
/// whole units: seen along an axis, whole layers of centroids tie in depth.
fn integer_grid(n: u32) -> TetMesh {
    let v = |x: u32, y: u32, z: u32| x + (n + 1) * (y + (n + 1) * z);
    let mut positions = Vec::new();
    for z in 0..=n {
        for y in 0..=n {
            for x in 0..=n {
                positions.push([x as f32, y as f32, z as f32]);
            }
        }
    }
    let mut tets = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let c = |i: u32| v(x + (i & 1), y + ((i >> 1) & 1), z + (i >> 2));
                // Kuhn's six tets along the diagonal 0 → 7.
                for path in [[1, 3], [1, 5], [2, 3], [2, 6], [4, 5], [4, 6]] {
                    tets.push([c(0), c(path[0]), c(path[1]), c(7)]);
                }
            }
        }
    }
    let scalars = positions.iter().map(|p| p[0] / n as f32).collect();
    TetMesh::new(positions, scalars, tets).unwrap().0
}

#[test]
fn ties_are_broken_by_tet_id_as_on_the_cpu() {
    let Some(ctx) = crate::gpu_support::gpu() else {
        return;
    };
    let mesh = integer_grid(12);
    let axis = |eye: [f64; 3], projection| {
        Camera::look_at(eye, [6.0, 6.0, 6.0], [0.0, 1.0, 0.0], 64, 64, projection)
    };
    let ortho = Projection::Orthographic { half_height: 10.0 };
    for (view, cam) in [
        ("ortho along z", axis([6.0, 6.0, 40.0], ortho)),
        ("ortho along -x", axis([-40.0, 6.0, 6.0], ortho)),
        (
            "persp on axis",
            axis(
                [6.0, 6.0, 40.0],
                Projection::Perspective { fov_y_deg: 40.0 },
            ),
        ),
    ] {
        let keys = centroid_keys(&mesh, &cam);
        let mut distinct = keys.clone();
        distinct.sort_unstable();
        distinct.dedup();
        // 10 368 tets in few depth classes (36 along an axis; 1 403 in perspective,
        // where the axis's rings tie): the tie-break decides most of the order.
        assert!(
            distinct.len() * 4 < keys.len(),
            "{view}: {} distinct keys of {}",
            distinct.len(),
            keys.len()
        );
        let cpu = centroid_order(&mesh, &cam);
        // Within a tie the CPU order is ascending id.
        assert!(cpu
            .windows(2)
            .all(|w| keys[w[0] as usize] < keys[w[1] as usize] || w[0] < w[1]));
        assert_eq!(gpu_order(&ctx, &mesh, &cam, None), cpu, "{view}");
        // Keys from a tet buffer bound in pages of 256 tets (the > 128 MiB case).
        assert_eq!(gpu_order(&ctx, &mesh, &cam, Some(256)), cpu, "{view} paged");
        eprintln!(
            "{view}: {} distinct keys for {} tets; GPU = CPU",
            distinct.len(),
            keys.len()
        );
    }
}

/// `builtin:marschner-lobb:N` and a TF with τ = 0 on the lower third of its scalar
/// range, so that the empty-space cull leaves tets out.
fn culled_marschner_lobb(n: usize) -> (TetMesh, ptkit::TransferFunction) {
    let mesh = read_mesh(
        &format!("builtin:marschner-lobb:{n}"),
        &ReadOptions::default(),
    )
    .unwrap()
    .mesh;
    let (s0, s1) = mesh.scalar_range();
    let mid = s0 + (s1 - s0) / 3.0;
    let tf = crate::gpu_support::tf(&[
        (s0, [0.2, 0.4, 1.0], 0.0),
        (mid, [0.2, 0.4, 1.0], 0.0),
        (s1, [1.0, 0.5, 0.1], 6.0),
    ]);
    (mesh, tf)
}

#[test]
fn gpu_sort_draws_the_same_image_and_culls_the_same_tets() {
    let Some(ctx) = crate::gpu_support::gpu() else {
        return;
    };
    let (mesh, tf) = culled_marschner_lobb(20);
    for (view, cam) in views(&mesh) {
        let render = |sort| {
            let opts = GpuRenderOptions {
                sort,
                ..Default::default()
            };
            ptkit::gpu::render_gpu(&ctx, &mesh, &cam, &tf, Method::PartialPre, &opts).unwrap()
        };
        let (c, g) = (render(SortBackend::Cpu), render(SortBackend::Gpu));
        assert!(!c.timings.gpu_sort && g.timings.gpu_sort);
        assert!(
            c.timings.drawn < mesh.num_tets() && c.timings.drawn > 0,
            "{view}: cull"
        );
        assert_eq!(c.timings.drawn, g.timings.drawn, "{view}");
        assert_eq!(c.order, g.order, "{view}");
        let bits = |i: &ptkit::Image| -> Vec<u32> {
            i.pixels.iter().flatten().map(|v| v.to_bits()).collect()
        };
        assert!(bits(&c.image) == bits(&g.image), "{view}: images differ");
        assert!(
            c.image.pixels.iter().any(|p| p[3] > 0.0),
            "{view}: empty image"
        );
        eprintln!(
            "{view}: {} of {} tets drawn; images bit-identical",
            g.timings.drawn,
            mesh.num_tets()
        );

        // The partition pass: the drawn prefix is the CPU's culled centroid order.
        let space = cull::EmptySpace::for_tf(&tf, ptkit::gpu::tables::TF_TEXELS, None).unwrap();
        let (mask, drawn) = culled_mask(&mesh, &space);
        let gmesh = GpuMesh::upload(&ctx, &mesh).unwrap();
        let sorted = ctx
            .pipelines()
            .gpu_sort(&ctx)
            .centroid_order(
                &ctx,
                &gmesh,
                &CentroidKey::new(&mesh, &cam),
                Some((&mask, drawn)),
            )
            .unwrap();
        let cpu = cull::cull_order(&mesh, &centroid_order(&mesh, &cam), &space);
        assert_eq!(sorted.read_drawn(&ctx).unwrap(), cpu, "{view}");
    }
}

#[test]
fn pass1_reads_a_device_order_across_chunks() {
    let Some(ctx) = crate::gpu_support::gpu() else {
        return;
    };
    let mesh = read_mesh("builtin:jittered", &ReadOptions::default())
        .unwrap()
        .mesh;
    let cam = Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 64, 64, false);
    let gmesh = GpuMesh::upload(&ctx, &mesh).unwrap();
    let sorted = ctx
        .pipelines()
        .gpu_sort(&ctx)
        .centroid_order(&ctx, &gmesh, &CentroidKey::new(&mesh, &cam), None)
        .unwrap();
    let order = sorted.read_order(&ctx).unwrap();
    // Chunks of 1000 tets: starts that meet no storage offset alignment.
    let pass1 = Pass1::with_chunk(&ctx, 1000);
    let host = pass1.run(&ctx, &gmesh, &cam, &order).unwrap();
    let dev = pass1
        .run_from(
            &ctx,
            &gmesh,
            &cam,
            OrderSource::Device {
                buffer: &sorted.order,
                offset: 0,
                count: sorted.tets,
            },
        )
        .unwrap();
    assert!(host.chunks.len() > 1);
    let a = ptkit::gpu::read_records(&ctx, &host).unwrap();
    let b = ptkit::gpu::read_records(&ctx, &dev).unwrap();
    assert_eq!(a.len(), mesh.num_tets());
    assert!(a == b, "records differ");
}

#[test]
fn check_and_bench_take_the_sort_flag() {
    if crate::gpu_support::gpu().is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("ptkit-gpu-sort-cli-{}", std::process::id()));
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_ptkit"))
            .args(args)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "{args:?}: {stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_str::<serde_json::Value>(&stdout).unwrap()
    };
    // check: the GPU draws its own GPU-sorted order and the oracle replays it.
    let out = dir.join("check");
    let doc = run(&[
        "check",
        "--sort",
        "gpu",
        "--methods",
        "partial-pre",
        "--size",
        "64",
        "--json",
        "--out",
        out.to_str().unwrap(),
        "builtin:jittered",
    ]);
    assert_eq!(
        (doc["sort"].as_str(), doc["pass"].as_bool()),
        (Some("gpu"), Some(true))
    );
    let doc = run(&[
        "bench",
        "--sort",
        "gpu",
        "--frames",
        "1",
        "--size",
        "64x64",
        "--json",
        "builtin:jittered",
    ]);
    assert_eq!(doc["sort"], "gpu");
    assert!(doc["stages_s"]["sort"]["median"].as_f64().unwrap() > 0.0);
    // auto on lavapipe (device type Cpu) is the CPU sort.
    let doc = run(&[
        "bench",
        "--frames",
        "1",
        "--size",
        "64x64",
        "--json",
        "builtin:jittered",
    ]);
    let expect = if doc["adapter"]["device_type"] == "Cpu" {
        "cpu"
    } else {
        "gpu"
    };
    assert_eq!(doc["sort"], expect);
    std::fs::remove_dir_all(&dir).ok();
}

/// A frame drawn window by window of its order (pass 1 and pass 2 per window, each
/// window blended over the last) is bit for bit the frame drawn in one window, from the
/// host order and from the GPU sort's buffer (window starts at offsets that meet no
/// alignment), and a second frame through the same windows creates no buffer.
#[test]
fn windowed_frames_draw_the_one_window_image() {
    let Some(ctx) = crate::gpu_support::gpu() else {
        return;
    };
    let (mesh, tf) = culled_marschner_lobb(12);
    let bits =
        |i: &ptkit::Image| -> Vec<u32> { i.pixels.iter().flatten().map(|v| v.to_bits()).collect() };
    for (view, cam) in views(&mesh) {
        for sort in [SortBackend::Cpu, SortBackend::Gpu] {
            let opts = |window_tets| GpuRenderOptions {
                sort,
                window_tets,
                ..Default::default()
            };
            let whole = ptkit::gpu::render_gpu(
                &ctx,
                &mesh,
                &cam,
                &tf,
                Method::PartialPre,
                &opts(Some(u32::MAX)),
            )
            .unwrap();
            assert_eq!(whole.timings.chunks, 1, "{view}");
            let drawn = whole.timings.drawn as u32;
            assert!(
                drawn > 2000 && drawn < mesh.num_tets() as u32,
                "{view}: {drawn}"
            );
            let mut scene = ptkit::gpu::Scene::new(&ctx, &mesh).unwrap();
            for frame in 0..2 {
                let windowed = scene
                    .render(&cam, &tf, Method::PartialPre, &opts(Some(777)))
                    .unwrap();
                assert_eq!(windowed.timings.chunks, drawn.div_ceil(777) as usize);
                assert_eq!(windowed.timings.triangles, whole.timings.triangles);
                assert!(
                    bits(&windowed.image) == bits(&whole.image),
                    "{view} {sort:?} frame {frame}: windowed image differs"
                );
                if frame == 1 {
                    assert_eq!(windowed.timings.allocations, 0, "{view} {sort:?}");
                }
            }
        }
    }
}
