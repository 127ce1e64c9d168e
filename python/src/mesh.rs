//! The `Mesh` pyclass and its constructors: a mesh read from a file or spec, or
//! assembled from VTK's unstructured-grid arrays by the same code as ptkit's readers.

use crate::errors::{py_err, value_enum, PtkitError};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use ptkit::io::{CellDataMode, DataArray, HexSplit, LoadedMesh, ReadOptions, Unstructured};
use pyo3::prelude::*;
use std::sync::Arc;

/// A validated tetrahedral mesh with one scalar per vertex, as ptkit's readers leave it.
#[pyclass(frozen, module = "ptkit._ptkit", name = "Mesh")]
pub(crate) struct Mesh {
    pub(crate) loaded: Arc<LoadedMesh>,
}

#[pymethods]
impl Mesh {
    /// Vertex positions, (N, 3) float32 (a copy).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f32> = self
            .loaded
            .mesh
            .positions
            .iter()
            .flatten()
            .copied()
            .collect();
        let n = self.loaded.mesh.num_vertices();
        Ok(PyArray1::from_vec(py, flat).reshape([n, 3])?.into_any())
    }
    /// Per-vertex scalars, (N,) float32.
    #[getter]
    fn scalars<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_vec(py, self.loaded.mesh.scalars.clone())
    }
    /// Tets as vertex indices, (M, 4) uint32, positively oriented.
    #[getter]
    fn tets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<u32> = self.loaded.mesh.tets.iter().flatten().copied().collect();
        let m = self.loaded.mesh.num_tets();
        Ok(PyArray1::from_vec(py, flat).reshape([m, 4])?.into_any())
    }
    #[getter]
    fn num_vertices(&self) -> usize {
        self.loaded.mesh.num_vertices()
    }
    #[getter]
    fn num_tets(&self) -> usize {
        self.loaded.mesh.num_tets()
    }
    /// ((xmin, ymin, zmin), (xmax, ymax, zmax)).
    #[getter]
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        self.loaded.mesh.bounds()
    }
    #[getter]
    fn scalar_range(&self) -> (f64, f64) {
        self.loaded.mesh.scalar_range()
    }
    #[getter]
    fn scalar_name(&self) -> String {
        self.loaded.scalar_name.clone()
    }
    #[getter]
    fn source(&self) -> String {
        self.loaded.source.clone()
    }
    /// Tets whose vertex order was flipped to make their volume positive.
    #[getter]
    fn reoriented(&self) -> usize {
        self.loaded.report.reoriented
    }
    /// Tets of zero volume (kept; they contribute nothing).
    #[getter]
    fn zero_volume(&self) -> usize {
        self.loaded.report.zero_volume
    }
    /// Source cells that are not volume cells and were skipped.
    #[getter]
    fn skipped_cells(&self) -> usize {
        self.loaded.skipped_cells
    }
    /// Source cells before splitting.
    #[getter]
    fn source_cells(&self) -> usize {
        self.loaded.source_cells
    }
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.loaded.notes.clone()
    }
    /// Writes the mesh (.off, .vtk or .vtu by extension), as `ptkit convert` does.
    fn write(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let loaded = &self.loaded;
        py.detach(|| ptkit::io::write_mesh(&path, &loaded.mesh, &loaded.scalar_name))
            .map_err(|e| py_err(e.into()))
    }
    fn __repr__(&self) -> String {
        format!(
            "Mesh({} vertices, {} tets, scalar `{}`, from {})",
            self.loaded.mesh.num_vertices(),
            self.loaded.mesh.num_tets(),
            self.loaded.scalar_name,
            self.loaded.source
        )
    }
}

fn read_options(scalar: Option<String>, split: &str, cell_data: &str) -> PyResult<ReadOptions> {
    Ok(ReadOptions {
        scalar,
        split: value_enum::<HexSplit>("split", split)?,
        cell_data: value_enum::<CellDataMode>("cell_data", cell_data)?,
    })
}

/// Reads a mesh file or built-in spec (`builtin:…`, `nasa:…`), as the CLI does.
#[pyfunction]
#[pyo3(signature = (spec, scalar=None, split="five", cell_data="average"))]
pub(crate) fn mesh_read(
    py: Python<'_>,
    spec: String,
    scalar: Option<String>,
    split: &str,
    cell_data: &str,
) -> PyResult<Mesh> {
    let opts = read_options(scalar, split, cell_data)?;
    let loaded = py
        .detach(|| ptkit::io::read_mesh(&spec, &opts))
        .map_err(|e| py_err(e.into()))?;
    Ok(Mesh {
        loaded: Arc::new(loaded),
    })
}

type Arrays<'py> = Vec<(String, PyReadonlyArray2<'py, f64>)>;

fn data_arrays(arrays: Arrays<'_>) -> PyResult<Vec<DataArray>> {
    arrays
        .into_iter()
        .map(|(name, a)| {
            let ncomp = a.shape()[1];
            Ok(DataArray {
                name,
                ncomp,
                values: a.as_array().iter().copied().collect(),
            })
        })
        .collect()
}

/// An unstructured grid in VTK's arrays (points, offsets into the connectivity, cell
/// types, named point and cell arrays of shape (n, components)), split and validated
/// by the same code as ptkit's VTK readers. `what` names the source in messages.
#[pyfunction]
#[pyo3(signature = (what, points, offsets, connectivity, celltypes, point_data, cell_data, scalar=None, split="five", cell_data_mode="average"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn mesh_from_cells<'py>(
    py: Python<'py>,
    what: String,
    points: PyReadonlyArray2<'py, f32>,
    offsets: PyReadonlyArray1<'py, i64>,
    connectivity: PyReadonlyArray1<'py, i64>,
    celltypes: PyReadonlyArray1<'py, u8>,
    point_data: Arrays<'py>,
    cell_data: Arrays<'py>,
    scalar: Option<String>,
    split: &str,
    cell_data_mode: &str,
) -> PyResult<Mesh> {
    let opts = read_options(scalar, split, cell_data_mode)?;
    if points.shape()[1] != 3 {
        return Err(PtkitError::new_err(format!(
            "{what}: points must have shape (N, 3), got {:?}",
            points.shape()
        )));
    }
    let pts: Vec<[f32; 3]> = points
        .as_array()
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect();
    let mut offs = Vec::with_capacity(offsets.len());
    for (c, &o) in offsets.as_array().iter().enumerate() {
        let o = usize::try_from(o)
            .map_err(|_| PtkitError::new_err(format!("{what}: offset {c} is negative ({o})")))?;
        offs.push(o);
    }
    let u = Unstructured {
        points: pts,
        offsets: offs,
        connectivity: connectivity.as_array().to_vec(),
        types: celltypes.as_array().to_vec(),
        point_data: data_arrays(point_data)?,
        cell_data: data_arrays(cell_data)?,
    };
    let loaded = py
        .detach(|| ptkit::io::assemble(&what, u, &opts))
        .map_err(|e| py_err(e.into()))?;
    Ok(Mesh {
        loaded: Arc::new(Mesh::with_source(loaded, &what)),
    })
}

impl Mesh {
    fn with_source(mut loaded: LoadedMesh, what: &str) -> LoadedMesh {
        loaded.source = what.to_string();
        loaded
    }
}
