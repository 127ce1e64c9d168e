//! What each method costs: GPU time per image (lavapipe where there is no GPU), table
//! build times, and the cost of a TF change per method.

use super::error::Result;
use super::measure::{case_camera, case_tf};
use super::plan::{Case, Plan, TfSpec};
use crate::gpu::{GpuContext, GpuRenderOptions};
use crate::reference::preint::PreIntTable;
use crate::reference::psi::PsiTable;
use crate::Method;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::Instant;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TableBuild {
    pub what: String,
    pub seconds: f64,
}

/// One method on one mesh on the GPU (medians over the repeats).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GpuCost {
    pub mesh: String,
    pub method: Method,
    /// `render_gpu` wall time: upload, sort, pass 1, tables, pass 2, read-back.
    pub total_s: f64,
    pub pass2_s: f64,
    /// Seconds to rebuild what a new TF invalidates on the CPU: the 1-D TF table, or
    /// for pre-integration the 3-D table.
    pub tf_tables_s: f64,
    /// A TF change: CPU tables + GPU table upload + pass 2 + read-back (the mesh, its
    /// sort and pass 1 are unchanged).
    pub tf_change_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Costs {
    pub table_builds: Vec<TableBuild>,
    /// `None` with the reason when no GPU adapter was found.
    pub gpu: Result<Vec<GpuCost>, String>,
    pub adapter: Option<String>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The rainbow case of `mesh` at the plan's size: the one the costs are timed on.
fn rainbow_case(plan: &Plan, mesh: &str) -> Case {
    Case {
        mesh: mesh.to_string(),
        tf: TfSpec::Named("builtin:rainbow".into()),
        size: plan.size,
        tf_texels: plan.tf_texels,
        tau_scale: 1.0,
    }
}

/// Ψ table, TF table and pre-integration table build times (the latter two on the first
/// mesh's rainbow TF).
fn table_builds(plan: &Plan, engine: &mut super::measure::Engine) -> Result<Vec<TableBuild>> {
    let mut table_builds = Vec::new();
    for &side in &plan.psi_sides {
        let t = Instant::now();
        let table = PsiTable::build(side);
        table_builds.push(TableBuild {
            what: format!("Ψ table {side}² (exact Ψ per node)"),
            seconds: t.elapsed().as_secs_f64(),
        });
        drop(table);
    }
    let first = plan.meshes.first().cloned().unwrap_or_default();
    let mesh = engine.mesh(&first)?.mesh.clone();
    let tf = case_tf(&rainbow_case(plan, &first), &mesh)?;
    let seen = tf.table_tf(plan.tf_texels)?;
    let t = Instant::now();
    let _ = seen.sample_table(plan.tf_texels)?;
    table_builds.push(TableBuild {
        what: format!("TF table {} texels", plan.tf_texels),
        seconds: t.elapsed().as_secs_f64(),
    });
    for &(n_s, n_l) in &plan.preint_sizes {
        let t = Instant::now();
        let _ = PreIntTable::build(&seen, n_s, n_l, crate::gpu::tables::max_edge(&mesh));
        table_builds.push(TableBuild {
            what: format!("pre-integration table {n_s}²×{n_l} ({first}, rainbow)"),
            seconds: t.elapsed().as_secs_f64(),
        });
    }
    Ok(table_builds)
}

/// Every GPU method on one mesh: medians over the plan's repeats.
fn gpu_costs(
    plan: &Plan,
    engine: &mut super::measure::Engine,
    ctx: &GpuContext,
    spec: &str,
) -> Result<Vec<GpuCost>> {
    let mesh = engine.mesh(spec)?.mesh.clone();
    let case = rainbow_case(plan, spec);
    let tf = case_tf(&case, &mesh)?;
    let cam = case_camera(&case, &mesh);
    let seen = tf.table_tf(plan.tf_texels)?;
    let t = Instant::now();
    let preint = Arc::new(PreIntTable::build(
        &seen,
        plan.preint_default.0,
        plan.preint_default.1,
        crate::gpu::tables::max_edge(&mesh),
    ));
    let preint_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let _ = seen.sample_table(plan.tf_texels)?;
    let tf_table_s = t.elapsed().as_secs_f64();
    let opts = GpuRenderOptions {
        tf_texels: plan.tf_texels,
        psi_size: plan.psi_sides[0],
        preint: Some(preint),
        ..Default::default()
    };
    // The context builds its Ψ table at its first render: keep that out.
    crate::gpu::render_gpu(ctx, &mesh, &cam, &tf, Method::AverageScalar, &opts)?;
    let mut out = Vec::new();
    for method in Method::GPU {
        let (mut total, mut pass2, mut change) = (Vec::new(), Vec::new(), Vec::new());
        // Split-partial-pre reads the control points, which need no CPU
        // table: its TF change is the node upload, in `timings.tables`.
        let cpu_tables = match method {
            Method::PreIntegrated => preint_s,
            Method::SplitPartialPre => 0.0,
            _ => tf_table_s,
        };
        for _ in 0..plan.gpu_repeats.max(1) {
            let t = Instant::now();
            let r = crate::gpu::render_gpu(ctx, &mesh, &cam, &tf, method, &opts)?;
            total.push(t.elapsed().as_secs_f64());
            pass2.push(r.timings.pass2);
            change.push(cpu_tables + r.timings.tables + r.timings.pass2 + r.timings.readback);
        }
        out.push(GpuCost {
            mesh: spec.to_string(),
            method,
            total_s: median(total),
            pass2_s: median(pass2),
            tf_tables_s: cpu_tables,
            tf_change_s: median(change),
        });
    }
    Ok(out)
}

/// Ψ and pre-integration table build times (the latter on the first mesh's rainbow TF)
/// and, if an adapter is found, GPU timings on every mesh.
pub fn measure(
    plan: &Plan,
    engine: &mut super::measure::Engine,
    use_gpu: bool,
    tick: &dyn Fn(),
) -> Result<Costs> {
    // 2: split-partial-pre joined `Method::GPU`; every method is timed in one run.
    let key = ("costs", 2u32, plan, use_gpu);
    if let Some(c) = engine.cache.get::<Costs>(&key) {
        tick();
        return Ok(c);
    }
    let table_builds = table_builds(plan, engine)?;
    let ctx = if use_gpu {
        GpuContext::new().map_err(|e| e.detail)
    } else {
        Err("GPU timings not asked for (--no-gpu)".to_string())
    };
    let (gpu, adapter) = match ctx {
        Err(e) => (Err(e), None),
        Ok(ctx) => {
            let adapter = format!(
                "{} ({}, {})",
                ctx.adapter.name, ctx.adapter.backend, ctx.adapter.driver_info
            );
            let mut out = Vec::new();
            for spec in &plan.meshes {
                out.extend(gpu_costs(plan, engine, &ctx, spec)?);
            }
            (Ok(out), Some(adapter))
        }
    };
    let costs = Costs {
        table_builds,
        gpu,
        adapter,
    };
    engine.cache.put(&key, &costs)?;
    tick();
    Ok(costs)
}
