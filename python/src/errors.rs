//! The exception types of `ptkit._ptkit` and the mapping of library errors onto them:
//! the message is the CLI's, the type says whether a GPU adapter was missing.

use pyo3::exceptions::PyException;
use pyo3::prelude::*;

pyo3::create_exception!(
    _ptkit,
    PtkitError,
    PyException,
    "An error from ptkit; the message is the one the CLI prints."
);
pyo3::create_exception!(
    _ptkit,
    NoAdapterError,
    PtkitError,
    "No GPU adapter (the CLI's exit code 2); the message says how to get one."
);

/// The CLI's `error: {e:#}` message, as the exception that fits it.
pub(crate) fn py_err(e: anyhow::Error) -> PyErr {
    let msg = format!("{e:#}");
    if ptkit::cli::no_adapter(&e) {
        NoAdapterError::new_err(msg)
    } else {
        PtkitError::new_err(msg)
    }
}

/// A string argument as one of the CLI's value names for `T` (clap's `ValueEnum`), or a
/// `PtkitError` listing the names it accepts.
pub(crate) fn value_enum<T: clap::ValueEnum>(what: &str, s: &str) -> PyResult<T> {
    T::from_str(s, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value().map(|p| p.get_name().to_string()))
            .collect();
        PtkitError::new_err(format!(
            "invalid {what} `{s}` (expected one of: {})",
            names.join(", ")
        ))
    })
}
