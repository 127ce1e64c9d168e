//! The gates as JSON: `ptkit check`, `fuzz` and `classify` run with an argument vector
//! and `--json`, the document returned as a string.

use crate::errors::py_err;
use ptkit::cli::embed;
use pyo3::prelude::*;

/// `ptkit check ARGS… --json`: the document, as a JSON string.
#[pyfunction]
pub(crate) fn check_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let doc = py.detach(|| embed::check_doc(&argv)).map_err(py_err)?;
    Ok(doc.to_string())
}

/// `ptkit fuzz ARGS… --json`: the document, as a JSON string.
#[pyfunction]
pub(crate) fn fuzz_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let doc = py.detach(|| embed::fuzz_doc(&argv)).map_err(py_err)?;
    Ok(doc.to_string())
}

/// `ptkit classify ARGS… --json`: the document, as a JSON string.
#[pyfunction]
pub(crate) fn classify_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let doc = py.detach(|| embed::classify_doc(&argv)).map_err(py_err)?;
    Ok(doc.to_string())
}
