//! `ptkit integrate`: the oracle's integral of one ray, for looking at it closely.
//!
//! Reads JSON lines `{"segments": [[l, s_front, s_back], ...]}` (front to back) from
//! stdin and prints the composited premultiplied RGBA of each line. A line may carry
//! its own TF (`"tf": {...}`, the ptkit TF JSON of `--tf` files), so that many rays with
//! different TFs share one process and one Ψ table.

use crate::reference::integrate::{Integrator, PsiSource};
use crate::reference::preint::PreIntTable;
use crate::reference::psi::{PsiLookup, PsiTable};
use crate::Method;
use anyhow::Context;
use std::io::{BufRead, Write};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Transfer function: `builtin:NAME` (placed on [0, 1]), a ptkit TF JSON file or a
    /// ParaView preset. Scalars are in the TF's own units. Lines with a `tf` of their
    /// own use that one instead.
    #[arg(long = "tf", value_name = "SPEC", default_value = "builtin:rainbow")]
    pub tf: String,
    /// τ = opacity / D for built-ins and ParaView presets.
    #[arg(long, default_value_t = 1.0, value_name = "D")]
    pub unit_distance: f64,
    /// Integration method (average-colour, average-scalar, partial-pre, pre-integrated,
    /// exact, split-partial-pre: partial pre-integration split at every TF control point
    /// inside a segment, the CPU twin of the GPU's method; with `--psi-table N` it reads
    /// Ψ as the GPU does, without it Ψ is exact and it equals `exact`).
    #[arg(long, default_value = "exact")]
    pub method: Method,
    /// Partial pre-integration (plain or split): read Ψ from an N×N table (bilinear)
    /// instead of the closed forms.
    #[arg(long, value_name = "N")]
    pub psi_table: Option<usize>,
    /// Pre-integration: the table's largest segment length (world units).
    #[arg(long, default_value_t = 1.0)]
    pub preint_l_max: f64,
}

#[derive(serde::Deserialize)]
struct Line {
    segments: Vec<[f64; 3]>,
    /// This ray's own TF (ptkit TF JSON).
    #[serde(default)]
    tf: Option<serde_json::Value>,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let tf = crate::tf_io::load_tf(&args.tf, (0.0, 1.0), args.unit_distance)?;
    let table = match args.psi_table {
        Some(n) if n < 2 => anyhow::bail!("--psi-table {n}: need at least 2 nodes per axis"),
        Some(n) => Some(PsiTable::build(n)),
        None => None,
    };
    let psi = match &table {
        Some(t) => PsiSource::Table(t, PsiLookup::Bilinear),
        None => PsiSource::Exact,
    };
    let preint = (args.method == Method::PreIntegrated)
        .then(|| PreIntTable::build(&tf, 64, 32, args.preint_l_max));
    let integrator = Integrator::new(args.method, psi, preint.as_ref())?;
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    for (n, line) in stdin.lock().lines().enumerate() {
        let line = line.context("reading stdin")?;
        if line.trim().is_empty() {
            continue;
        }
        let parsed: Line = serde_json::from_str(&line).with_context(|| {
            format!(
                "stdin line {}: expected {{\"segments\": [[l, s_front, s_back], ...]}}",
                n + 1
            )
        })?;
        for (i, s) in parsed.segments.iter().enumerate() {
            if !s.iter().all(|v| v.is_finite()) || s[0] < 0.0 {
                anyhow::bail!(
                    "stdin line {}: segment {i}: need finite values and l >= 0, got {s:?}",
                    n + 1
                );
            }
        }
        if parsed.tf.is_some() && args.method == Method::PreIntegrated {
            anyhow::bail!(
                "stdin line {}: a per-line tf needs its own pre-integration table; give \
                 pre-integrated one TF with --tf",
                n + 1
            );
        }
        let own = parsed
            .tf
            .map(|v| {
                crate::tf_io::parse_value(
                    v,
                    None,
                    (0.0, 1.0),
                    args.unit_distance,
                    &format!("stdin line {}: tf", n + 1),
                )
            })
            .transpose()?;
        let rgba = integrator.ray(own.as_ref().unwrap_or(&tf), &parsed.segments);
        writeln!(out, "{}", serde_json::json!({ "rgba": rgba }))?;
    }
    Ok(ExitCode::SUCCESS)
}
