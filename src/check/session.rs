//! A whole `ptkit check` run: open the adapter, probe its rasterizer, select the cases,
//! run each through the gate ([`run_case`]) and write `check.json`; or that on every
//! adapter in turn ([`run_each_adapter`]). The caller shows the progress ([`Progress`])
//! and prints the results.

use super::corpus::{self, Case, CorpusError, CorpusKind};
use super::{run_case, CheckError, CheckOptions, LevelResult, PreintCache, Result};
use crate::gpu::coverage_probe::{probe_rasterizer, RasterProbe};
use crate::gpu::{AdapterSummary, GpuContext, GpuError, SortBackend};
use crate::io::{read_mesh, ReadOptions};
use crate::raster_rule::{CoverageRule, Source};
use crate::reference::psi::PsiTable;
use crate::{Camera, Method};
use std::path::PathBuf;
use std::sync::Arc;

/// Which cases a run checks.
#[derive(Clone, Debug)]
pub enum Corpus {
    /// A built-in corpus (docs/tolerances.md "The corpus") less the cases that corpus
    /// `skip` also has.
    Builtin {
        kind: CorpusKind,
        skip: Option<CorpusKind>,
    },
    /// Meshes (files or built-in specs), each under the camera `view` gives it.
    Meshes {
        specs: Vec<String>,
        view: Arc<dyn MeshView>,
    },
}

/// What [`MeshView::camera_for`] fails with, kept whole (its causes are its `source()`s).
pub type ViewError = Box<dyn std::error::Error + Send + Sync>;

/// The camera a named mesh is checked under, from the mesh's bounds (the CLI's view
/// flags fit one, or read it from a camera file).
pub trait MeshView: std::fmt::Debug + Send + Sync {
    fn camera_for(&self, bounds: ([f64; 3], [f64; 3])) -> Result<Camera, ViewError>;
}

/// Everything one `ptkit check` run depends on.
#[derive(Clone, Debug)]
pub struct SessionOptions {
    pub corpus: Corpus,
    /// Only the cases whose name contains this text (an error when none does).
    pub only: Option<String>,
    /// Seed of the built-in corpus's random parts.
    pub seed: u64,
    /// Image size of the built-in corpus's mesh cases.
    pub width: u32,
    pub height: u32,
    /// The methods gated; empty: every GPU method.
    pub methods: Vec<Method>,
    /// Ψ table size per axis (the GPU's and the oracle's).
    pub psi_size: usize,
    /// TF table texels.
    pub tf_table_size: usize,
    /// Where `check.json` and failing cases' images and error maps go.
    pub out_dir: PathBuf,
    /// Every L2 comparison leaves its maps in `out_dir`, not only the failing ones.
    pub maps: bool,
    /// The visibility order the GPU draws.
    pub order: crate::order::Order,
    /// Where the centroid sort runs.
    pub sort: SortBackend,
    /// Budget coverage without the snapping rule even where the probe found it.
    pub no_coverage_rule: bool,
    /// Shaders read from this folder at run time instead of the built-in ones.
    pub shaders: Option<PathBuf>,
    /// Stop after the first case that fails.
    pub fail_fast: bool,
}

/// What a run found: `check.json`'s document and the results it holds.
#[derive(Debug)]
pub struct SessionReport {
    /// The adapter, as the document names it.
    pub adapter: String,
    pub pass: bool,
    /// Cases run (fewer than selected after a `fail_fast` stop).
    pub cases: usize,
    /// The cases' wall time.
    pub seconds: f64,
    pub results: Vec<LevelResult>,
    /// The document written to `out_dir/check.json`.
    pub doc: serde_json::Value,
}

impl SessionReport {
    /// The checks that failed.
    pub fn failed(&self) -> usize {
        self.results.iter().filter(|r| !r.pass).count()
    }

    /// The median over L2 checks of their median tightness (NaN without L2 checks).
    pub fn median_tightness(&self) -> f64 {
        let mut tight: Vec<f64> = self
            .results
            .iter()
            .filter_map(|r| r.l2.as_ref().map(|o| o.median_tightness))
            .collect();
        tight.sort_by(f64::total_cmp);
        tight.get(tight.len() / 2).copied().unwrap_or(f64::NAN)
    }

    /// L2's worst pixel over its budget (L1's `worst` counts ulps, so it is left out).
    pub fn l2_worst(&self) -> f64 {
        self.results
            .iter()
            .filter(|r| r.l2.is_some())
            .map(|r| r.worst)
            .fold(0.0, f64::max)
    }
}

/// One adapter's run of [`run_each_adapter`].
#[derive(Debug)]
pub struct AdapterRun {
    pub adapter: AdapterSummary,
    /// Its `out_dir`: a folder of the options' named after the adapter.
    pub out_dir: PathBuf,
    pub report: Result<SessionReport>,
}

/// What a run tells its caller as it goes; every method does nothing unless overridden.
pub trait Progress {
    /// The adapter opened (before the rasterizer probe).
    fn opened(&mut self, _adapter: &AdapterSummary) {}
    /// The rasterizer probed.
    fn probed(&mut self, _probe: &RasterProbe) {}
    /// `count` cases selected; they run next.
    fn cases(&mut self, _count: usize) {}
    /// Case `name` starts.
    fn case(&mut self, _name: &str) {}
    /// The case that started last is done.
    fn case_done(&mut self) {}
    /// No more cases run.
    fn cases_done(&mut self) {}
    /// [`run_each_adapter`]: the run on `adapter` starts.
    fn adapter(&mut self, _adapter: &AdapterSummary) {}
    /// [`run_each_adapter`]: the run on an adapter is done.
    fn adapter_done(&mut self, _run: &AdapterRun) {}
}

/// A run that shows nothing.
impl Progress for () {}

