//! The `ptkit` command line: one module per subcommand, each with its clap `Args`
//! and a `run` returning the process exit code.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod common;
pub mod embed;

mod adapters;
mod bench;
mod capture;
mod check;
mod classify;
mod compare;
mod convert;
mod fuzz;
mod info;
mod integrate;
mod mutants;
mod render;
mod report;
mod view;

/// Exit code for "no GPU adapter" (DESIGN.md "GPU").
pub const EXIT_NO_ADAPTER: u8 = 2;

#[derive(Parser, Debug)]
#[command(
    name = "ptkit",
    version,
    about = "GPU Projected Tetrahedra volume rendering, checked pixel by pixel against a CPU oracle",
    long_about = "ptkit renders unstructured tetrahedral meshes with the GPU Projected Tetrahedra \
algorithm (Marroquim et al., SIBGRAPI 2006) and checks the GPU pipeline against an f64 CPU oracle. \
Run `ptkit check` with no arguments to gate the built-in shaders against the oracle."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// The GPU adapter to run on: a case-insensitive part of its name, as
    /// `ptkit adapters` lists them (`llvmpipe`, `swiftshader`); wins over
    /// WGPU_ADAPTER_NAME. Naming SwiftShader adds its driver from Debian's chromium
    /// package to the Vulkan loader's.
    #[arg(long, global = true, value_name = "NAME")]
    pub adapter: Option<String>,
    /// Which WebGPU implementation runs the GPU work: wgpu (naga compiles the WGSL) or
    /// Dawn, Chromium's (Tint compiles it; run by node from `dawn/`, set up with `npm
    /// ci --prefix dawn`). With dawn, `--adapter` picks `swiftshader` (the default) or
    /// `gles`; `--adapter dawn:gles` alone picks Dawn too.
    #[arg(long, global = true, value_enum, default_value_t = Runtime::Wgpu)]
    pub runtime: Runtime,
}

/// The WebGPU implementations ptkit runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Runtime {
    Wgpu,
    Dawn,
}

/// The adapter name `--runtime` and `--adapter` together ask for.
fn adapter_name(runtime: Runtime, adapter: Option<&str>) -> Option<String> {
    match (runtime, adapter) {
        (Runtime::Wgpu, a) => a.map(str::to_string),
        (Runtime::Dawn, Some(a)) if a.to_lowercase().starts_with("dawn:") => Some(a.to_string()),
        (Runtime::Dawn, Some(a)) => Some(format!("dawn:{a}")),
        (Runtime::Dawn, None) => Some("dawn:swiftshader".to_string()),
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a mesh to EXR/PNG with the GPU pipeline or the CPU oracle.
    Render(render::Args),
    /// Run the GPU pipeline against the oracle (levels L1 and L2) and gate on tolerances.
    Check(check::Args),
    /// Compare two images: max-abs, RMSE, PSNR, FLIP, difference maps.
    Compare(compare::Args),
    /// Mutation testing of the WGSL: every plausible slip in a shader must fail the gate.
    Mutants(mutants::Args),
    /// Error-metric report of the integration methods on real data.
    Report(report::Args),
    /// Fuzz degenerate tetrahedra through both paths.
    Fuzz(fuzz::Args),
    /// Print the 81-row classification table, or classify one projected tet.
    Classify(classify::Args),
    /// Integrate ray segments read as JSON lines from stdin.
    Integrate(integrate::Args),
    /// Describe a mesh: counts, bounds, scalar range, volumes, GPU memory.
    Info(info::Args),
    /// Convert a mesh between formats (.off, .vtk, .vtu).
    Convert(convert::Args),
    /// Benchmark the pipeline stages on a mesh.
    Bench(bench::Args),
    /// Interactive viewer: orbit, TF editor, the oracle's error maps one key away.
    View(view::Args),
    /// List the GPU adapters found, with the rasterizer properties the gate uses.
    Adapters(adapters::Args),
    /// Save one corpus case's GPU work, with the oracle's image and budget, as a
    /// bundle a bug report can carry (`ptkit replay` runs it).
    Capture(capture::CaptureArgs),
    /// Run a `ptkit capture` bundle on this adapter and gate its image.
    Replay(capture::ReplayArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    crate::gpu::adapters::choose(adapter_name(cli.runtime, cli.adapter.as_deref()).as_deref());
    let result = match cli.command {
        Command::Render(a) => render::run(a),
        Command::Check(a) => check::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Mutants(a) => mutants::run(a),
        Command::Report(a) => report::run(a),
        Command::Fuzz(a) => fuzz::run(a),
        Command::Classify(a) => classify::run(a),
        Command::Integrate(a) => integrate::run(a),
        Command::Info(a) => info::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Bench(a) => bench::run(a),
        Command::View(a) => view::run(a),
        Command::Adapters(a) => adapters::run(a),
        Command::Capture(a) => capture::run_capture(a),
        Command::Replay(a) => capture::run_replay(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            if no_device(&e) {
                ExitCode::from(EXIT_NO_ADAPTER)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// The library's typed errors reach the CLI inside anyhow (`?`); these two look
/// through them (`downcast_ref` sees the outermost type only, and the typed errors wrap
/// [`crate::gpu::NoAdapter`] `transparent`ly, which hides it from `chain()` too).
///
/// No GPU adapter: the CLI's exit code 2, the Python module's `NoAdapterError`.
pub fn no_adapter(e: &anyhow::Error) -> bool {
    e.downcast_ref::<crate::gpu::NoAdapter>().is_some()
        || e.downcast_ref::<crate::gpu::GpuError>()
            .is_some_and(|e| e.no_adapter().is_some())
        || e.downcast_ref::<crate::check::CheckError>()
            .is_some_and(|e| e.no_adapter().is_some())
        || e.downcast_ref::<crate::fuzz::FuzzError>()
            .is_some_and(|e| e.no_adapter().is_some())
}

/// No GPU adapter or no window: the CLI's exit code 2.
pub fn no_device(e: &anyhow::Error) -> bool {
    no_adapter(e)
        || e.downcast_ref::<crate::view::NoDisplay>().is_some()
        || e.downcast_ref::<crate::view::ViewError>()
            .is_some_and(crate::view::ViewError::no_device)
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub(crate) fn progress_bar(what: &str, len: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(what.to_string());
    bar
}
