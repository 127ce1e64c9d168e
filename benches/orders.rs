//! CPU cost of each visibility order (docs/orders.md), on the built-in Marschner–Lobb
//! mesh and, when the data-set folder is found, the NASA Post grid; and the centroid
//! sort on each backend: CPU sort + order upload against the GPU key pass + radix
//! sort (`--sort cpu|gpu`), on this machine's adapter.
//!
//! Short run: `cargo bench --bench orders -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, Criterion};
use ptkit::gpu::{GpuContext, GpuMesh};
use ptkit::io::{datasets_dir, read_mesh, ReadOptions};
use ptkit::order::{centroid_order, visibility_order, CentroidKey, Order, OrderOptions};
use ptkit::Camera;

fn specs() -> Vec<&'static str> {
    let mut specs = vec!["builtin:marschner-lobb"];
    if datasets_dir().is_some() {
        specs.push("nasa:post");
    } else {
        eprintln!("SKIPPED nasa:post: data-set folder not found (set PTKIT_DATASETS)");
    }
    specs
}

fn group_name(what: &str, spec: &str, tets: usize) -> String {
    format!("{what}_{}_{tets}tets", spec.replace(':', "_"))
}

fn orders(c: &mut Criterion) {
    for spec in specs() {
        let mesh = read_mesh(spec, &ReadOptions::default()).expect("mesh").mesh;
        let cam = Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 512, 512, false);
        let mut g = c.benchmark_group(group_name("order", spec, mesh.num_tets()));
        g.sample_size(10);
        for order in Order::ALL {
            g.bench_function(order.name(), |b| {
                b.iter(|| {
                    visibility_order(order, &mesh, &cam, &OrderOptions::default()).expect("order")
                })
            });
        }
        g.finish();
    }
}

fn sort_backends(c: &mut Criterion) {
    let ctx = match GpuContext::new() {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("SKIPPED the GPU sort benches: {e}");
            return;
        }
    };
    eprintln!("adapter: {}", ctx.adapter);
    let sorter = ctx.pipelines().gpu_sort(&ctx);
    for spec in specs() {
        let mesh = read_mesh(spec, &ReadOptions::default()).expect("mesh").mesh;
        let cam = Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 512, 512, false);
        let gmesh = GpuMesh::upload(&ctx, &mesh).expect("upload");
        let key = CentroidKey::new(&mesh, &cam);
        let mut g = c.benchmark_group(group_name("centroid_sort", spec, mesh.num_tets()));
        g.sample_size(10);
        g.bench_function("cpu_sort_and_upload", |b| {
            b.iter(|| {
                let order = centroid_order(&mesh, &cam);
                let buf = ctx
                    .device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("order"),
                        contents: bytemuck::cast_slice(&order),
                        usage: wgpu::BufferUsages::STORAGE,
                    });
                ctx.queue.submit([]);
                ctx.wait().expect("wait");
                buf
            })
        });
        g.bench_function("gpu_keys_and_radix", |b| {
            b.iter(|| {
                sorter
                    .centroid_order(&ctx, &gmesh, &key, None)
                    .expect("GPU sort")
            })
        });
        g.finish();
    }
}

criterion_group!(benches, orders, sort_backends);
criterion_main!(benches);
