//! Each mutant through the gate: the unmutated shaders' baseline (which sets the
//! timeouts), then every mutant's stages in child `ptkit check` processes (so a mutant
//! that hangs the device is a timeout, not a hung run), a few at once.

use super::equivalent::{listed, Equivalent};
use super::error::MutantsError;
use super::mutant::Mutant;
use super::shader_files::{source, write_dir};
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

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

/// What a run gates and how: the executable whose `check` runs, the base shaders, the
/// corpora in order with each one's timeout, the classification, and how many mutants
/// at once.
pub struct Plan<'a> {
    pub exe: &'a Path,
    pub base: &'a [(&'static str, String)],
    pub stages: &'a [&'static str],
    pub timeouts: &'a [Duration],
    pub classification: &'a [Equivalent],
    /// Run the listed equivalents through every stage (else the first two).
    pub recheck_equivalents: bool,
    pub jobs: usize,
}

/// Gates the mutants `valid[id]` for each `id` in `order`, `plan.jobs` at once: one
/// line per finished mutant to `progress_log` as it finishes (so a long run can be
/// watched and a killed one keeps what it found), `on_done` told of each; the outcomes
/// by id.
pub fn run_mutants(
    plan: &Plan<'_>,
    valid: &[Mutant],
    order: &[usize],
    progress_log: std::fs::File,
    on_done: &(dyn Fn(&Outcome) + Sync),
) -> Vec<Outcome> {
    let progress_log = Mutex::new(progress_log);
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..plan.jobs.max(1) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&id) = order.get(k) else { break };
                let m = &valid[id];
                let stages = if listed(plan.classification, plan.base, m).is_some()
                    && !plan.recheck_equivalents
                {
                    &plan.stages[..plan.stages.len().min(2)]
                } else {
                    plan.stages
                };
                let mut outcome = gate(plan.exe, plan.base, id, m, stages, plan.timeouts);
                classify(&mut outcome, plan.classification, plan.base);
                if let Ok(line) = serde_json::to_string(&outcome) {
                    let mut f = progress_log.lock().expect("no poisoned lock");
                    let _ = writeln!(f, "{line}");
                }
                on_done(&outcome);
                results.lock().expect("no poisoned lock").push(outcome);
            });
        }
    });
    let mut results = results.into_inner().expect("no poisoned lock");
    results.sort_by_key(|o| o.id);
    results
}

/// Runs the unmutated shaders through every stage, once: each must pass (else no
/// mutant's verdict means anything), and what each took sets its timeout.
pub fn baseline(
    exe: &Path,
    timeout_floor: u64,
    jobs: usize,
    base: &[(&'static str, String)],
    stages: &[&'static str],
) -> Result<Vec<Duration>, MutantsError> {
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
            GateRun::Report { first_failure, .. } => {
                return Err(MutantsError::BaselineFails {
                    stage,
                    failure: first_failure.unwrap_or_default(),
                })
            }
            GateRun::NoReport(why) => return Err(MutantsError::BaselineNoReport { stage, why }),
            GateRun::Timeout => return Err(MutantsError::BaselineTimeout { stage }),
        }
        let floor = Duration::from_secs(timeout_floor);
        let timeout = floor.max(took * (3 * jobs.max(1) as u32));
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
pub fn gate(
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

/// Applies the equivalence classification to a finished outcome: a listed survivor is
/// equivalent; a listed mutant the gate kills keeps its verdict and is reported, since
/// its classification no longer holds.
pub fn classify(
    outcome: &mut Outcome,
    classification: &[Equivalent],
    base: &[(&'static str, String)],
) {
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
