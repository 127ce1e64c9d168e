//! CPU cost of each visibility order (docs/orders.md), on the built-in Marschner–Lobb
//! mesh and, when the data-set folder is found, the NASA Post grid.

use criterion::{criterion_group, criterion_main, Criterion};
use ptkit::io::{datasets_dir, read_mesh, ReadOptions};
use ptkit::order::{visibility_order, Order, OrderOptions};
use ptkit::Camera;
use std::time::Duration;

fn orders(c: &mut Criterion) {
    let mut specs = vec!["builtin:marschner-lobb"];
    if datasets_dir().is_some() {
        specs.push("nasa:post");
    } else {
        eprintln!("SKIPPED nasa:post: data-set folder not found (set PTKIT_DATASETS)");
    }
    for spec in specs {
        let mesh = read_mesh(spec, &ReadOptions::default()).expect("mesh").mesh;
        let cam = Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 512, 512, false);
        let mut g = c.benchmark_group(format!(
            "order_{}_{}tets",
            spec.replace(':', "_"),
            mesh.num_tets()
        ));
        g.sample_size(10).measurement_time(Duration::from_secs(5));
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

criterion_group!(benches, orders);
criterion_main!(benches);
