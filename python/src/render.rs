//! `render`: `ptkit render` on a mesh, TF and camera, with the one process-wide GPU
//! context it draws on, and the method names `--method` accepts.

use crate::camera::Camera;
use crate::errors::{py_err, value_enum, PtkitError};
use crate::mesh::Mesh;
use crate::tf::Tf;
use numpy::{PyArray1, PyArrayMethods};
use ptkit::cli::embed::{self, Backend, OrderArg, PsiArg, RenderRequest};
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// One process-wide GPU context, made on first use (a failure is not kept, so a later
/// call tries again).
static GPU: Mutex<Option<Arc<ptkit::gpu::GpuContext>>> = Mutex::new(None);

fn gpu_context() -> anyhow::Result<Arc<ptkit::gpu::GpuContext>> {
    let mut slot = GPU.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(ctx) = slot.as_ref() {
        return Ok(ctx.clone());
    }
    let ctx = Arc::new(ptkit::gpu::GpuContext::new()?);
    *slot = Some(ctx.clone());
    Ok(ctx)
}

fn image_array<'py>(py: Python<'py>, image: &ptkit::Image) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f32> = image.pixels.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat)
        .reshape([image.height as usize, image.width as usize, 4])?
        .into_any())
}

/// `ptkit render` on a mesh, TF and camera: (H, W, 4) float32 premultiplied linear
/// RGBA (row 0 at the top) and the summary `--json` prints, as a JSON string.
#[pyfunction]
#[pyo3(signature = (mesh, tf, camera, backend="cpu", method="partial-pre", order=None, slabs=256, sort="auto", psi="exact", psi_size=512, tf_table_size=256, tf_control_points=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn render<'py>(
    py: Python<'py>,
    mesh: &Mesh,
    tf: &Tf,
    camera: &Camera,
    backend: &str,
    method: &str,
    order: Option<&str>,
    slabs: usize,
    sort: &str,
    psi: &str,
    psi_size: usize,
    tf_table_size: usize,
    tf_control_points: bool,
) -> PyResult<(Bound<'py, PyAny>, String)> {
    let method: ptkit::Method = method.parse().map_err(PtkitError::new_err)?;
    let req = RenderRequest {
        backend: value_enum::<Backend>("backend", backend)?,
        method,
        order: order
            .map(|o| value_enum::<OrderArg>("order", o))
            .transpose()?,
        slabs,
        sort: value_enum::<ptkit::gpu::SortBackend>("sort", sort)?,
        psi: value_enum::<PsiArg>("psi", psi)?,
        psi_size,
        tf_table_size,
        tf_control_points,
        dump_records: None,
    };
    let loaded = mesh.loaded.clone();
    let (tf, cam) = (&tf.inner, &camera.inner);
    let (image, summary) = py
        .detach(|| embed::render_image(&loaded.mesh, cam, tf, &req, &gpu_context))
        .map_err(py_err)?;
    Ok((image_array(py, &image)?, summary.to_string()))
}

/// The names `--method` accepts, and those the GPU implements.
#[pyfunction]
pub(crate) fn methods() -> (Vec<&'static str>, Vec<&'static str>) {
    (
        ptkit::Method::ALL.iter().map(|m| m.name()).collect(),
        ptkit::Method::GPU.iter().map(|m| m.name()).collect(),
    )
}
