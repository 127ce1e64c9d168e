//! `ptkit mutants`: proves the gate's power the way cargo-mutants proves a test suite's.
//! Every valid mutant of every shader runs `ptkit check` in a child process (so a mutant
//! that hangs the device is a timeout, not a hung run): the sample corpus first, the
//! quick corpus on its survivors, then (without `--quick`) the full corpus on theirs.

use crate::gpu::shaders::{built_in_file, ShaderSet, FILES};
use crate::mutants::{candidates, parse_equivalent, Equivalent, Mutant, EQUIVALENT_JSON};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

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
    /// Every valid mutant instead of a sample (the built-in catalogue's 1,106 took 31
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

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Killed,
    Survived,
    /// Survived, and classified as equivalent in `mutants-equivalent.json`.
    Equivalent,
    Invalid,
    Timeout,
}

#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    pub id: usize,
    #[serde(flatten)]
    pub mutant: Mutant,
    pub status: Status,
    /// The corpus that killed it (or the last one it survived).
    pub stage: &'static str,
    /// How close the gate came: the worst L2 error/budget and L1 error/tolerance.
    pub worst_ratio: f64,
    /// The first failing check, for killed mutants.
    pub killed_by: Option<String>,
    pub diff: String,
    pub seconds: f64,
    /// Why the classification calls it equivalent (when it lists it).
    pub equivalent: Option<String>,
}

/// The six WGSL files the mutants start from: `--shaders DIR`'s where it has them, else
/// the built-in ones.
fn base_shaders(args: &Args) -> anyhow::Result<Vec<(&'static str, String)>> {
    Ok(match &args.shaders {
        Some(dir) => {
            ShaderSet::from_dir(dir)?;
            FILES
                .iter()
                .map(|f| {
                    let p = dir.join(f);
                    Ok((
                        *f,
                        if p.exists() {
                            std::fs::read_to_string(&p)?
                        } else {
                            built_in_file(f).expect("known").to_string()
                        },
                    ))
                })
                .collect::<anyhow::Result<Vec<_>>>()?
        }
        None => FILES
            .iter()
            .map(|f| (*f, built_in_file(f).expect("known").to_string()))
            .collect(),
    })
}

/// The equivalence classification: DIR's own when it has one (its shaders are not the
/// built-in ones), else the built-in.
fn load_classification(args: &Args) -> anyhow::Result<Vec<Equivalent>> {
    Ok(
        match args
            .shaders
            .as_ref()
            .map(|d| d.join("mutants-equivalent.json"))
            .filter(|p| p.exists())
        {
            Some(p) => parse_equivalent(&std::fs::read_to_string(&p)?)
                .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?,
            None => parse_equivalent(EQUIVALENT_JSON).expect("the built-in classification parses"),
        },
    )
}

/// The catalogue of the wanted files, split by naga into valid and invalid mutants.
fn catalogue(
    base: &[(&'static str, String)],
    wanted: &dyn Fn(&str) -> bool,
) -> (Vec<Mutant>, Vec<Mutant>) {
    let mut valid = Vec::new();
    let mut invalid = Vec::new();
    for (file, src) in base {
        if !wanted(file) {
            continue;
        }
        for m in candidates(file, src) {
            let set = shader_set(base, &m);
            if set.validate().is_ok() {
                valid.push(m);
            } else {
                invalid.push(m);
            }
        }
    }
    (valid, invalid)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let base = base_shaders(&args)?;
    let classification = load_classification(&args)?;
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
    let timeouts = baseline(&exe, &args, &base, stages)?;
    // One line per finished mutant as it finishes, so a long run can be watched and a
    // killed one keeps what it found.
    let progress_log = Mutex::new(std::fs::File::create(args.out.join("mutants.jsonl"))?);
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    let bar = super::progress_bar("mutants", order.len() as u64);
    std::thread::scope(|scope| {
        for _ in 0..args.jobs.max(1) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&id) = order.get(k) else { break };
                let m = &valid[id];
                let stages =
                    if listed(&classification, &base, m).is_some() && !args.recheck_equivalents {
                        &stages[..stages.len().min(2)]
                    } else {
                        stages
                    };
                let mut outcome = gate(&exe, &base, id, m, stages, &timeouts);
                classify(&mut outcome, &classification, &base);
                if let Ok(line) = serde_json::to_string(&outcome) {
                    let mut f = progress_log.lock().expect("no poisoned lock");
                    let _ = writeln!(f, "{line}");
                }
                bar.set_message(format!("#{id} {:?}", outcome.status));
                bar.inc(1);
                results.lock().expect("no poisoned lock").push(outcome);
            });
        }
    });
    bar.finish_and_clear();
    let mut results = results.into_inner().expect("no poisoned lock");
    results.sort_by_key(|o| o.id);
    let seconds = start.elapsed().as_secs_f64();
    print_table(&results, invalid.len(), seconds);
    let doc = serde_json::json!({
        "seconds": seconds,
        "catalogue": { "valid": valid.len(), "invalid": invalid.len() },
        "run": results.len(),
        "quick": args.quick,
        "seed": args.seed,
        "mutants": results,
    });
    std::fs::write(
        args.out.join("mutants.json"),
        serde_json::to_string_pretty(&doc)?,
    )?;
    println!("report: {}", args.out.join("mutants.json").display());
    Ok(ExitCode::SUCCESS)
}

