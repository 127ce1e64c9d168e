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
    /// Default: a fresh seed each run, printed first, so that any run can be replayed.
    #[arg(long)]
    pub seed: Option<u64>,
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

/// What one fuzz run found: the JSON document of `--json` and what the table prints.
struct Outcome {
    doc: serde_json::Value,
    seed: u64,
    stats: Vec<FamilyStats>,
    gpu_stats: Vec<FamilyStats>,
    elapsed: f64,
    gpu_elapsed: f64,
    adapter: String,
    failures: Vec<serde_json::Value>,
    written: Vec<PathBuf>,
}

/// The document `ptkit fuzz --json` prints, for library callers.
pub fn run_doc(args: Args) -> anyhow::Result<serde_json::Value> {
    Ok(execute(&args)?.doc)
}

pub fn run(mut args: Args) -> anyhow::Result<ExitCode> {
    // The seed first, on stderr (so also beside `--json`'s stdout), so that a run cut
    // short can still be replayed; the Python package's `fuzz` (`run_doc`) prints
    // nothing.
    let seed = *args.seed.get_or_insert_with(rand::random);
    eprintln!("fuzz seed {seed} (replay with --seed {seed})");
    let Outcome {
        doc,
        seed,
        stats,
        gpu_stats,
        elapsed,
        gpu_elapsed,
        adapter,
        failures,
        written,
    } = execute(&args)?;
    let total_failures: u64 = stats.iter().chain(&gpu_stats).map(|s| s.failures).sum();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print!("{}", format_table(&stats));
        for st in &stats {
            if !st.failure_kinds.is_empty() {
                println!(
                    "  {} failures by kind@magnitude: {:?}",
                    st.family, st.failure_kinds
                );
            }
        }
        println!(
            "oracle + table path: seed {seed}, {:.1} s, {} threads",
            elapsed,
            rayon::current_num_threads()
        );
        if args.gpu {
            println!("\nGPU ({adapter}):");
            print!("{}", format_table(&gpu_stats));
            for st in &gpu_stats {
                if !st.failure_kinds.is_empty() {
                    println!(
                        "  {} failures by kind@magnitude: {:?}",
                        st.family, st.failure_kinds
                    );
                }
            }
            println!("{gpu_elapsed:.1} s on the GPU path");
        }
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

fn execute(args: &Args) -> anyhow::Result<Outcome> {
    let families = if args.family.is_empty() {
        Family::ALL.to_vec()
    } else {
        args.family.clone()
    };
    let seed = args.seed.unwrap_or_else(rand::random);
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
        stats.push(run_family(family, n, seed, &|k| bar.inc(k)));
    }
    let elapsed = start.elapsed().as_secs_f64();
    let mut gpu_stats: Vec<FamilyStats> = Vec::new();
    let mut gpu_elapsed = 0.0;
    let mut adapter = String::new();
    if args.gpu {
        let ctx = crate::gpu::GpuContext::new()?;
        adapter = ctx.adapter.to_string();
        bar.set_position(0);
        let t = std::time::Instant::now();
        for (&family, &n) in families.iter().zip(&counts) {
            bar.set_message(format!("GPU {}", family.name()));
            gpu_stats.push(crate::fuzz::gpu::run_family(&ctx, family, n, seed, &|k| {
                bar.inc(k)
            })?);
        }
        gpu_elapsed = t.elapsed().as_secs_f64();
    }
    bar.finish_and_clear();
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
    // GPU failures are written as found (shrinking replays the CPU paths only).
    for st in &gpu_stats {
        for (case, msg) in &st.failing {
            failures.push(serde_json::json!({
                "path": "gpu", "family": st.family, "seed": case.seed, "failure": msg,
            }));
            if !args.no_repro {
                let r = repro::Reproducer {
                    case: case.clone(),
                    failure: msg.clone(),
                };
                written.push(repro::write(&args.repro_dir.join("gpu"), &r)?);
            }
        }
    }
    std::panic::set_hook(hook);
    let doc = serde_json::json!({
        "seed": seed,
        "cases": stats.iter().map(|s| s.cases).sum::<u64>(),
        "seconds": elapsed,
        "families": stats,
        "gpu": if args.gpu { serde_json::json!({
            "adapter": adapter, "seconds": gpu_elapsed, "families": gpu_stats,
        }) } else { serde_json::Value::Null },
        "failures": failures,
        "reproducers": written,
    });
    Ok(Outcome {
        doc,
        seed,
        stats,
        gpu_stats,
        elapsed,
        gpu_elapsed,
        adapter,
        failures,
        written,
    })
}
