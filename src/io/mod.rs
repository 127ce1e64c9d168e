//! Mesh readers and writers. (API fixed by the skeleton; bodies to be written.)

use ptkit_reference::{TetMesh, ValidationReport};
use std::path::Path;

/// How a hexahedron (PLOT3D cell, VTK hexahedron/voxel) becomes tets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum HexSplit {
    /// 5 tets, alternating by cell parity so that faces conform.
    #[default]
    Five,
    /// 6 tets around a main diagonal.
    Six,
}

/// What to do with cell-centred data.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum CellDataMode {
    /// Average each cell value to the points it touches (volume-weighted).
    #[default]
    Average,
    /// Keep one constant value per cell (vertices are duplicated per cell).
    PerCell,
}

#[derive(Clone, Debug, Default)]
pub struct ReadOptions {
    /// Name of the scalar array (or PLOT3D quantity); `None` takes the first.
    pub scalar: Option<String>,
    pub split: HexSplit,
    pub cell_data: CellDataMode,
}

/// A mesh as read, with what validation found and where it came from.
#[derive(Clone, Debug)]
pub struct LoadedMesh {
    pub mesh: TetMesh,
    pub report: ValidationReport,
    /// The scalar array used.
    pub scalar_name: String,
    /// A human-readable description of the source (path or built-in name).
    pub source: String,
}

/// Reads a mesh from a spec: a file path (format from extension/content) or a
/// built-in name. See `docs/formats.md`.
pub fn read_mesh(spec: &str, opts: &ReadOptions) -> anyhow::Result<LoadedMesh> {
    let _ = (spec, opts);
    anyhow::bail!("mesh reading is not yet implemented")
}

/// Writes a mesh; the format follows the extension (.off, .vtk, .vtu).
pub fn write_mesh(path: &Path, mesh: &TetMesh, scalar_name: &str) -> anyhow::Result<()> {
    let _ = (path, mesh, scalar_name);
    anyhow::bail!("mesh writing is not yet implemented")
}
