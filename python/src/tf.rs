//! The `TF` pyclass (a transfer function) and its constructors: a spec with the CLI's
//! unit-distance rule, or JSON text already in memory.

use crate::errors::{py_err, PtkitError};
use pyo3::prelude::*;

/// A transfer function: piecewise-linear chromaticity k (RGB) and extinction τ per
/// world unit over the scalar.
#[pyclass(frozen, module = "ptkit._ptkit", name = "TF")]
pub(crate) struct Tf {
    pub(crate) inner: ptkit::TransferFunction,
}

#[pymethods]
impl Tf {
    /// Control points as (s, r, g, b, tau) tuples, tau in extinction per world unit.
    #[getter]
    fn points(&self) -> Vec<(f64, f64, f64, f64, f64)> {
        self.inner
            .points()
            .iter()
            .map(|p| (p.s, p.k[0], p.k[1], p.k[2], p.tau))
            .collect()
    }
    #[getter]
    fn domain(&self) -> (f64, f64) {
        self.inner.domain()
    }
    /// (k, tau) at scalar `s` (clamped to the domain, as the renderers do).
    fn eval(&self, s: f64) -> ([f64; 3], f64) {
        self.inner.eval(s)
    }
    /// The TF the GPU sees: the piecewise-linear interpolant of its `n`-texel table.
    fn table_tf(&self, n: usize) -> PyResult<Tf> {
        Ok(Tf {
            inner: self.inner.table_tf(n).map_err(|e| py_err(e.into()))?,
        })
    }
    /// The same TF with every τ multiplied by `factor`.
    fn scale_tau(&self, factor: f64) -> PyResult<Tf> {
        Ok(Tf {
            inner: self.inner.scale_tau(factor).map_err(|e| py_err(e.into()))?,
        })
    }
    /// ptkit's TF JSON (`tau_mode` extinction), which `tf_parse` reads back.
    fn to_json(&self) -> PyResult<String> {
        let points: Vec<serde_json::Value> = self
            .inner
            .points()
            .iter()
            .map(|p| {
                serde_json::json!({"s": p.s, "r": p.k[0], "g": p.k[1], "b": p.k[2], "tau": p.tau})
            })
            .collect();
        serde_json::to_string(&serde_json::json!({ "points": points }))
            .map_err(|e| py_err(e.into()))
    }
    fn __repr__(&self) -> String {
        let (lo, hi) = self.inner.domain();
        format!(
            "TF({} control points on [{lo}, {hi}])",
            self.inner.points().len()
        )
    }
}

/// A TF from a spec (`builtin:NAME`, a ptkit TF file, a ParaView preset file,
/// `FILE.json#Name`) with the CLI's unit-distance rule: `unit_distance` if given, else
/// the bounding-box diagonal / 4 for built-ins and 1 (VTK's default) for files.
#[pyfunction]
#[pyo3(signature = (spec, scalar_range, bounds, unit_distance=None))]
pub(crate) fn tf_load(
    spec: String,
    scalar_range: (f64, f64),
    bounds: ([f64; 3], [f64; 3]),
    unit_distance: Option<f64>,
) -> PyResult<Tf> {
    let args = ptkit::cli::common::TfArgs {
        tf: Some(spec),
        unit_distance,
        tf_table_size: 256,
    };
    Ok(Tf {
        inner: args.load(scalar_range, bounds).map_err(py_err)?,
    })
}

/// A TF from JSON text already in memory: ptkit's format or a ParaView preset (or a
/// list of presets, `pick` naming one). Presets' opacities are per `unit_distance`
/// (default 1, as for files).
#[pyfunction]
#[pyo3(signature = (text, scalar_range, unit_distance=None, pick=None, what="<json>"))]
pub(crate) fn tf_parse(
    text: &str,
    scalar_range: (f64, f64),
    unit_distance: Option<f64>,
    pick: Option<&str>,
    what: &str,
) -> PyResult<Tf> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        PtkitError::new_err(format!(
            "{what}: line {}, column {}: {e}",
            e.line(),
            e.column()
        ))
    })?;
    let d = unit_distance.unwrap_or(1.0);
    if !(d.is_finite() && d > 0.0) {
        return Err(PtkitError::new_err(format!(
            "TF `{what}`: unit distance must be positive and finite, got {d}"
        )));
    }
    Ok(Tf {
        inner: ptkit::tf_io::parse_value(v, pick, scalar_range, d, what)
            .map_err(|e| py_err(e.into()))?,
    })
}
