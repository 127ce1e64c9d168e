//! `ptkit convert IN OUT`: between .off, .vtk and .vtu (any readable input).

use super::common::MeshArgs;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub mesh: MeshArgs,
    /// Output file: .off, .vtk (legacy binary) or .vtu (XML, appended raw). Nothing is
    /// written if reading or writing fails.
    pub output: std::path::PathBuf,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let m = args.mesh.load()?;
    crate::io::write_mesh(&args.output, &m.mesh, &m.scalar_name)?;
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "input": m.source,
                "output": args.output.display().to_string(),
                "vertices": m.mesh.num_vertices(),
                "tets": m.mesh.num_tets(),
                "scalar_name": m.scalar_name,
            })
        );
    } else {
        println!(
            "wrote {} ({} vertices, {} tets, scalar `{}`)",
            args.output.display(),
            m.mesh.num_vertices(),
            m.mesh.num_tets(),
            m.scalar_name
        );
    }
    Ok(ExitCode::SUCCESS)
}
