//! Oracle benchmarks: the exact-order, exact-integral render of a combustion-chamber
//! sized mesh (57×33×25 grid, five tets per cell: 215 040 tets) at 512×512, and the
//! pre-integration table build.

use criterion::{criterion_group, criterion_main, Criterion};
use ptkit_reference::preint::PreIntTable;
use ptkit_reference::raycast::{render, RenderSettings};
use ptkit_reference::{Camera, TetMesh, TfPoint, TransferFunction};

/// The grid of the combustion chamber (57×33×25 points, roughly its extent) with a
/// smooth scalar in [0, 1]; five tets per cell, alternating split so faces conform.
fn chamber_sized_grid() -> TetMesh {
    let n = [56usize, 32, 24];
    let (lo, hi) = ([-0.5f64, -5.5, -1.6], [15.5f64, 5.5, 13.5]);
    let vid = |i: usize, j: usize, k: usize| (i + (n[0] + 1) * (j + (n[1] + 1) * k)) as u32;
    let mut pos = Vec::new();
    let mut sc = Vec::new();
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                let p = [
                    lo[0] + (hi[0] - lo[0]) * i as f64 / n[0] as f64,
                    lo[1] + (hi[1] - lo[1]) * j as f64 / n[1] as f64,
                    lo[2] + (hi[2] - lo[2]) * k as f64 / n[2] as f64,
                ];
                pos.push([p[0] as f32, p[1] as f32, p[2] as f32]);
                let s =
                    0.5 + 0.25 * (0.4 * p[0]).sin() * (0.5 * p[1]).cos() + 0.2 * (0.3 * p[2]).sin();
                sc.push(s as f32);
            }
        }
    }
    let even: [[usize; 4]; 5] = [
        [1, 2, 4, 7],
        [0, 1, 2, 4],
        [3, 1, 2, 7],
        [5, 1, 4, 7],
        [6, 2, 4, 7],
    ];
    let odd: [[usize; 4]; 5] = [
        [0, 3, 5, 6],
        [1, 0, 3, 5],
        [2, 0, 3, 6],
        [4, 0, 5, 6],
        [7, 3, 5, 6],
    ];
    let mut tets = Vec::new();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let v = |b: usize| vid(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
                let split = if (i + j + k) % 2 == 0 { even } else { odd };
                for t in split {
                    tets.push(t.map(v));
                }
            }
        }
    }
    TetMesh::new(pos, sc, tets).expect("grid mesh is valid").0
}

fn tf() -> TransferFunction {
    let p = |s: f64, k: [f64; 3], tau: f64| TfPoint { s, k, tau };
    TransferFunction::new(vec![
        p(0.0, [0.0, 0.0, 1.0], 0.0),
        p(0.3, [0.0, 1.0, 1.0], 0.2),
        p(0.5, [0.0, 1.0, 0.0], 0.05),
        p(0.7, [1.0, 1.0, 0.0], 0.6),
        p(1.0, [1.0, 0.0, 0.0], 1.5),
    ])
    .expect("valid TF")
    .table_tf(256)
    .expect("table TF")
}

fn bench(c: &mut Criterion) {
    let mesh = chamber_sized_grid();
    let tf = tf();
    let cam = Camera::fit(mesh.bounds(), 30.0, 20.0, 1.0, 512, 512, false);
    let settings = RenderSettings::exact();
    c.bench_function("render_exact_512_chamber_grid", |b| {
        b.iter(|| render(&mesh, &cam, &tf, &settings, None).expect("render"))
    });
    c.bench_function("preint_table_64x64x32", |b| {
        b.iter(|| PreIntTable::build(&tf, 64, 32, 4.0))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
