//! Per-stage timings of the GPU pipeline at 512×512: upload, sort, pass 1, pass 2,
//! read-back, and a TF change (tables + pass 2 + read-back). Prints the adapter.
//!
//! Meshes: the three NASA sets (`nasa:bluntfin`, `nasa:comb`, `nasa:post`, read from
//! `PTKIT_DATASETS`) when present, and a jittered n³-cube grid (`PTKIT_BENCH_GRID=n`,
//! 6 tets per cube; default 30, i.e. 162 000 tets).

use criterion::{criterion_group, criterion_main, Criterion};
use ptkit::gpu::{self, GpuContext, GpuMesh};
use ptkit::{Camera, Method, TetMesh, TfPoint, TransferFunction};
use std::time::{Duration, Instant};

// The GPU tests' grid (tests/suite/gpu_support/grid.rs), one source for both.
#[path = "../tests/suite/gpu_support/grid.rs"]
mod grid;
use grid::jittered_grid;

/// A three-point TF over [lo, hi]; τ scaled so a ray across the mesh's bounding
/// radius sees optical depth of order one.
fn tf(lo: f64, hi: f64, tau: f64) -> TransferFunction {
    let p = |s, k, tau| TfPoint { s, k, tau };
    let mid = 0.5 * (lo + hi);
    let hi = if hi > lo { hi } else { lo + 1.0 };
    TransferFunction::new(vec![
        p(lo, [0.1, 0.2, 1.0], 0.5 * tau),
        p(mid, [1.0, 1.0, 0.2], 3.0 * tau),
        p(hi, [1.0, 0.1, 0.0], tau),
    ])
    .expect("tf")
}

fn meshes() -> Vec<(String, TetMesh)> {
    let mut out = Vec::new();
    if ptkit::io::datasets_dir().is_some() {
        for spec in ["nasa:bluntfin", "nasa:comb", "nasa:post"] {
            match ptkit::io::read_mesh(spec, &Default::default()) {
                Ok(m) => out.push((spec.trim_start_matches("nasa:").to_string(), m.mesh)),
                Err(e) => eprintln!("SKIPPED {spec}: {e}"),
            }
        }
    } else {
        eprintln!("SKIPPED NASA sets: no data-set folder (PTKIT_DATASETS)");
    }
    let n: u32 = std::env::var("PTKIT_BENCH_GRID")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30);
    out.push((format!("grid{n}"), jittered_grid(n)));
    out
}

fn stages(c: &mut Criterion) {
    let ctx = match GpuContext::new() {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("SKIPPED gpu bench: {e}");
            return;
        }
    };
    for (name, mesh) in meshes() {
        bench_mesh(c, &ctx, &name, &mesh);
    }
}

fn bench_mesh(c: &mut Criterion, ctx: &GpuContext, name: &str, mesh: &TetMesh) {
    let b = mesh.bounds();
    let cam = Camera::fit(b, 33.0, 21.0, 1.0, 512, 512, false);
    let d = [0, 1, 2].map(|a| b.1[a] - b.0[a]);
    let radius = 0.5 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let (s_lo, s_hi) = mesh
        .scalars
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &s| {
            (lo.min(s as f64), hi.max(s as f64))
        });
    let tf = |k: f64| tf(s_lo, s_hi, k / radius.max(1e-30));
    let pipes = ctx.pipelines();
    let gmesh = GpuMesh::upload(ctx, mesh).expect("upload");
    eprintln!(
        "adapter: {}; {name}: {} tets, {} vertices, {:.2} resident bytes/tet, target {:?}",
        ctx.adapter,
        mesh.tets.len(),
        mesh.positions.len(),
        gmesh.bytes_per_tet(),
        ctx.target_format
    );
    let order = ptkit::order::centroid_order(mesh, &cam);
    let records = pipes.pass1.run(ctx, &gmesh, &cam, &order).expect("pass1");
    let mut g = c.benchmark_group(format!("gpu_{name}_{}tets_512", mesh.tets.len()));
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.bench_function("upload", |b| {
        b.iter(|| {
            let m = GpuMesh::upload(ctx, mesh).expect("upload");
            ctx.wait().expect("wait");
            m
        })
    });
    g.bench_function("sort", |b| {
        b.iter(|| ptkit::order::centroid_order(mesh, &cam))
    });
    g.bench_function("pass1", |b| {
        b.iter(|| pipes.pass1.run(ctx, &gmesh, &cam, &order).expect("pass1"))
    });
    // Pass 1 into the previous view's buffers (what a kept `gpu::Scene` does).
    g.bench_function("pass1_reusing", |b| {
        let mut kept = Some(pipes.pass1.run(ctx, &gmesh, &cam, &order).expect("pass1"));
        b.iter(|| {
            let out = pipes
                .pass1
                .run_reusing(
                    ctx,
                    &gmesh,
                    &cam,
                    gpu::OrderSource::Host(&order),
                    kept.take(),
                )
                .expect("pass1");
            kept = Some(out);
        })
    });
    // Pass 2's two draws of the same triangles (docs/gpu.md "Pass 2"), buffers kept.
    {
        let method = Method::PartialPre;
        let (table, _) = gpu::tf_tables(ctx, &gmesh, &tf(1.0), method, 256).expect("tables");
        for (label, draw) in [
            (
                "full",
                gpu::DrawOptions {
                    compact: false,
                    frustum: false,
                },
            ),
            (
                "compact",
                gpu::DrawOptions {
                    compact: true,
                    frustum: false,
                },
            ),
            ("compact_frustum", gpu::DrawOptions::default()),
        ] {
            let mut scratch = gpu::Pass2Scratch::default();
            g.bench_function(format!("pass2_draw/{label}"), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        let frame = gpu::pass2::Pass2Frame {
                            mesh: &gmesh,
                            tf: &table,
                            method,
                            preint: None,
                            draw,
                            floor: None,
                        };
                        let (_, t) = pipes
                            .renderer
                            .render_with(ctx, &frame, &records, &mut scratch)
                            .expect("render");
                        total += Duration::from_secs_f64(t.wall);
                    }
                    total
                })
            });
        }
    }
    for method in Method::GPU {
        let (table, preint) = gpu::tf_tables(ctx, &gmesh, &tf(1.0), method, 256).expect("tables");
        let (table, preint) = (&table, preint.as_ref());
        let (gmesh, records) = (&gmesh, &records);
        let timed = |pick: fn(f64, f64) -> f64| {
            move |iters: u64| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let (_, p2, rb) = pipes
                        .renderer
                        .render(ctx, gmesh, records, table, method, preint)
                        .expect("render");
                    total += Duration::from_secs_f64(pick(p2, rb));
                }
                total
            }
        };
        g.bench_function(format!("pass2/{method}"), |b| {
            b.iter_custom(timed(|p2, _| p2))
        });
        g.bench_function(format!("readback/{method}"), |b| {
            b.iter_custom(timed(|_, rb| rb))
        });
        // A TF change: new tables, pass 2 and read-back; no pass 1, no Ψ rebuild.
        g.bench_function(format!("tf_change/{method}"), |b| {
            let mut k = 0u32;
            b.iter_custom(|iters| {
                let t = Instant::now();
                for _ in 0..iters {
                    k += 1;
                    let (t2, p2) =
                        gpu::tf_tables(ctx, gmesh, &tf(1.0 + k as f64 * 1e-3), method, 256)
                            .expect("tables");
                    pipes
                        .renderer
                        .render(ctx, gmesh, records, &t2, method, p2.as_ref())
                        .expect("render");
                }
                t.elapsed()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
