//! Reading and splitting the oxygen post (PLOT3D, 109,744 points → 513,375 tets),
//! and the same mesh read back from .vtu and .off.

use criterion::{criterion_group, criterion_main, Criterion};
use ptkit::io::{read_mesh, write_mesh, ReadOptions};

fn bench(c: &mut Criterion) {
    if ptkit::io::datasets_dir().is_none() {
        eprintln!("*** SKIPPED io bench: data sets not found (set PTKIT_DATASETS) ***");
        return;
    }
    let opts = ReadOptions::default();
    c.bench_function("read+split nasa:post (513,375 tets)", |b| {
        b.iter(|| read_mesh("nasa:post", &opts).expect("post reads"))
    });
    let m = read_mesh("nasa:post", &opts).expect("post reads");
    let dir = std::env::temp_dir().join(format!("ptkit-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    for ext in ["vtu", "vtk", "off"] {
        let p = dir.join(format!("post.{ext}"));
        write_mesh(&p, &m.mesh, &m.scalar_name).expect("write");
        let s = p.to_str().expect("utf-8 path").to_string();
        c.bench_function(&format!("read post.{ext}"), |b| {
            b.iter(|| read_mesh(&s, &opts).expect("reads"))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
