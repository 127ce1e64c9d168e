//! What every reader returns and the options it takes (a leaf of `io`: the readers and
//! the built-in meshes use it, the dispatch in `io` re-exports it).

use super::error::{MeshIoError, Result};
use ptkit_reference::{TetMesh, ValidationReport};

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
    /// Cells of the file that are not volume cells (vertices, lines, triangles, …)
    /// and were skipped.
    pub skipped_cells: usize,
    /// Cells of the file before splitting (tets, hexes, … ; skipped ones included).
    pub source_cells: usize,
    /// Remarks on what the reader did (blanked points, trailing bytes, …).
    pub notes: Vec<String>,
}

/// Validates and wraps; `what` names the source in errors.
pub(crate) fn finish(
    what: &str,
    positions: Vec<[f32; 3]>,
    scalars: Vec<f32>,
    tets: Vec<[u32; 4]>,
    scalar_name: String,
) -> Result<LoadedMesh> {
    let source_cells = tets.len();
    let (mesh, report) =
        TetMesh::new(positions, scalars, tets).map_err(|cause| MeshIoError::Mesh {
            what: what.to_string(),
            cause,
        })?;
    Ok(LoadedMesh {
        mesh,
        report,
        scalar_name,
        source: what.to_string(),
        skipped_cells: 0,
        source_cells,
        notes: Vec::new(),
    })
}
