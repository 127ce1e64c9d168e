//! `ptkit fuzz`: degenerate tetrahedra through the table path and the oracle; failing
//! cases are shrunk and written as reproducers (docs/fuzz.md).

use crate::fuzz::families::Family;
use crate::fuzz::{format_table, repro, run_family, shrink, split_cases, FamilyStats};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Total number of cases, split evenly over the families run.
    #[arg(long, default_value_t = 100_000)]
    pub cases: u64,
    /// Run seed: case i of family F is drawn from a stream seeded by (seed, F, i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run only this family (repeatable); default: all.
    #[arg(long, value_enum)]
    pub family: Vec<Family>,
    /// Also run batches through the GPU pipeline.
    #[arg(long)]
    pub gpu: bool,
    /// Machine-readable output (one JSON object).
    #[arg(long)]
    pub json: bool,
    /// Where shrunk reproducers of failing cases are written.
    #[arg(long, default_value = "fixtures/fuzz")]
    pub repro_dir: PathBuf,
    /// Do not write reproducers.
    #[arg(long)]
    pub no_repro: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.gpu {
        anyhow::bail!(
            "`ptkit fuzz --gpu`: the GPU pipeline (ptkit::gpu::dump_records) has not landed in this build"
        );
    }
    let families = if args.family.is_empty() {
        Family::ALL.to_vec()
    } else {
        args.family.clone()
    };
    let counts = split_cases(args.cases, families.len());
    let bar = if args.json {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(args.cases)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} cases {elapsed} (eta {eta}) {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    // Panics are caught per case and reported as failures; keep the default hook from
    // printing each one over the progress bar.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let start = std::time::Instant::now();
    let mut stats: Vec<FamilyStats> = Vec::new();
    for (&family, &n) in families.iter().zip(&counts) {
        bar.set_message(family.name());
        stats.push(run_family(family, n, args.seed, &|k| bar.inc(k)));
    }
    bar.finish_and_clear();
    let elapsed = start.elapsed().as_secs_f64();
    let table = crate::table::classification_table();
    let mut written = Vec::new();
    let mut failures = Vec::new();
    for st in &stats {
        for (case, msg) in &st.failing {
            let kind = msg.split(':').next().unwrap_or(msg);
            let small = shrink::shrink(case, kind, table);
            let out = crate::fuzz::checks::check_case(&small, table);
            let failure = out.failure.unwrap_or_else(|| msg.clone());
            failures.push(serde_json::json!({
                "family": st.family, "seed": case.seed, "failure": failure,
            }));
            if !args.no_repro {
                let r = repro::Reproducer {
                    case: small,
                    failure,
                };
                written.push(repro::write(&args.repro_dir, &r)?);
            }
        }
    }
    std::panic::set_hook(hook);
    let total_failures: u64 = stats.iter().map(|s| s.failures).sum();
    if args.json {
        let v = serde_json::json!({
            "seed": args.seed,
            "cases": stats.iter().map(|s| s.cases).sum::<u64>(),
            "seconds": elapsed,
            "families": stats,
            "failures": failures,
            "reproducers": written,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print!("{}", format_table(&stats));
        println!(
            "seed {}, {:.1} s, {} threads",
            args.seed,
            elapsed,
            rayon::current_num_threads()
        );
        for f in &failures {
            println!("FAIL {f}");
        }
        for p in &written {
            println!("reproducer written: {}", p.display());
        }
    }
    Ok(if total_failures == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
