//! `ptkit adapters`: every GPU adapter wgpu finds (SwiftShader's driver included where
//! Debian's chromium package has it), each with the rasterizer properties the L2 budget
//! takes from it (`gpu::coverage_probe`) and where each came from.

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
            .and_then(|ctx| Ok((ctx.target_format, probe_rasterizer(&ctx)?)));
        match opened {
            Ok((format, probe)) => {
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

/// Every adapter found, SwiftShader's driver added; an error when there is none.
pub(super) fn found_adapters() -> anyhow::Result<Vec<crate::gpu::AdapterSummary>> {
    adapters::add_known_drivers();
    let found = adapters::enumerate();
    if found.is_empty() {
        return Err(crate::gpu::NoAdapter {
            detail: "the Vulkan loader found no driver".to_string(),
        }
        .into());
    }
    Ok(found)
}
