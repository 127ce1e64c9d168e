//! Classification throughput (tets/s): the table path's f64 CPU twin and the oracle's
//! direct-geometry record, on random tets under a fitted orthographic camera.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ptkit::cpu::pass1_classify;
use ptkit::table::classification_table;
use ptkit_reference::record::tet_record;
use ptkit_reference::Camera;
use rand::{Rng, SeedableRng};
use std::hint::black_box;

fn tets(n: usize) -> Vec<([[f64; 3]; 4], [f64; 4])> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    (0..n)
        .map(|_| {
            let c: [f64; 3] = std::array::from_fn(|_| rng.random_range(-0.9..0.9));
            let p = std::array::from_fn(|_| {
                std::array::from_fn(|k| c[k] + rng.random_range(-0.05..0.05))
            });
            (p, std::array::from_fn(|_| rng.random_range(0.0..1.0)))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let cam = Camera::fit(([-1.0; 3], [1.0; 3]), 30.0, 20.0, 1.0, 512, 512, false);
    let data = tets(100_000);
    let table = classification_table();
    let mut g = c.benchmark_group("classify");
    g.throughput(Throughput::Elements(data.len() as u64));
    g.bench_function("table_path_f64", |b| {
        b.iter(|| {
            data.iter()
                .map(|(p, s)| pass1_classify::classify(&cam, p, s, table).class_id)
                .sum::<u32>()
        })
    });
    g.bench_function("oracle_record", |b| {
        b.iter(|| {
            data.iter()
                .map(|(p, s)| tet_record(black_box(p), s, &cam).class_id)
                .sum::<u32>()
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
