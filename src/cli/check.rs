//! `ptkit check`: the regression gate a shader developer runs before merging a change.

use super::common::CameraArgs;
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
    /// Read the WGSL from DIR at run time instead of the built-in shaders: any of
    /// `common.wgsl`, `pass1_classify.wgsl`, `pass2_raster.wgsl`, `pass2_compact.wgsl`,
    /// `centroid_keys.wgsl`, `radix_sort.wgsl`; files missing there are built in.
    #[arg(long, value_name = "DIR")]
    pub shaders: Option<PathBuf>,
    /// Methods to gate (comma-separated). Default: every GPU method.
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<Method>,
    /// Image size for mesh cases, WIDTHxHEIGHT or N (square); single-tet cases use 64×64.
    #[arg(long, value_name = "WxH", default_value = "256x256")]
    pub size: super::common::Size,
    /// Degrees about +y for the mesh cases' fitted camera (0 looks along −z).
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub azimuth: f64,
    /// Degrees above the horizontal for the mesh cases' fitted camera.
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true)]
    pub elevation: f64,
    /// Magnification of the mesh cases' fitted camera: 1 fits the bounding sphere.
    #[arg(long, default_value_t = 1.0)]
    pub zoom: f64,
    /// Perspective (30° vertical field of view) for the mesh cases instead of orthographic.
    #[arg(long)]
    pub perspective: bool,
    /// Check the named meshes under this camera (the serde JSON form of `Camera`,
    /// docs/conventions.md) instead of a fitted one; `--size` is ignored then.
    #[arg(long, value_name = "FILE.json")]
    pub camera: Option<PathBuf>,
    /// Only the corpus cases whose name contains this text (e.g. `persp-row15`).
    #[arg(long, value_name = "TEXT")]
    pub only: Option<String>,
    /// Seed of the corpus's random parts (the single tets' depths).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Ψ table size per axis (shared by the GPU and the oracle).
    #[arg(long, default_value_t = 512)]
    pub psi_size: usize,
    /// TF table texels.
    #[arg(long, default_value_t = 256)]
    pub tf_table_size: usize,
    /// Only the single-tet cases (orthographic, one perspective distance, near-equal
    /// depths) and the degenerate ones: the quick corpus (`--corpus quick`).
    #[arg(long)]
    pub quick: bool,
    /// Which built-in corpus: `sample` (one orthographic and one perspective pose per
    /// row, the near-equal-depth and degenerate tets: `ptkit mutants`' first stage),
    /// `quick` or `full` (the default).
    #[arg(long, value_enum)]
    pub corpus: Option<CorpusKind>,
    /// Output folder for failing cases' images and error maps, and `check.json`.
    #[arg(long, default_value = "ptkit-check")]
    pub out: PathBuf,
    /// Write every L2 comparison's images, error maps and budget image to `--out`, not
    /// only the failing ones': where the budget is loose shows in `*_budget.exr`
    /// (channel 0 the tolerance, 1 the segments on the ray, 2 the coverage share).
    #[arg(long)]
    pub maps: bool,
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
    /// Stop at the first case that fails (the report then holds the cases up to it):
    /// `ptkit mutants` needs only the verdict of a mutant the gate kills.
    #[arg(long)]
    pub fail_fast: bool,
    /// Budget coverage without the rasterizer's snapping rule even where the coverage
    /// probe found the adapter follows it: every pixel centre within the snapping
    /// distance of a fan edge may then go to any triangle near it (docs/tolerances.md
    /// "Coverage").
    #[arg(long)]
    pub no_coverage_rule: bool,
    /// Leave out the cases that this smaller built-in corpus also has: `ptkit mutants`
    /// ran them in its previous stage, so running them again decides nothing.
    #[arg(long, value_enum, value_name = "CORPUS", hide = true)]
    pub skip_corpus: Option<CorpusKind>,
    /// Run the gate on every adapter `ptkit adapters` lists, each with the budgets of
    /// its own rasterizer, each report in `--out`/ADAPTER/; one summary row per adapter.
    #[arg(long, conflicts_with = "json")]
    pub all_adapters: bool,
}

