//! `compare`: `ptkit compare` on two images given as flat float32 arrays.

use crate::errors::{py_err, value_enum, PtkitError};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

fn array_image(a: &PyReadonlyArray1<'_, f32>, width: u32, height: u32) -> PyResult<ptkit::Image> {
    let v = a.as_array();
    let n = width as usize * height as usize;
    if v.len() != 4 * n {
        return Err(PtkitError::new_err(format!(
            "image of {width}x{height} needs {} floats, got {}",
            4 * n,
            v.len()
        )));
    }
    let pixels = v
        .as_slice()
        .map(|s| {
            s.chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect()
        })
        .unwrap_or_else(|| {
            let f: Vec<f32> = v.iter().copied().collect();
            f.chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect()
        });
    Ok(ptkit::Image {
        width,
        height,
        pixels,
    })
}

/// `ptkit compare` on two images given as flat float32 arrays of `width`×`height`×4:
/// the metrics (JSON string), the per-pixel max-abs error map (flat float32), the
/// magma heat map (flat RGB bytes) and its scale.
#[pyfunction]
#[pyo3(signature = (a, b, width, height, threshold=None, background="black", flip=true, heat_scale=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn compare<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f32>,
    b: PyReadonlyArray1<'py, f32>,
    width: u32,
    height: u32,
    threshold: Option<f32>,
    background: &str,
    flip: bool,
    heat_scale: Option<f32>,
) -> PyResult<(String, Bound<'py, PyArray1<f32>>, Bound<'py, PyBytes>, f32)> {
    let defaults = ptkit::compare::CompareOptions::default();
    let threshold = threshold.unwrap_or(defaults.threshold);
    if !(threshold.is_finite() && threshold >= 0.0) {
        return Err(PtkitError::new_err(format!(
            "--threshold must be a finite number >= 0, got {threshold}"
        )));
    }
    if let Some(s) = heat_scale {
        if !(s.is_finite() && s > 0.0) {
            return Err(PtkitError::new_err(format!(
                "--heat-scale must be a finite number > 0, got {s}"
            )));
        }
    }
    let options = ptkit::compare::CompareOptions {
        threshold,
        background: value_enum::<ptkit::image_io::Background>("background", background)?,
        flip,
        ..defaults
    };
    let ia = array_image(&a, width, height)?;
    let ib = array_image(&b, width, height)?;
    let (json, map, heat, scale) = py
        .detach(|| -> anyhow::Result<_> {
            let c = ptkit::compare::compare(&ia, &ib, &options)?;
            let diff = ptkit::compare::difference_image(&ia, &ib)?;
            let map = ptkit::compare::max_abs_map(&diff);
            let scale = ptkit::compare::effective_scale(&map, heat_scale.unwrap_or(0.0));
            let heat = ptkit::compare::heat_map(&map, scale);
            let json = serde_json::to_string(&serde_json::json!({
                "options": options,
                "metrics": c.metrics,
                "flip": c.flip,
                "heat_scale": scale,
            }))?;
            Ok((json, map.values, heat.into_raw(), scale))
        })
        .map_err(py_err)?;
    Ok((
        json,
        PyArray1::from_vec(py, map),
        PyBytes::new(py, &heat),
        scale,
    ))
}