/// The unmutated text of shader `file`.
fn source<'b>(base: &'b [(&'static str, String)], file: &str) -> &'b str {
    &base
        .iter()
        .find(|(f, _)| *f == file)
        .expect("a base shader")
        .1
}

/// The `mutants-equivalent.json` entry that lists mutant `m`, if one does.
fn listed<'c>(
    classification: &'c [Equivalent],
    base: &[(&'static str, String)],
    m: &Mutant,
) -> Option<&'c Equivalent> {
    let src = source(base, m.file);
    classification.iter().find(|e| e.matches(m, src))
}

/// Applies the equivalence classification to a finished outcome: a listed survivor is
/// equivalent; a listed mutant the gate kills keeps its verdict and is reported, since
/// its classification no longer holds.
fn classify(outcome: &mut Outcome, classification: &[Equivalent], base: &[(&'static str, String)]) {
    let Some(entry) = listed(classification, base, &outcome.mutant) else {
        return;
    };
    outcome.equivalent = Some(entry.reason.clone());
    match outcome.status {
        Status::Survived => outcome.status = Status::Equivalent,
        Status::Killed | Status::Timeout => eprintln!(
            "note: #{} is classified as equivalent but the gate killed it ({}); \
             remove it from mutants-equivalent.json:\n{}",
            outcome.id,
            outcome.killed_by.as_deref().unwrap_or("timeout"),
            outcome.diff
        ),
        Status::Invalid | Status::Equivalent => {}
    }
}

/// The shader set with mutant `m` applied to its file.
fn shader_set(base: &[(&'static str, String)], m: &Mutant) -> ShaderSet {
    let mut files: Vec<(&str, String)> = base.iter().map(|(f, s)| (*f, s.clone())).collect();
    for (f, s) in files.iter_mut() {
        if *f == m.file {
            *s = m.apply(s);
        }
    }
    let get = |name: &str| {
        files
            .iter()
            .find(|(f, _)| *f == name)
            .expect("file")
            .1
            .clone()
    };
    ShaderSet {
        pass1: format!("{}\n{}", get("common.wgsl"), get("pass1_classify.wgsl")),
        pass2: format!("{}\n{}", get("common.wgsl"), get("pass2_raster.wgsl")),
        compact: get("pass2_compact.wgsl"),
        centroid_keys: get("centroid_keys.wgsl"),
        radix_sort: get("radix_sort.wgsl"),
    }
}

fn write_dir(dir: &Path, base: &[(&'static str, String)], m: &Mutant) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for (f, s) in base {
        let text = if *f == m.file { m.apply(s) } else { s.clone() };
        std::fs::write(dir.join(f), text)?;
    }
    Ok(())
}

/// Runs the unmutated shaders through every stage, once: each must pass (else no
/// mutant's verdict means anything), and what each took sets its timeout.
fn baseline(
    exe: &Path,
    args: &Args,
    base: &[(&'static str, String)],
    stages: &[&'static str],
) -> anyhow::Result<Vec<Duration>> {
    let dir = std::env::temp_dir().join(format!("ptkit-mutant-{}-base", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    for (f, s) in base {
        std::fs::write(dir.join(f), s)?;
    }
    let mut timeouts = Vec::new();
    for (i, &stage) in stages.iter().enumerate() {
        let t = Instant::now();
        let run = run_check(exe, &dir, stages, i, Duration::from_secs(3600));
        let took = t.elapsed();
        match run {
            GateRun::Report { pass: true, .. } => {}
            GateRun::Report { first_failure, .. } => anyhow::bail!(
                "the unmutated shaders fail the {stage} corpus ({}): the gate itself fails, so no mutant's verdict would mean anything",
                first_failure.unwrap_or_default()
            ),
            GateRun::NoReport(why) => {
                anyhow::bail!("the unmutated shaders give no {stage} report: {why}")
            }
            GateRun::Timeout => anyhow::bail!("the unmutated shaders' {stage} run took over an hour"),
        }
        let floor = Duration::from_secs(args.timeout);
        let timeout = floor.max(took * (3 * args.jobs.max(1) as u32));
        eprintln!(
            "unmutated shaders: {stage} corpus passes in {:.1} s; mutants' timeout there {:.0} s",
            took.as_secs_f64(),
            timeout.as_secs_f64()
        );
        timeouts.push(timeout);
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(timeouts)
}

/// Runs the gate's stages on mutant `m` until one fails it; `timeouts[i]` bounds
/// stage i.
fn gate(
    exe: &Path,
    base: &[(&'static str, String)],
    id: usize,
    m: &Mutant,
    stages: &[&'static str],
    timeouts: &[Duration],
) -> Outcome {
    let src = source(base, m.file);
    let dir = std::env::temp_dir().join(format!("ptkit-mutant-{}-{id}", std::process::id()));
    let start = Instant::now();
    let mut outcome = Outcome {
        id,
        mutant: m.clone(),
        status: Status::Survived,
        stage: stages[0],
        worst_ratio: 0.0,
        killed_by: None,
        diff: m.diff(src),
        seconds: 0.0,
        equivalent: None,
    };
    if let Err(e) = write_dir(&dir, base, m) {
        outcome.status = Status::Invalid;
        outcome.killed_by = Some(format!("cannot write {}: {e}", dir.display()));
        return outcome;
    }
    for (i, (&stage, &timeout)) in stages.iter().zip(timeouts).enumerate() {
        outcome.stage = stage;
        match run_check(exe, &dir, stages, i, timeout) {
            GateRun::Timeout => {
                outcome.status = Status::Timeout;
                break;
            }
            GateRun::NoReport(why) => {
                // The device refused the pipelines (a mutant naga accepts but wgpu's
                // validation does not), or the run broke: not a gate verdict.
                outcome.status = Status::Invalid;
                outcome.killed_by = Some(why);
                break;
            }
            GateRun::Report {
                pass,
                worst,
                first_failure,
            } => {
                outcome.worst_ratio = outcome.worst_ratio.max(worst);
                if !pass {
                    outcome.status = Status::Killed;
                    outcome.killed_by = first_failure;
                    break;
                }
            }
        }
    }
    outcome.seconds = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    outcome
}

enum GateRun {
    Report {
        pass: bool,
        worst: f64,
        first_failure: Option<String>,
    },
    NoReport(String),
    Timeout,
}

/// Stage `i` of the gate in a child `ptkit check`: the cases of corpus `stages[i]`,
/// less those of the previous stage's corpus (which the mutant already passed).
fn run_check(exe: &Path, dir: &Path, stages: &[&str], i: usize, timeout: Duration) -> GateRun {
    let corpus = stages[i];
    let out = dir.join(format!("out-{corpus}"));
    let mut cmd = Command::new(exe);
    cmd.args([
        "check",
        "--json",
        "--fail-fast",
        "--corpus",
        corpus,
        "--shaders",
    ])
    .arg(dir);
    if let Some(previous) = i.checked_sub(1).map(|j| stages[j]) {
        cmd.args(["--skip-corpus", previous]);
    }
    if let Some(adapter) = crate::gpu::adapters::wanted() {
        cmd.args(["--adapter", &adapter]);
    }
    let child = cmd
        .arg("--out")
        .arg(&out)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => return GateRun::NoReport(format!("cannot start {}: {e}", exe.display())),
    };
    // Read the pipes on threads so a full pipe cannot stall the child.
    let mut stdout = child.stdout.take().expect("piped");
    let mut stderr = child.stderr.take().expect("piped");
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut stdout, &mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut s);
        s
    });
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(_)) => break,
            Ok(None) if start.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                return GateRun::Timeout;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => return GateRun::NoReport(e.to_string()),
        }
    }
    let stdout = t_out.join().unwrap_or_default();
    let stderr = t_err.join().unwrap_or_default();
    let Ok(doc) = serde_json::from_str::<serde_json::Value>(&stdout) else {
        let last = stderr
            .lines()
            .rfind(|l| !l.contains("XDG_RUNTIME_DIR"))
            .unwrap_or("")
            .to_string();
        return GateRun::NoReport(last);
    };
    let results = doc["results"].as_array().cloned().unwrap_or_default();
    let worst = results
        .iter()
        .map(|r| {
            let w = r["worst"].as_f64().unwrap_or(f64::INFINITY);
            let t = r["tolerance"].as_f64().unwrap_or(1.0);
            if r["worst"].is_null() {
                f64::INFINITY
            } else {
                w / t
            }
        })
        .fold(0.0, f64::max);
    let first_failure = results.iter().find(|r| r["pass"] == false).map(|r| {
        format!(
            "{} {} {}",
            r["case"].as_str().unwrap_or("?"),
            r["level"].as_str().unwrap_or("?"),
            r["method"].as_str().unwrap_or("-")
        )
    });
    GateRun::Report {
        pass: doc["pass"] == true,
        worst,
        first_failure,
    }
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