/// The built-in corpora, smallest first (`check::corpus::CorpusKind`).
pub use crate::check::corpus::CorpusKind;

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.all_adapters {
        return run_all_adapters(&args);
    }
    let (doc, results) = run_results(&args, &args.out)?;
    let passed = doc["pass"].as_bool() == Some(true);
    let adapter = doc["adapter"].as_str().unwrap_or_default();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_table(&results, adapter);
        println!(
            "{} cases, {} checks, {} failed, {:.1} s; adapter {adapter}; report {}",
            doc["cases"],
            results.len(),
            results.iter().filter(|r| !r.pass).count(),
            doc["seconds"].as_f64().unwrap_or_default(),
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

/// The document `ptkit check --json` prints (and writes to `check.json`), for library
/// callers.
pub fn run_doc(args: Args) -> anyhow::Result<serde_json::Value> {
    Ok(run_results(&args, &args.out)?.0)
}

/// `--all-adapters`: the gate on each adapter in turn, then a row per adapter.
fn run_all_adapters(args: &Args) -> anyhow::Result<ExitCode> {
    let found = super::adapters::found_adapters()?;
    let mut rows = Vec::new();
    for adapter in &found {
        crate::gpu::adapters::choose(Some(&adapter.name));
        let slug: String = adapter
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '-'
                }
            })
            .collect();
        let out = args.out.join(slug.trim_matches('-'));
        eprintln!("== {adapter}");
        let row = match run_results(args, &out) {
            Ok((doc, results)) => {
                let mut tight: Vec<f64> = results
                    .iter()
                    .filter_map(|r| r.l2.as_ref().map(|o| o.median_tightness))
                    .collect();
                tight.sort_by(f64::total_cmp);
                // L2's worst pixel over its budget (L1's `worst` counts ulps).
                let worst = results
                    .iter()
                    .filter(|r| r.l2.is_some())
                    .map(|r| r.worst)
                    .fold(0.0, f64::max);
                let failed = results.iter().filter(|r| !r.pass).count();
                println!(
                    "{}: {} cases, {} checks, {failed} failed, {:.1} s; report {}",
                    adapter.name,
                    doc["cases"],
                    results.len(),
                    doc["seconds"].as_f64().unwrap_or_default(),
                    out.join("check.json").display()
                );
                let median = tight.get(tight.len() / 2).copied().unwrap_or(f64::NAN);
                let verdict = if failed == 0 { "PASS" } else { "FAIL" };
                format!(
                    "{:<40} {:>6} {:>7} {:>7} {median:>10.2e} {worst:>9.3} {verdict}",
                    adapter.name,
                    doc["cases"],
                    results.len(),
                    failed
                )
            }
            Err(e) => format!("{:<40} FAIL: {e:#}", adapter.name),
        };
        rows.push(row);
    }
    crate::gpu::adapters::choose(None);
    println!(
        "{:<40} {:>6} {:>7} {:>7} {:>10} {:>9} verdict",
        "adapter", "cases", "checks", "failed", "tightness", "L2 worst"
    );
    for row in &rows {
        println!("{row}");
    }
    let passed = rows.iter().all(|r| r.ends_with("PASS"));
    println!("{}", if passed { "PASS" } else { "FAIL" });
    Ok(if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn run_results(
    args: &Args,
    out: &std::path::Path,
) -> anyhow::Result<(serde_json::Value, Vec<LevelResult>)> {
    let ctx = match &args.shaders {
        Some(dir) => crate::gpu::GpuContext::with_shader_dir(dir)?,
        None => crate::gpu::GpuContext::new()?,
    };
    let adapter = ctx.adapter.to_string();
    eprintln!("adapter: {adapter}");
    let probe = crate::gpu::coverage_probe::probe_rasterizer(&ctx)?;
    let mut raster = probe.properties;
    if args.no_coverage_rule {
        raster.coverage = crate::raster_rule::CoverageRule::Unknown;
        raster.coverage_from = crate::raster_rule::Source::Flag;
    }
    for line in probe.describe() {
        eprintln!("{line}");
    }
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
        out_dir: out.to_path_buf(),
        all_maps: args.maps,
        order: args.order,
        sort: args.sort,
        raster,
    };
    let mut cases = corpus_for(args)?;
    if let Some(only) = &args.only {
        cases.retain(|c| c.name.contains(only.as_str()));
        if cases.is_empty() {
            anyhow::bail!("--only {only}: no case of the corpus has that in its name");
        }
    }
    let psi = PsiTable::build(args.psi_size);
    let bar = super::progress_bar("check", cases.len() as u64);
    let start = std::time::Instant::now();
    let mut results: Vec<LevelResult> = Vec::new();
    let mut preint = check::PreintCache::default();
    let mut cases_run = 0;
    for case in &cases {
        bar.set_message(case.name.clone());
        cases_run += 1;
        let case_results = check::run_case(&ctx, case, &opts, &psi, &mut preint)
            .map_err(|e| anyhow::Error::new(e).context(format!("case {}", case.name)))?;
        let failed = case_results.iter().any(|r| !r.pass);
        results.extend(case_results);
        bar.inc(1);
        if failed && args.fail_fast {
            break;
        }
    }
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let passed = results.iter().all(|r| r.pass);
    std::fs::create_dir_all(out)?;
    let doc = serde_json::json!({
        "adapter": adapter,
        "target_format": format!("{:?}", ctx.target_format),
        "pass": passed,
        "seconds": seconds,
        "order": args.order.name(),
        "sort": args.sort.resolve(&ctx.adapter).name(),
        "cases": cases_run,
        "rasterizer": raster,
        "raster_probe": probe,
        "results": results,
    });
    std::fs::write(out.join("check.json"), serde_json::to_string_pretty(&doc)?)?;
    Ok((doc, results))
}

