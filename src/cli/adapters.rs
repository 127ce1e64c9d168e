//! `ptkit adapters`: every GPU adapter wgpu finds (SwiftShader's driver included where
//! Debian's chromium package has it) and Dawn's two (`dawn:swiftshader`, `dawn:gles`),
//! each with the rasterizer properties the L2 budget
//! takes from it (`gpu::coverage_probe`) and where each came from.

use crate::gpu::api::dawn::{self, DawnAdapter};
use crate::gpu::coverage_probe::probe_rasterizer;
use crate::gpu::{adapters, GpuContext};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Machine-readable output (one JSON array).
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let found = found_adapters()?;
    let mut doc = Vec::new();
    for summary in &found {
        adapters::choose(Some(&summary.name));
        let opened = GpuContext::new()
            .map_err(anyhow::Error::from)
            .and_then(|ctx| {
                Ok((
                    ctx.adapter.clone(),
                    ctx.target_format,
                    probe_rasterizer(&ctx)?,
                ))
            });
        match opened {
            // The opened device's own summary (a Dawn adapter's says its driver).
            Ok((summary, format, probe)) => {
                if !args.json {
                    println!("{summary}");
                    println!("  target format: {format:?}");
                    for line in probe.describe() {
                        println!("  {line}");
                    }
                }
                doc.push(serde_json::json!({
                    "adapter": summary, "target_format": format!("{format:?}"), "probe": probe,
                }));
            }
            Err(e) => {
                if !args.json {
                    println!("{summary}\n  not usable: {e:#}");
                }
                doc.push(serde_json::json!({ "adapter": summary, "error": format!("{e:#}") }));
            }
        }
    }
    adapters::choose(None);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
    }
    Ok(ExitCode::SUCCESS)
}

/// Every adapter found, SwiftShader's driver added, then Dawn's adapters where node
/// and Dawn's binding are installed (a note on stderr says why not, and
/// `PTKIT_REQUIRE_DAWN=1` makes their absence an error); an error when there is none.
pub(super) fn found_adapters() -> anyhow::Result<Vec<crate::gpu::AdapterSummary>> {
    adapters::add_known_drivers();
    let mut found = adapters::enumerate();
    match dawn::missing() {
        None => found.extend(DawnAdapter::ALL.map(dawn::listed)),
        Some(why) if std::env::var_os("PTKIT_REQUIRE_DAWN").is_some_and(|v| v == "1") => {
            anyhow::bail!("PTKIT_REQUIRE_DAWN=1: {why}")
        }
        Some(why) => eprintln!("note: no Dawn adapters: {why}"),
    }
    if found.is_empty() {
        return Err(crate::gpu::NoAdapter {
            detail: "the Vulkan loader found no driver".to_string(),
        }
        .into());
    }
    Ok(found)
}
