//! The `Camera` pyclass and its constructors: the CLI's default fit, look-at, the serde
//! JSON form and what a `vtkCamera` shows.

use crate::errors::{py_err, PtkitError};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use ptkit::vtk_camera::{self, VtkProjection};
use pyo3::prelude::*;

/// A camera: an orthonormal frame (right = forward × up) at `eye`, an image size and
/// an orthographic or perspective projection (docs/conventions.md).
#[pyclass(frozen, module = "ptkit._ptkit", name = "Camera")]
pub(crate) struct Camera {
    pub(crate) inner: ptkit::Camera,
}

fn checked(c: ptkit::Camera) -> PyResult<Camera> {
    ptkit::cli::common::validate_camera(&c).map_err(py_err)?;
    Ok(Camera { inner: c })
}

#[pymethods]
impl Camera {
    #[getter]
    fn eye(&self) -> [f64; 3] {
        self.inner.eye
    }
    #[getter]
    fn forward(&self) -> [f64; 3] {
        self.inner.forward
    }
    #[getter]
    fn up(&self) -> [f64; 3] {
        self.inner.up
    }
    #[getter]
    fn right(&self) -> [f64; 3] {
        self.inner.right
    }
    #[getter]
    fn width(&self) -> u32 {
        self.inner.width
    }
    #[getter]
    fn height(&self) -> u32 {
        self.inner.height
    }
    /// "orthographic" or "perspective".
    #[getter]
    fn kind(&self) -> &'static str {
        if self.inner.is_orthographic() {
            "orthographic"
        } else {
            "perspective"
        }
    }
    /// Orthographic: world units from the image centre to its top edge.
    #[getter]
    fn half_height(&self) -> Option<f64> {
        match self.inner.projection {
            ptkit::Projection::Orthographic { half_height } => Some(half_height),
            ptkit::Projection::Perspective { .. } => None,
        }
    }
    /// Perspective: the full vertical field of view in degrees.
    #[getter]
    fn fov_y_deg(&self) -> Option<f64> {
        match self.inner.projection {
            ptkit::Projection::Perspective { fov_y_deg } => Some(fov_y_deg),
            ptkit::Projection::Orthographic { .. } => None,
        }
    }
    /// World points (N, 3) → (N, 3) float64 of (x_px, y_px, depth): y down, pixel
    /// (i, j)'s centre at (i + 0.5, j + 0.5).
    fn project<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if points.shape()[1] != 3 {
            return Err(PtkitError::new_err(format!(
                "points must have shape (N, 3), got {:?}",
                points.shape()
            )));
        }
        let out: Vec<f64> = points
            .as_array()
            .rows()
            .into_iter()
            .flat_map(|r| self.inner.project([r[0], r[1], r[2]]))
            .collect();
        let n = points.shape()[0];
        Ok(PyArray1::from_vec(py, out).reshape([n, 3])?.into_any())
    }
    /// The serde form `--camera FILE.json` reads.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| py_err(e.into()))
    }
    /// The same camera with another image size (projection unchanged, as `--size`).
    fn with_size(&self, width: u32, height: u32) -> PyResult<Camera> {
        checked(ptkit::Camera {
            width,
            height,
            ..self.inner
        })
    }
    fn __repr__(&self) -> String {
        format!(
            "Camera({} {}x{}, eye {:?}, forward {:?})",
            self.kind(),
            self.inner.width,
            self.inner.height,
            self.inner.eye,
            self.inner.forward
        )
    }
}

/// `ptkit render`'s default fit: the bounding sphere fills the shorter side at zoom 1.
#[pyfunction]
#[pyo3(signature = (bounds, azimuth=30.0, elevation=20.0, zoom=1.0, width=512, height=512, perspective=false))]
pub(crate) fn camera_fit(
    bounds: ([f64; 3], [f64; 3]),
    azimuth: f64,
    elevation: f64,
    zoom: f64,
    width: u32,
    height: u32,
    perspective: bool,
) -> PyResult<Camera> {
    let args = ptkit::cli::common::CameraArgs {
        size: Some(ptkit::cli::common::Size { width, height }),
        azimuth,
        elevation,
        zoom,
        perspective,
        camera: None,
    };
    Ok(Camera {
        inner: args.camera(bounds).map_err(py_err)?,
    })
}

/// A camera at `eye` looking at `target`; exactly one of `half_height` (orthographic)
/// and `fov_y_deg` (perspective).
#[pyfunction]
#[pyo3(signature = (eye, target, up, width, height, half_height=None, fov_y_deg=None))]
pub(crate) fn camera_look_at(
    eye: [f64; 3],
    target: [f64; 3],
    up: [f64; 3],
    width: u32,
    height: u32,
    half_height: Option<f64>,
    fov_y_deg: Option<f64>,
) -> PyResult<Camera> {
    let projection = match (half_height, fov_y_deg) {
        (Some(h), None) => ptkit::Projection::Orthographic { half_height: h },
        (None, Some(f)) => ptkit::Projection::Perspective { fov_y_deg: f },
        _ => {
            return Err(PtkitError::new_err(
                "give exactly one of half_height (orthographic) and fov_y_deg (perspective)",
            ))
        }
    };
    checked(ptkit::Camera::look_at(
        eye, target, up, width, height, projection,
    ))
}

/// The serde form of a camera (`--camera FILE.json`).
#[pyfunction]
pub(crate) fn camera_from_json(text: &str) -> PyResult<Camera> {
    let c: ptkit::Camera = serde_json::from_str(text).map_err(|e| {
        PtkitError::new_err(format!(
            "camera JSON: line {}, column {}: {e}",
            e.line(),
            e.column()
        ))
    })?;
    checked(c)
}

/// What a `vtkCamera` shows in a `width`×`height` viewport (docs/python.md): exactly
/// one of `view_angle` (perspective) and `parallel_scale` (orthographic).
#[pyfunction]
#[pyo3(signature = (position, focal_point, view_up, width, height, view_angle=None, parallel_scale=None, horizontal_view_angle=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn camera_from_vtk(
    position: [f64; 3],
    focal_point: [f64; 3],
    view_up: [f64; 3],
    width: u32,
    height: u32,
    view_angle: Option<f64>,
    parallel_scale: Option<f64>,
    horizontal_view_angle: bool,
) -> PyResult<Camera> {
    let projection = match (view_angle, parallel_scale) {
        (Some(a), None) => VtkProjection::Perspective {
            view_angle_deg: a,
            horizontal: horizontal_view_angle,
        },
        (None, Some(s)) => VtkProjection::Parallel { parallel_scale: s },
        _ => return Err(PtkitError::new_err(
            "give exactly one of view_angle (perspective) and parallel_scale (parallel projection)",
        )),
    };
    let c = vtk_camera::camera_from_vtk(position, focal_point, view_up, projection, width, height)
        .map_err(|e| py_err(e.into()))?;
    checked(c)
}
