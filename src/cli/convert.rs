//! `ptkit convert IN OUT`: between .off, .vtk and .vtu (any readable input).

use super::common::MeshArgs;
use crate::io::{CellDataMode, HexSplit};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input mesh: a file (.off, .vtk, .vtu, PLOT3D xyz .bin) or a built-in spec
    /// (see docs/formats.md).
    pub input: String,
    /// Output file: .off, .vtk (legacy binary) or .vtu (XML, appended raw). Nothing is
    /// written if reading or writing fails.
    pub output: std::path::PathBuf,
    /// Scalar array to keep (VTK array name, or a PLOT3D quantity such as `density`).
    #[arg(long)]
    pub scalar: Option<String>,
    /// How hexahedra are split into tets.
    #[arg(long, value_enum, default_value_t = HexSplit::Five)]
    pub split: HexSplit,
    /// How cell-centred data becomes a per-vertex scalar.
    #[arg(long, value_enum, default_value_t = CellDataMode::Average)]
    pub cell_data: CellDataMode,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let m = MeshArgs {
        mesh: Some(args.input.clone()),
        scalar: args.scalar.clone(),
        split: args.split,
        cell_data: args.cell_data,
    }
    .load()?;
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
