//! `ptkit._ptkit`: the extension module under the Python package `ptkit`
//! (`python/ptkit/__init__.py`). Every function here is a thin conversion between numpy
//! arrays or Python values and the `ptkit` library calls the CLI makes; the GIL is
//! released while Rust works, and errors become `ptkit.PtkitError` with the CLI's
//! message (`NoAdapterError` where the CLI would exit with code 2).
//!
//! One module per job: `errors` (the exception types and the error mapping), `mesh`,
//! `tf` and `camera` (a pyclass each, with its constructors), `render`, `compare` and
//! `gates` (check, fuzz and classify as JSON). This file registers them.

mod camera;
mod compare;
mod errors;
mod gates;
mod mesh;
mod render;
mod tf;

use errors::{NoAdapterError, PtkitError};
use pyo3::prelude::*;

#[pymodule]
fn _ptkit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // As the CLI does first thing: no false `error: XDG_RUNTIME_DIR …` line from Mesa's
    // device-select layer when a GPU adapter is first enumerated.
    ptkit::gpu::headless::quiet_wayland_probe();
    let py = m.py();
    m.add("PtkitError", py.get_type::<PtkitError>())?;
    m.add("NoAdapterError", py.get_type::<NoAdapterError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<mesh::Mesh>()?;
    m.add_class::<tf::Tf>()?;
    m.add_class::<camera::Camera>()?;
    m.add_function(wrap_pyfunction!(mesh::mesh_read, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::mesh_from_cells, m)?)?;
    m.add_function(wrap_pyfunction!(tf::tf_load, m)?)?;
    m.add_function(wrap_pyfunction!(tf::tf_parse, m)?)?;
    m.add_function(wrap_pyfunction!(camera::camera_fit, m)?)?;
    m.add_function(wrap_pyfunction!(camera::camera_look_at, m)?)?;
    m.add_function(wrap_pyfunction!(camera::camera_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(camera::camera_from_vtk, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(gates::check_json, m)?)?;
    m.add_function(wrap_pyfunction!(gates::fuzz_json, m)?)?;
    m.add_function(wrap_pyfunction!(gates::classify_json, m)?)?;
    m.add_function(wrap_pyfunction!(render::methods, m)?)?;
    Ok(())
}
