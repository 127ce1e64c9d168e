//! `ptkit report`: levels L3 (sort error) and L4 (method error) of DESIGN.md's
//! verification ladder over meshes × TFs × integration methods, sweeps of image size,
//! TF sharpness, TF table size and opacity scale, and what each method costs; written
//! as Markdown, self-contained HTML, JSON and CSV. See docs/report.md. L4 is measured
//! by `check::l4`; this module plans, caches, charts and formats.

pub mod cache;
pub mod charts;
pub mod costs;
pub mod error;
pub mod measure;
pub mod orders;
pub mod output;
pub mod plan;

use error::{ReportError, Result};
use measure::{Engine, Measurement};
use plan::{Case, Plan, TfSpec};
use serde::Serialize;
use std::path::PathBuf;

/// One measurement placed in the report: in the main comparison or at a sweep point.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// `main` or the sweep's name.
    pub sweep: String,
    /// The sweep's parameter at this point (image side, 1/half-width, texels, scale);
    /// 0 in the main comparison.
    pub param: f64,
    #[serde(flatten)]
    pub m: Measurement,
}

/// The exact image of a main case.
#[derive(Clone, Debug, Serialize)]
pub struct MainCase {
    pub mesh: String,
    pub tf: String,
    pub tets: usize,
    pub exact_png: Option<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub plan: Plan,
    pub sweep_mesh: String,
    pub main_cases: Vec<MainCase>,
    pub rows: Vec<Row>,
    pub costs: costs::Costs,
    /// L3 per data set and visibility order.
    pub orders: orders::OrdersSection,
    pub elapsed_s: f64,
}

pub struct ReportOptions {
    pub out: PathBuf,
    pub plan: Plan,
    /// The mesh the sweeps run on (default: the first of the plan's).
    pub sweep_mesh: Option<String>,
    pub gpu: bool,
    /// Ticks once per measurement; its length is set here. The CLI passes a styled bar on
    /// stderr, tests a hidden one (the report does not know how it is shown).
    pub progress: indicatif::ProgressBar,
}

/// Runs everything (reusing `out/cache/`) and writes the four files.
pub fn run(opts: &ReportOptions) -> Result<Report> {
    let start = std::time::Instant::now();
    let plan = &opts.plan;
    if plan.meshes.is_empty() || plan.tfs.is_empty() {
        return Err(ReportError::Plan(
            "report: need at least one mesh and one TF".into(),
        ));
    }
    let mut engine = Engine::new(&opts.out, plan.flip)?;
    let sweep_mesh = opts
        .sweep_mesh
        .clone()
        .unwrap_or_else(|| plan.meshes[0].clone());
    let main_variants = plan.main_variants();
    let sweep_variants = plan.sweep_variants();
    let sweeps = plan.sweeps(&sweep_mesh);
    let total = plan.meshes.len() * plan.tfs.len() * main_variants.len()
        + sweeps.len() * sweep_variants.len()
        + plan.meshes.len()
        + 1;
    let bar = &opts.progress;
    bar.set_length(total as u64);
    let tick = || bar.inc(1);

    let mut rows = Vec::new();
    let mut main_cases = Vec::new();
    for mesh in &plan.meshes {
        for tf in &plan.tfs {
            let case = Case {
                mesh: mesh.clone(),
                tf: TfSpec::Named(tf.clone()),
                size: plan.size,
                tf_texels: plan.tf_texels,
                tau_scale: 1.0,
            };
            bar.set_message(format!("{mesh} {}", case.tf.label()));
            let (ms, imgs) = engine.measure(&case, &main_variants, true, &tick)?;
            main_cases.push(MainCase {
                mesh: mesh.clone(),
                tf: case.tf.label(),
                tets: engine.mesh(mesh)?.mesh.num_tets(),
                exact_png: imgs.exact_png,
            });
            rows.extend(ms.into_iter().map(|m| Row {
                sweep: "main".into(),
                param: 0.0,
                m,
            }));
        }
    }
    for (name, param, case) in &sweeps {
        bar.set_message(format!("sweep {name} = {param}"));
        let (ms, _) = engine.measure(case, &sweep_variants, false, &tick)?;
        rows.extend(ms.into_iter().map(|m| Row {
            sweep: name.to_string(),
            param: *param,
            m,
        }));
    }
    bar.set_message("visibility orders");
    let orders = orders::measure(plan, &mut engine, &tick)?;
    bar.set_message("costs");
    let costs = costs::measure(plan, &mut engine, opts.gpu, &tick)?;
    bar.finish_and_clear();
    let report = Report {
        plan: plan.clone(),
        sweep_mesh,
        main_cases,
        rows,
        costs,
        orders,
        elapsed_s: start.elapsed().as_secs_f64(),
    };
    output::write_all(&report, &opts.out)?;
    Ok(report)
}