/// One `ptkit check` run on the adapter chosen (`gpu::adapters::choose`): the cases of
/// `opts`, `check.json` written to `opts.out_dir`. A case's error names the case
/// ([`CheckError::Case`]).
pub fn run(opts: &SessionOptions, progress: &mut dyn Progress) -> Result<SessionReport> {
    let ctx = match &opts.shaders {
        Some(dir) => GpuContext::with_shader_dir(dir)?,
        None => GpuContext::new().map_err(GpuError::from)?,
    };
    let adapter = ctx.adapter.to_string();
    progress.opened(&ctx.adapter);
    let probe = probe_rasterizer(&ctx)?;
    let mut raster = probe.properties;
    if opts.no_coverage_rule {
        raster.coverage = CoverageRule::Unknown;
        raster.coverage_from = Source::Flag;
    }
    progress.probed(&probe);
    let methods = if opts.methods.is_empty() {
        Method::GPU.to_vec()
    } else {
        if let Some(&method) = opts.methods.iter().find(|m| !Method::GPU.contains(m)) {
            return Err(CheckError::NotGpuMethod { method });
        }
        opts.methods.clone()
    };
    let check_opts = CheckOptions {
        methods,
        psi_size: opts.psi_size,
        tf_texels: opts.tf_table_size,
        out_dir: opts.out_dir.clone(),
        all_maps: opts.maps,
        order: opts.order,
        sort: opts.sort,
        raster,
    };
    let mut cases = select_cases(opts)?;
    if let Some(only) = &opts.only {
        cases.retain(|c| c.name.contains(only.as_str()));
        if cases.is_empty() {
            return Err(CheckError::NoCaseMatches { only: only.clone() });
        }
    }
    let psi = PsiTable::build(opts.psi_size);
    progress.cases(cases.len());
    let start = std::time::Instant::now();
    let mut results: Vec<LevelResult> = Vec::new();
    let mut preint = PreintCache::default();
    let mut cases_run = 0;
    for case in &cases {
        progress.case(&case.name);
        cases_run += 1;
        let case_results =
            run_case(&ctx, case, &check_opts, &psi, &mut preint).map_err(|e| CheckError::Case {
                name: case.name.clone(),
                source: Box::new(e),
            })?;
        let failed = case_results.iter().any(|r| !r.pass);
        results.extend(case_results);
        progress.case_done();
        if failed && opts.fail_fast {
            break;
        }
    }
    progress.cases_done();
    let seconds = start.elapsed().as_secs_f64();
    let pass = results.iter().all(|r| r.pass);
    std::fs::create_dir_all(&opts.out_dir).map_err(CheckError::Report)?;
    let doc = serde_json::json!({
        "adapter": adapter,
        "target_format": format!("{:?}", ctx.target_format),
        "pass": pass,
        "seconds": seconds,
        "order": opts.order.name(),
        "sort": opts.sort.resolve(&ctx.adapter).name(),
        "cases": cases_run,
        "rasterizer": raster,
        "raster_probe": probe,
        "results": results,
    });
    let text = serde_json::to_string_pretty(&doc).expect("a JSON value has a text");
    std::fs::write(opts.out_dir.join("check.json"), text).map_err(CheckError::Report)?;
    Ok(SessionReport {
        adapter,
        pass,
        cases: cases_run,
        seconds,
        results,
        doc,
    })
}

/// [`run`] on each of `adapters` in turn, each with the budgets of its own rasterizer
/// and its report in a folder of `opts.out_dir` named after it; an adapter whose run
/// fails keeps its error and the next one runs. The adapter chosen is `None` after.
pub fn run_each_adapter(
    opts: &SessionOptions,
    adapters: &[AdapterSummary],
    progress: &mut dyn Progress,
) -> Vec<AdapterRun> {
    let mut runs = Vec::new();
    for adapter in adapters {
        crate::gpu::adapters::choose(Some(&adapter.name));
        let out_dir = opts.out_dir.join(adapter_folder(&adapter.name));
        progress.adapter(adapter);
        let adapter_opts = SessionOptions {
            out_dir: out_dir.clone(),
            ..opts.clone()
        };
        let report = run(&adapter_opts, progress);
        let run = AdapterRun {
            adapter: adapter.clone(),
            out_dir,
            report,
        };
        progress.adapter_done(&run);
        runs.push(run);
    }
    crate::gpu::adapters::choose(None);
    runs
}

/// An adapter's report folder: its name in lower-case ASCII letters and digits, every
/// other character a `-`, none at either end.
fn adapter_folder(name: &str) -> String {
    let slug: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    slug.trim_matches('-').to_string()
}

/// The cases `opts` names, before `only`: the built-in corpus, or the named meshes
/// under their view's cameras.
fn select_cases(opts: &SessionOptions) -> Result<Vec<Case>> {
    match &opts.corpus {
        Corpus::Builtin { kind, skip } => Ok(corpus::builtin_cases(
            *kind,
            *skip,
            opts.seed,
            opts.width,
            opts.height,
        )?),
        Corpus::Meshes { specs, view } => specs
            .iter()
            .map(|spec| {
                let loaded = read_mesh(spec, &ReadOptions::default()).map_err(CorpusError::from)?;
                let camera = view
                    .camera_for(loaded.mesh.bounds())
                    .map_err(CheckError::View)?;
                Ok(corpus::mesh_case(loaded, camera, None)?)
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::adapter_folder;

    #[test]
    fn adapter_folders() {
        assert_eq!(
            adapter_folder("llvmpipe (LLVM 15.0.6, 256 bits)"),
            "llvmpipe--llvm-15-0-6--256-bits"
        );
        assert_eq!(adapter_folder("dawn:swiftshader"), "dawn-swiftshader");
    }
}
