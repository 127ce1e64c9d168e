//! Argument groups shared by several subcommands.

use crate::io::{CellDataMode, HexSplit, LoadedMesh, ReadOptions};

/// Which mesh to load.
#[derive(clap::Args, Debug, Clone)]
pub struct MeshArgs {
    /// Mesh file (.off, .vtk, .vtu, PLOT3D xyz .bin) or built-in name (see `docs/formats.md`);
    /// default: the built-in Marschner–Lobb mesh.
    pub mesh: Option<String>,
    /// Scalar array to render (VTK array name, or a PLOT3D quantity such as `density`).
    #[arg(long)]
    pub scalar: Option<String>,
    /// How hexahedra are split into tets.
    #[arg(long, value_enum, default_value_t = HexSplit::Five)]
    pub split: HexSplit,
    /// How cell-centred data becomes a per-vertex scalar.
    #[arg(long, value_enum, default_value_t = CellDataMode::Average)]
    pub cell_data: CellDataMode,
}

/// The built-in default mesh of the main job.
pub const DEFAULT_MESH: &str = "builtin:marschner-lobb";

impl MeshArgs {
    pub fn load(&self) -> anyhow::Result<LoadedMesh> {
        let spec = self.mesh.as_deref().unwrap_or(DEFAULT_MESH);
        crate::io::read_mesh(
            spec,
            &ReadOptions {
                scalar: self.scalar.clone(),
                split: self.split,
                cell_data: self.cell_data,
            },
        )
    }
}
