//! `ptkit check`: the regression gate of a shader developer (issue 5).

use crate::check::{self, corpus, CheckOptions, LevelResult};
use crate::io::{read_mesh, ReadOptions};
use crate::reference::psi::PsiTable;
use crate::Method;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Meshes to check (files or built-in specs). Default: the built-in corpus (single
    /// tets of all 50 valid rows in 8 poses, degenerate tets, Marschner–Lobb, a jittered
    /// mesh) plus the NASA data sets when PTKIT_DATASETS is set.
    pub meshes: Vec<String>,
    /// Read `pass1_classify.wgsl`, `pass2_raster.wgsl` (and `common.wgsl`) from DIR at
    /// run time instead of the built-in shaders; files missing there are built in.
    #[arg(long, value_name = "DIR")]
    pub shaders: Option<PathBuf>,
    /// Methods to gate (comma-separated). Default: every GPU method.
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<Method>,
    /// Image size (square) for mesh cases; single-tet cases use 64×64.
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Ψ table size per axis (shared by the GPU and the oracle).
    #[arg(long, default_value_t = 512)]
    pub psi_size: usize,
    /// TF table texels.
    #[arg(long, default_value_t = 256)]
    pub tf_table_size: usize,
    /// Only the single-tet and degenerate cases (quick).
    #[arg(long)]
    pub quick: bool,
    /// Output folder for failing cases' images and error maps, and `check.json`.
    #[arg(long, default_value = "ptkit-check")]
    pub out: PathBuf,
    /// Visibility order the GPU draws; an exact one (mpvonc on convex meshes, power on
    /// Delaunay ones) lets L2 be read without sort effects.
    #[arg(long, value_enum, default_value_t = crate::order::Order::Centroid)]
    pub order: crate::order::Order,
    /// Where the centroid sort runs: cpu (rayon, then uploaded), gpu (WGSL radix sort,
    /// the order stays on the device) or auto (cpu on software adapters, gpu on
    /// hardware ones; docs/orders.md).
    #[arg(long, value_enum, default_value_t = crate::gpu::SortBackend::Auto)]
    pub sort: crate::gpu::SortBackend,
    /// Print one JSON document on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let ctx = match &args.shaders {
        Some(dir) => crate::gpu::GpuContext::with_shader_dir(dir)?,
        None => crate::gpu::GpuContext::new()?,
    };
    let adapter = ctx.adapter.to_string();
    eprintln!("adapter: {adapter}");
    let methods = if args.methods.is_empty() {
        Method::GPU.to_vec()
    } else {
        if let Some(m) = args.methods.iter().find(|m| !Method::GPU.contains(m)) {
            anyhow::bail!(
                "method {m} has no GPU implementation; choose from {:?}",
                Method::GPU.map(|m| m.name())
            );
        }
        args.methods.clone()
    };
    let opts = CheckOptions {
        methods,
        psi_size: args.psi_size,
        tf_texels: args.tf_table_size,
        out_dir: args.out.clone(),
        order: args.order,
        sort: args.sort,
    };
    let mut cases = Vec::new();
    if args.meshes.is_empty() {
        cases.extend(corpus::single_tet_cases(1));
        cases.extend(corpus::degenerate_cases());
        if !args.quick {
            let mut specs = vec![
                "builtin:marschner-lobb".to_string(),
                "builtin:jittered".to_string(),
            ];
            if std::env::var_os("PTKIT_DATASETS").is_some() {
                specs.extend(["nasa:bluntfin", "nasa:comb", "nasa:post"].map(String::from));
            }
            for spec in specs {
                cases.push(mesh_case(&spec, args.size)?);
            }
        }
    } else {
        for spec in &args.meshes {
            cases.push(mesh_case(spec, args.size)?);
        }
    }
    let psi = PsiTable::build(args.psi_size);
    let bar = super::progress_bar("check", cases.len() as u64);
    let start = std::time::Instant::now();
    let mut results: Vec<LevelResult> = Vec::new();
    let mut preint = check::PreintCache::default();
    for case in &cases {
        bar.set_message(case.name.clone());
        results.extend(check::run_case(&ctx, case, &opts, &psi, &mut preint)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let passed = results.iter().all(|r| r.pass);
    std::fs::create_dir_all(&args.out)?;
    let doc = serde_json::json!({
        "adapter": adapter,
        "target_format": format!("{:?}", ctx.target_format),
        "pass": passed,
        "seconds": seconds,
        "order": args.order.name(),
        "sort": args.sort.resolve(&ctx.adapter).name(),
        "cases": cases.len(),
        "results": results,
    });
    std::fs::write(
        args.out.join("check.json"),
        serde_json::to_string_pretty(&doc)?,
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_table(&results, &adapter);
        println!(
            "{} cases, {} checks, {} failed, {:.1} s; adapter {adapter}; report {}",
            cases.len(),
            results.len(),
            results.iter().filter(|r| !r.pass).count(),
            seconds,
            args.out.join("check.json").display()
        );
        println!("{}", if passed { "PASS" } else { "FAIL" });
    }
    Ok(if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn mesh_case(spec: &str, size: u32) -> anyhow::Result<check::Case> {
    let loaded = read_mesh(spec, &ReadOptions::default())?;
    let mesh = loaded.mesh;
    let bounds = mesh.bounds();
    // The documented default view: azimuth 30°, elevation 20° (grid faces not edge-on).
    let camera = crate::Camera::fit(bounds, 30.0, 20.0, 1.0, size, size, false);
    let tf = crate::tf_io::default_tf(mesh.scalar_range(), bounds)?;
    Ok(check::Case {
        name: loaded.source,
        mesh,
        camera,
        tf,
        row: None,
        preint_l_max: None,
    })
}

/// Single-tet cases are summarised per level and method (one line each, with the worst
/// case named); mesh cases get a line each.
fn print_table(results: &[LevelResult], adapter: &str) {
    println!(
        "{:<34} {:<5} {:<15} {:>12} {:>10} {:<5}",
        "case", "level", "method", "worst", "tolerance", "pass"
    );
    let tet = |r: &LevelResult| r.case.starts_with("row") || r.case.starts_with("degenerate");
    let mut groups: Vec<(String, &str, Option<Method>)> = Vec::new();
    for r in results.iter().filter(|r| tet(r)) {
        let key = (
            if r.case.starts_with("row") {
                "single tets (50 rows)"
            } else {
                "degenerate tets"
            }
            .to_string(),
            r.level,
            r.method,
        );
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    for (name, level, method) in groups {
        let members: Vec<&LevelResult> = results
            .iter()
            .filter(|r| {
                tet(r)
                    && r.level == level
                    && r.method == method
                    && (r.case.starts_with("row") == name.starts_with("single"))
            })
            .collect();
        let worst = members
            .iter()
            .max_by(|a, b| a.worst.total_cmp(&b.worst))
            .expect("non-empty group");
        let fails = members.iter().filter(|r| !r.pass).count();
        println!(
            "{:<34} {:<5} {:<15} {:>12.3e} {:>10.3e} {:<5}  ({} cases, {} failed; worst {})",
            name,
            level,
            method.map_or("-".into(), |m| m.to_string()),
            worst.worst,
            worst.tolerance,
            if fails == 0 { "ok" } else { "FAIL" },
            members.len(),
            fails,
            worst.case
        );
    }
    for r in results.iter().filter(|r| !tet(r)) {
        println!(
            "{:<34} {:<5} {:<15} {:>12.3e} {:>10.3e} {:<5}  {}",
            r.case,
            r.level,
            r.method.map_or("-".into(), |m| m.to_string()),
            r.worst,
            r.tolerance,
            if r.pass { "ok" } else { "FAIL" },
            r.detail
        );
    }
    println!("adapter: {adapter}");
}
