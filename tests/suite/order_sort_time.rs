//! The measurement behind `--sort auto` (docs/orders.md "Sort time against pass 2"):
//! the CPU centroid sort plus the order's upload against the GPU key pass plus radix
//! sort, on Marschner–Lobb grids of 10K–1M tets and the NASA sets, on this machine's
//! adapter. A measurement, not a test (no timed assertion), so ignored by default:
//! `cargo test --test suite order_sort_time:: -- --ignored --nocapture`.
//! It does assert that the two orders are identical.

use ptkit::gpu::{GpuContext, GpuMesh};
use ptkit::io::{datasets_dir, read_mesh, ReadOptions};
use ptkit::order::{centroid_depths, centroid_order, CentroidKey};
use ptkit::Camera;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
#[ignore = "a measurement: prints the docs/orders.md sort-time table"]
fn sort_time_table() {
    let Some(ctx) = crate::gpu_support::gpu() else {
        return;
    };
    let reps: usize = std::env::var("PTKIT_SORT_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let mut specs: Vec<String> = [14, 28, 41, 60]
        .map(|n| format!("builtin:marschner-lobb:{n}"))
        .to_vec();
    if datasets_dir().is_some() {
        specs.extend(["nasa:bluntfin", "nasa:comb", "nasa:post"].map(String::from));
    } else {
        eprintln!("SKIPPED the NASA data sets: data-set folder not found (set PTKIT_DATASETS)");
    }
    println!("adapter: {}", ctx.adapter);
    println!(
        "| data set | tets | CPU sort | + upload | CPU total | GPU keys + radix | GPU / CPU |"
    );
    println!("|---|---|---|---|---|---|---|");
    let sorter = ctx.pipelines().gpu_sort(&ctx);
    for spec in specs {
        let mesh = read_mesh(&spec, &ReadOptions::default()).unwrap().mesh;
        let cam = Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 512, 512, false);
        let gmesh = GpuMesh::upload(&ctx, &mesh).unwrap();
        let key = CentroidKey::new(&mesh, &cam);
        let gpu_once = || sorter.centroid_order(&ctx, &gmesh, &key, None).unwrap();
        let cpu_once = |ctx: &GpuContext| {
            let t = Instant::now();
            let order = centroid_order(&mesh, &cam);
            let sort = t.elapsed().as_secs_f64();
            let buf = ctx
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("order upload"),
                    contents: bytemuck::cast_slice(&order),
                    usage: wgpu::BufferUsages::STORAGE,
                });
            ctx.queue.submit([]);
            ctx.wait().unwrap();
            drop(buf);
            (order, sort, t.elapsed().as_secs_f64())
        };
        // Warm-up (and the identity check): first dispatches compile on lavapipe.
        let (cpu_order, _, _) = cpu_once(&ctx);
        assert_eq!(gpu_once().read_order(&ctx).unwrap(), cpu_order, "{spec}");
        // How far the integer key's order is from a sort of the f64 depths (ties by id).
        let depth = centroid_depths(&mesh, &cam);
        let mut by_f64: Vec<u32> = (0..mesh.num_tets() as u32).collect();
        by_f64.sort_by(|&a, &b| {
            depth[b as usize]
                .total_cmp(&depth[a as usize])
                .then(a.cmp(&b))
        });
        let moved = by_f64
            .iter()
            .zip(&cpu_order)
            .filter(|(a, b)| a != b)
            .count();
        eprintln!(
            "{spec}: {moved} of {} positions differ from the f64-depth order",
            mesh.num_tets()
        );
        let (mut sort, mut total, mut gpu) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..reps {
            let (_, s, t) = cpu_once(&ctx);
            sort.push(s);
            total.push(t);
            let t = Instant::now();
            drop(gpu_once());
            gpu.push(t.elapsed().as_secs_f64());
        }
        let (s, t, g) = (median(sort), median(total), median(gpu));
        println!(
            "| {spec} | {} | {:.1} ms | {:.1} ms | {:.1} ms | {:.1} ms | {:.2} |",
            mesh.num_tets(),
            1e3 * s,
            1e3 * (t - s),
            1e3 * t,
            1e3 * g,
            g / t
        );
    }
}
