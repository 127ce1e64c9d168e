use crate::report::plan::Plan;
use crate::report::{ReportOptions, Row};
use std::path::PathBuf;
use std::process::ExitCode;

/// Error-metric report of the integration methods (levels L3 and L4) with sweeps and
/// costs; see docs/report.md.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output folder: report.md, report.html, report.json, report.csv, img/, charts/,
    /// and cache/ (a rerun reuses every measurement found there).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// A small report (one small Marschner–Lobb mesh, 32×32 images) for tests.
    #[arg(long)]
    pub quick: bool,
    /// Meshes (`io::read_mesh` specs), replacing the defaults (the three NASA sets and
    /// Marschner–Lobb). Repeatable.
    #[arg(long = "mesh", value_name = "SPEC")]
    pub meshes: Vec<String>,
    /// TF specs, replacing the defaults (builtin:rainbow, builtin:peaks). Repeatable.
    #[arg(long = "tf", value_name = "SPEC")]
    pub tfs: Vec<String>,
    /// Image side in pixels of the main comparison.
    #[arg(long, value_name = "N")]
    pub size: Option<u32>,
    /// The mesh the sweeps run on (default: the first mesh).
    #[arg(long, value_name = "SPEC")]
    pub sweep_mesh: Option<String>,
    /// Skip the GPU timings.
    #[arg(long)]
    pub no_gpu: bool,
    /// Skip FLIP (the float metrics only).
    #[arg(long)]
    pub no_flip: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut plan = if args.quick {
        Plan::quick()
    } else {
        Plan::full()
    };
    if !args.meshes.is_empty() {
        plan.meshes = args.meshes.clone();
    }
    if !args.tfs.is_empty() {
        plan.tfs = args.tfs.clone();
    }
    if let Some(s) = args.size {
        if s == 0 || s > crate::cli::common::MAX_SIDE {
            anyhow::bail!("--size {s}: must be 1..={}", crate::cli::common::MAX_SIDE);
        }
        plan.size = s;
    }
    plan.flip = !args.no_flip;
    let report = crate::report::run(&ReportOptions {
        out: args.out.clone(),
        plan,
        sweep_mesh: args.sweep_mesh.clone(),
        gpu: !args.no_gpu,
        progress: crate::cli::progress_bar("report", 0),
    })?;
    let main: Vec<&Row> = report.rows.iter().filter(|r| r.sweep == "main").collect();
    println!(
        "report: {} measurements ({} in the main comparison) in {:.0} s; wrote {}/report.{{md,html,json,csv}} and orders.csv",
        report.rows.len(),
        main.len(),
        report.elapsed_s,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
