//! `ptkit mutants`: proves the gate's power the way cargo-mutants proves a test suite's.
//! Every valid mutant of every shader runs `ptkit check` in a child process (so a mutant
//! that hangs the device is a timeout, not a hung run): the sample corpus first, the
//! quick corpus on its survivors, then (without `--quick`) the full corpus on theirs.
//! The engine is `crate::mutants`; this module parses the arguments and prints.

use crate::mutants::{
    base_shaders, baseline, catalogue, load_classification, run_mutants, source, write_report, Plan,
};
pub use crate::mutants::{Outcome, Status};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// `--quick`'s default sample: fits the 5-minute budget with the sample and quick
/// corpora.
pub const QUICK_SAMPLE: usize = 24;
/// The full run's default sample (seeded, over every file), sized for 30 minutes on a
/// 2-core lavapipe machine: the killed mutants cost seconds each, but every survivor
/// runs the full corpus (about a minute per job there).
pub const FULL_SAMPLE: usize = 240;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Mutate the shaders in DIR (files missing there are the built-in ones).
    #[arg(long, value_name = "DIR")]
    pub shaders: Option<PathBuf>,
    /// A fixed sample of `--sample` mutants (default 24) of pass1_classify.wgsl and
    /// pass2_raster.wgsl, gated on the sample and quick corpora only.
    #[arg(long)]
    pub quick: bool,
    /// How many mutants to run, drawn deterministically (seeded) from the valid ones.
    /// Default: 24 with --quick, else 240 (`FULL_SAMPLE`: about a quarter of the
    /// built-in catalogue, what the full corpus gets through in half an hour on a
    /// 2-core lavapipe machine; the catalogue is too large for every mutant there).
    #[arg(long, conflicts_with = "all")]
    pub sample: Option<usize>,
    /// Every valid mutant instead of a sample (the built-in catalogue's 1,101 took 28
    /// minutes on a fast 2-core lavapipe machine and would take about an hour on a
    /// slow one: each survivor runs the whole full corpus).
    #[arg(long)]
    pub all: bool,
    /// Seed of the sample.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Mutants gated at once (child processes).
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Seconds a gate run may take before its mutant counts as a timeout: at least
    /// this, and at least 3 × jobs × what the unmutated shaders took on that corpus
    /// (measured first, so that a slow machine does not turn survivors into timeouts).
    #[arg(long, default_value_t = 120)]
    pub timeout: u64,
    /// Only list the valid mutants (and count the invalid ones); run nothing.
    #[arg(long)]
    pub list: bool,
    /// Output folder: `mutants.json` at the end, `mutants.jsonl` (one line per mutant as
    /// it finishes) during the run.
    #[arg(long, default_value = "ptkit-mutants")]
    pub out: PathBuf,
    /// Only mutate these files (comma-separated names, e.g. pass2_raster.wgsl).
    #[arg(long, value_delimiter = ',')]
    pub files: Vec<String>,
    /// Run the mutants classified as equivalent (`mutants-equivalent.json`) through the
    /// full corpus too. By default they stop after the quick corpus: their
    /// classification argues the change invisible, the sample and quick corpora catch
    /// one that went stale, and the full corpus on each would be a third of a
    /// whole-catalogue run.
    #[arg(long)]
    pub recheck_equivalents: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let base = base_shaders(args.shaders.as_deref())?;
    let classification = load_classification(args.shaders.as_deref())?;
    let wanted = |f: &str| {
        if !args.files.is_empty() {
            args.files.iter().any(|w| w == f)
        } else if args.quick {
            f == "pass1_classify.wgsl" || f == "pass2_raster.wgsl"
        } else {
            true
        }
    };
    let (valid, invalid) = catalogue(&base, &wanted);
    eprintln!(
        "{} valid mutants ({} rejected by naga) over {} files",
        valid.len(),
        invalid.len(),
        base.iter().filter(|(f, _)| wanted(f)).count()
    );
    if args.list {
        for (i, m) in valid.iter().enumerate() {
            println!("#{i} {:?}\n{}", m.operator, m.diff(source(&base, m.file)));
        }
        return Ok(ExitCode::SUCCESS);
    }
    let mut order: Vec<usize> = (0..valid.len()).collect();
    let n = if args.all {
        valid.len()
    } else {
        args.sample.unwrap_or(if args.quick {
            QUICK_SAMPLE
        } else {
            FULL_SAMPLE
        })
    };
    if n < valid.len() {
        order.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(args.seed));
        order.truncate(n);
        order.sort_unstable();
    }
    std::fs::create_dir_all(&args.out)?;
    let exe = std::env::current_exe()?;
    let stages: &[&'static str] = if args.quick {
        &["sample", "quick"]
    } else {
        &["sample", "quick", "full"]
    };
    let start = Instant::now();
    let timeouts = baseline(&exe, args.timeout, args.jobs, &base, stages)?;
    let progress_log = std::fs::File::create(args.out.join("mutants.jsonl"))?;
    let bar = super::progress_bar("mutants", order.len() as u64);
    let plan = Plan {
        exe: &exe,
        base: &base,
        stages,
        timeouts: &timeouts,
        classification: &classification,
        recheck_equivalents: args.recheck_equivalents,
        jobs: args.jobs,
    };
    let results = run_mutants(&plan, &valid, &order, progress_log, &|outcome| {
        bar.set_message(format!("#{} {:?}", outcome.id, outcome.status));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    print_table(&results, invalid.len(), seconds);
    let report = write_report(
        &args.out,
        seconds,
        valid.len(),
        invalid.len(),
        args.quick,
        args.seed,
        &results,
    )?;
    println!("report: {}", report.display());
    Ok(ExitCode::SUCCESS)
}

fn print_table(results: &[Outcome], rejected: usize, seconds: f64) {
    println!(
        "{:<22} {:>7} {:>7} {:>8} {:>10} {:>8} {:>8} {:>10}",
        "shader", "mutants", "killed", "survived", "equivalent", "timeout", "invalid", "kill rate"
    );
    let mut files: Vec<&str> = results.iter().map(|o| o.mutant.file).collect();
    files.dedup();
    for f in files {
        let of: Vec<&Outcome> = results.iter().filter(|o| o.mutant.file == f).collect();
        let count = |s: Status| of.iter().filter(|o| o.status == s).count();
        let (k, sv, eq, t, inv) = (
            count(Status::Killed),
            count(Status::Survived),
            count(Status::Equivalent),
            count(Status::Timeout),
            count(Status::Invalid),
        );
        // Kill rate over the non-equivalent mutants the gate judged (timeouts count as
        // killed: the gate did not pass them).
        let judged = k + sv + t;
        println!(
            "{:<22} {:>7} {:>7} {:>8} {:>10} {:>8} {:>8} {:>9.1}%",
            f,
            of.len(),
            k,
            sv,
            eq,
            t,
            inv,
            if judged > 0 {
                100.0 * (k + t) as f64 / judged as f64
            } else {
                0.0
            }
        );
    }
    println!("({rejected} candidates rejected by naga were not run)");
    for o in results.iter().filter(|o| o.status == Status::Survived) {
        println!(
            "survivor #{} ({:?}, came within {:.2e} of its budget):\n{}",
            o.id, o.mutant.operator, o.worst_ratio, o.diff
        );
    }
    println!("{} mutants run in {seconds:.0} s", results.len());
}