/// The cases `args` names: the built-in corpus (docs/tolerances.md "The corpus"), or
/// the named meshes under the camera the flags give.
fn corpus_for(args: &Args) -> anyhow::Result<Vec<check::Case>> {
    let mut cases = Vec::new();
    if !args.meshes.is_empty() {
        let view = CameraArgs {
            size: Some(args.size),
            azimuth: args.azimuth,
            elevation: args.elevation,
            zoom: args.zoom,
            perspective: args.perspective,
            camera: args.camera.clone(),
        };
        for spec in &args.meshes {
            let loaded = read_mesh(spec, &ReadOptions::default())?;
            let camera = view.camera(loaded.mesh.bounds())?;
            cases.push(corpus::mesh_case(loaded, camera, None)?);
        }
        return Ok(cases);
    }
    let kind = match (args.corpus, args.quick) {
        (Some(k), _) => k,
        (None, true) => CorpusKind::Quick,
        (None, false) => CorpusKind::Full,
    };
    Ok(corpus::builtin_cases(
        kind,
        args.skip_corpus,
        args.seed,
        args.size.width,
        args.size.height,
    )?)
}

/// The family a single-tet case belongs to (its table line), or `None` for a mesh case.
fn family(case: &str) -> Option<&'static str> {
    [
        ("row", "single tets (50 rows)"),
        ("persp-row", "perspective tets (50 rows)"),
        ("equal-depth", "near-equal-depth tets"),
        ("degenerate", "degenerate tets"),
    ]
    .into_iter()
    .find(|(prefix, _)| case.starts_with(prefix))
    .map(|(_, name)| name)
}

/// Single-tet cases are summarised per family, level and method (one line each, with
/// the worst case named and the median of the cases' tightness); mesh cases get a line
/// each. Tightness: the median over covered pixels of error/budget (L2).
fn print_table(results: &[LevelResult], adapter: &str) {
    println!(
        "{:<44} {:<5} {:<15} {:>10} {:>10} {:>9} {:>7} {:<5}",
        "case", "level", "method", "worst", "tolerance", "tightness", ">100×", "pass"
    );
    let tightness = |r: &LevelResult| {
        r.l2.as_ref()
            .map(|o| (o.median_tightness, o.loose_fraction))
    };
    let mut groups: Vec<(&str, &str, Option<Method>)> = Vec::new();
    for r in results {
        if let Some(f) = family(&r.case) {
            if !groups.contains(&(f, r.level, r.method)) {
                groups.push((f, r.level, r.method));
            }
        }
    }
    let fmt_t = |t: Option<(f64, f64)>| match t {
        Some((m, l)) => (format!("{m:.2e}"), format!("{:.1}%", 100.0 * l)),
        None => ("-".into(), "-".into()),
    };
    for (name, level, method) in groups {
        let members: Vec<&LevelResult> = results
            .iter()
            .filter(|r| family(&r.case) == Some(name) && r.level == level && r.method == method)
            .collect();
        let worst = members
            .iter()
            .max_by(|a, b| a.worst.total_cmp(&b.worst))
            .expect("non-empty group");
        let fails = members.iter().filter(|r| !r.pass).count();
        // The group's tightness: the median case's.
        let mut t: Vec<(f64, f64)> = members.iter().filter_map(|r| tightness(r)).collect();
        t.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (tt, tl) = fmt_t(t.get(t.len() / 2).copied());
        println!(
            "{:<44} {:<5} {:<15} {:>10.3e} {:>10.3e} {:>9} {:>7} {:<5}  ({} cases, {} failed; worst {})",
            name,
            level,
            method.map_or("-".into(), |m| m.to_string()),
            worst.worst,
            worst.tolerance,
            tt,
            tl,
            if fails == 0 { "ok" } else { "FAIL" },
            members.len(),
            fails,
            worst.case
        );
    }
    for r in results.iter().filter(|r| family(&r.case).is_none()) {
        let (tt, tl) = fmt_t(tightness(r));
        println!(
            "{:<44} {:<5} {:<15} {:>10.3e} {:>10.3e} {:>9} {:>7} {:<5}  {}",
            r.case,
            r.level,
            r.method.map_or("-".into(), |m| m.to_string()),
            r.worst,
            r.tolerance,
            tt,
            tl,
            if r.pass { "ok" } else { "FAIL" },
            r.detail
        );
    }
    println!("adapter: {adapter}");
}
