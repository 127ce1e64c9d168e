//! `ptkit check`: the regression gate a shader developer runs before merging a change.

use super::common::CameraArgs;
use crate::check::session::{self, AdapterRun, Corpus, SessionOptions, ViewError};
use crate::check::LevelResult;
use crate::gpu::coverage_probe::RasterProbe;
use crate::gpu::AdapterSummary;
use crate::Method;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

#[derive(clap::Args, Debug)]
#[command(mut_arg("size", |a| a.help(
    "Image size of the mesh cases, WIDTHxHEIGHT or N (square); default 256x256, or the \
     camera file's. Single-tet cases use 64x64"
)))]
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
    /// The mesh cases' camera (single-tet cases use their own, 64×64).
    #[command(flatten)]
    pub view: CameraArgs,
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
    let opts = options(&args);
    if args.all_adapters {
        return run_all_adapters(&opts);
    }
    let report = session::run(&opts, &mut Shown::default())?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report.doc)?);
    } else {
        print_table(&report.results, &report.adapter);
        println!(
            "{} cases, {} checks, {} failed, {:.1} s; adapter {}; report {}",
            report.cases,
            report.results.len(),
            report.failed(),
            report.seconds,
            report.adapter,
            args.out.join("check.json").display()
        );
        println!("{}", if report.pass { "PASS" } else { "FAIL" });
    }
    Ok(if report.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The mesh cases' image size where neither `--size` nor a camera file gives one.
const MESH_CASE_SIZE: super::common::Size = super::common::Size {
    width: 256,
    height: 256,
};

/// The run `args` asks for, as the library's options.
pub(super) fn options(args: &Args) -> SessionOptions {
    let size = args.view.size.unwrap_or(MESH_CASE_SIZE);
    let corpus = if args.meshes.is_empty() {
        Corpus::Builtin {
            kind: match (args.corpus, args.quick) {
                (Some(k), _) => k,
                (None, true) => CorpusKind::Quick,
                (None, false) => CorpusKind::Full,
            },
            skip: args.skip_corpus,
        }
    } else {
        Corpus::Meshes {
            specs: args.meshes.clone(),
            view: Arc::new(CameraArgs {
                // A fitted camera at the mesh cases' size; a camera file at its own.
                size: args
                    .view
                    .size
                    .or(args.view.camera.is_none().then_some(MESH_CASE_SIZE)),
                ..args.view.clone()
            }),
        }
    };
    SessionOptions {
        corpus,
        only: args.only.clone(),
        seed: args.seed,
        width: size.width,
        height: size.height,
        methods: args.methods.clone(),
        psi_size: args.psi_size,
        tf_table_size: args.tf_table_size,
        out_dir: args.out.clone(),
        maps: args.maps,
        order: args.order,
        sort: args.sort,
        no_coverage_rule: args.no_coverage_rule,
        shaders: args.shaders.clone(),
        fail_fast: args.fail_fast,
    }
}

/// The named meshes' cameras: the view flags' fit, or the camera file.
impl session::MeshView for CameraArgs {
    fn camera_for(&self, bounds: ([f64; 3], [f64; 3])) -> Result<crate::Camera, ViewError> {
        Ok(self.camera(bounds)?)
    }
}

/// A run as the CLI shows it on stderr: the adapter and its probe, a bar over the
/// cases, and under `--all-adapters` a line per adapter (on stdout).
#[derive(Default)]
pub(super) struct Shown {
    bar: Option<indicatif::ProgressBar>,
}

impl session::Progress for Shown {
    fn opened(&mut self, adapter: &AdapterSummary) {
        eprintln!("adapter: {adapter}");
    }

    fn probed(&mut self, probe: &RasterProbe) {
        for line in probe.describe() {
            eprintln!("{line}");
        }
    }

    fn cases(&mut self, count: usize) {
        self.bar = Some(super::progress_bar("check", count as u64));
    }

    fn case(&mut self, name: &str) {
        if let Some(bar) = &self.bar {
            bar.set_message(name.to_string());
        }
    }

    fn case_done(&mut self) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
        }
    }

    fn cases_done(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }

    fn adapter(&mut self, adapter: &AdapterSummary) {
        // A bar a failed run left goes first.
        self.bar = None;
        eprintln!("== {adapter}");
    }

    fn adapter_done(&mut self, run: &AdapterRun) {
        if let Ok(report) = &run.report {
            println!(
                "{}: {} cases, {} checks, {} failed, {:.1} s; report {}",
                run.adapter.name,
                report.cases,
                report.results.len(),
                report.failed(),
                report.seconds,
                run.out_dir.join("check.json").display()
            );
        }
    }
}

/// `--all-adapters`: the gate on each adapter in turn, then a row per adapter.
fn run_all_adapters(opts: &SessionOptions) -> anyhow::Result<ExitCode> {
    let found = super::adapters::found_adapters()?;
    let runs = session::run_each_adapter(opts, &found, &mut Shown::default());
    let rows: Vec<String> = runs
        .into_iter()
        .map(|run| match run.report {
            Ok(report) => {
                let failed = report.failed();
                let verdict = if failed == 0 { "PASS" } else { "FAIL" };
                // The cases' column unpadded, as it has always printed (it was a JSON
                // value, whose `Display` ignores the width).
                format!(
                    "{:<40} {} {:>7} {:>7} {:>10.2e} {:>9.3} {verdict}",
                    run.adapter.name,
                    report.cases,
                    report.results.len(),
                    failed,
                    report.median_tightness(),
                    report.l2_worst()
                )
            }
            Err(e) => format!("{:<40} FAIL: {:#}", run.adapter.name, anyhow::Error::new(e)),
        })
        .collect();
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn view_camera(args: &[&str]) -> crate::Camera {
        let argv = ["ptkit", "check", "builtin:tet"].iter().chain(args);
        let super::super::Command::Check(a) = super::super::Cli::parse_from(argv).command else {
            unreachable!("parsed as check")
        };
        let Corpus::Meshes { view, .. } = options(&a).corpus else {
            unreachable!("a named mesh")
        };
        view.camera_for(([0.0; 3], [1.0; 3])).expect("camera")
    }

    /// A fitted camera is the mesh cases' 256×256 unless `--size` says otherwise; a
    /// camera file keeps its own image size unless `--size` says otherwise.
    #[test]
    fn mesh_case_sizes() {
        let size = |c: crate::Camera| (c.width, c.height);
        assert_eq!(size(view_camera(&[])), (256, 256));
        assert_eq!(size(view_camera(&["--size", "40x30"])), (40, 30));
        let file =
            std::env::temp_dir().join(format!("ptkit-check-cam-{}.json", std::process::id()));
        let cam = crate::Camera::fit(([0.0; 3], [1.0; 3]), 10.0, 5.0, 1.0, 96, 64, false);
        std::fs::write(&file, serde_json::to_string(&cam).unwrap()).unwrap();
        let path = file.to_str().unwrap();
        assert_eq!(size(view_camera(&["--camera", path])), (96, 64));
        assert_eq!(
            size(view_camera(&["--camera", path, "--size", "8x8"])),
            (8, 8)
        );
        let _ = std::fs::remove_file(&file);
    }
}
