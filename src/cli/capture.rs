//! `ptkit capture` and `ptkit replay`: one corpus case's GPU work as a bundle, and the
//! bundle run again on any adapter and runtime, gated against the oracle image it
//! carries (`check::capture`).

use crate::check::capture::{self, Capture};
use crate::check::corpus::{self, CorpusKind};
use crate::Method;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct CaptureArgs {
    /// The corpus case, by its name as `ptkit check` prints it (e.g.
    /// `row15-ortho-z`), or a part of it that only one case's name has.
    pub case: String,
    /// The method the case is drawn with.
    #[arg(long, default_value = "partial-pre")]
    pub method: Method,
    /// The bundle's folder.
    #[arg(long, default_value = "ptkit-capture")]
    pub out: PathBuf,
    /// The corpus the case is in.
    #[arg(long, value_enum, default_value_t = CorpusKind::Full)]
    pub corpus: CorpusKind,
    /// Seed of the corpus's random parts (as `ptkit check --seed`).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Image size of the mesh cases (as `ptkit check --size`).
    #[arg(long, value_name = "WxH", default_value = "256x256")]
    pub size: super::common::Size,
    /// Ψ table size per axis.
    #[arg(long, default_value_t = 512)]
    pub psi_size: usize,
    /// TF table texels.
    #[arg(long, default_value_t = 256)]
    pub tf_table_size: usize,
}

#[derive(clap::Args, Debug)]
pub struct ReplayArgs {
    /// A folder `ptkit capture` wrote.
    pub bundle: PathBuf,
    /// Machine-readable output (one JSON object).
    #[arg(long)]
    pub json: bool,
}

pub fn run_capture(args: CaptureArgs) -> anyhow::Result<ExitCode> {
    if !Method::GPU.contains(&args.method) {
        anyhow::bail!(
            "method {} has no GPU implementation; choose from {:?}",
            args.method,
            Method::GPU.map(|m| m.name())
        );
    }
    let cases = corpus::builtin_cases(
        args.corpus,
        None,
        args.seed,
        args.size.width,
        args.size.height,
    )?;
    let case = match cases.iter().find(|c| c.name == args.case) {
        Some(c) => c,
        None => {
            let matching: Vec<&str> = cases
                .iter()
                .filter(|c| c.name.contains(&args.case))
                .map(|c| c.name.as_str())
                .collect();
            match matching.as_slice() {
                [one] => cases.iter().find(|c| c.name == *one).expect("listed"),
                [] => anyhow::bail!(
                    "no case of the {:?} corpus has {:?} in its name (`ptkit check` prints them)",
                    args.corpus,
                    args.case
                ),
                many => anyhow::bail!(
                    "{:?} is in {} case names ({}…): name one",
                    args.case,
                    many.len(),
                    many.iter().take(4).copied().collect::<Vec<_>>().join(", ")
                ),
            }
        }
    };
    let cap = capture::capture_case(case, args.method, args.psi_size, args.tf_table_size)?;
    let manifest = capture::write_bundle(&args.out, &cap)?;
    let l2 = crate::check::l2::compare_images(&cap.gpu, &cap.oracle, &cap.budget);
    println!(
        "captured {} ({}) on {}: {} ops, {} bytes of data; {}x{}; L2 worst {:.3} of its budget ({})",
        manifest.case,
        manifest.method,
        manifest.adapter,
        manifest.ops,
        manifest.files["data.bin"].bytes,
        manifest.width,
        manifest.height,
        l2.worst_ratio,
        if l2.pass() { "pass" } else { "FAIL" }
    );
    println!("bundle: {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

pub fn run_replay(args: ReplayArgs) -> anyhow::Result<ExitCode> {
    let cap: Capture = capture::read_bundle(&args.bundle)?;
    let ctx = crate::gpu::GpuContext::new()?;
    let replay = capture::replay(&ctx, &cap)?;
    let m = &cap.manifest;
    let pass = replay.l2.pass();
    if args.json {
        let doc = serde_json::json!({
            "case": m.case, "method": m.method,
            "captured_on": m.adapter, "replayed_on": ctx.adapter.to_string(),
            "budget_rasterizer": m.rasterizer,
            "ops": m.ops, "seconds": replay.seconds,
            "differing_pixels": replay.differing_pixels,
            "max_difference": replay.max_difference,
            "l2": replay.l2, "pass": pass,
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        println!(
            "replayed {} ({}) on {}: {} ops in {:.2} s (captured on {})",
            m.case, m.method, ctx.adapter, m.ops, replay.seconds, m.adapter
        );
        if replay.differing_pixels == 0 {
            println!("image: bit for bit the captured one");
        } else {
            println!(
                "image: {} of {} pixels differ from the captured one (largest channel difference {:.3e})",
                replay.differing_pixels,
                m.width as usize * m.height as usize,
                replay.max_difference
            );
        }
        println!(
            "L2 against the bundle's oracle image: worst {:.3} of the budget (rasterizer {}), {} of {} covered pixels over it",
            replay.l2.worst_ratio, m.rasterizer, replay.l2.failing_pixels, replay.l2.covered_pixels
        );
        println!("{}", if pass { "PASS" } else { "FAIL" });
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
