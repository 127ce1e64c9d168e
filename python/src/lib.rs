//! `ptkit._ptkit`: the extension module under the Python package `ptkit`
//! (`python/ptkit/__init__.py`). Every function here is a thin conversion between numpy
//! arrays or Python values and the `ptkit` library calls the CLI makes; the GIL is
//! released while Rust works, and errors become `ptkit.PtkitError` with the CLI's
//! message (`NoAdapterError` where the CLI would exit with code 2).

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use ptkit::cli::embed::{self, Backend, OrderArg, PsiArg, RenderRequest};
use ptkit::io::{CellDataMode, DataArray, HexSplit, LoadedMesh, ReadOptions, Unstructured};
use ptkit::vtk_camera::{self, VtkProjection};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::sync::{Arc, Mutex};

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
fn py_err(e: anyhow::Error) -> PyErr {
    let msg = format!("{e:#}");
    if ptkit::cli::no_adapter(&e) {
        NoAdapterError::new_err(msg)
    } else {
        PtkitError::new_err(msg)
    }
}

fn value_enum<T: clap::ValueEnum>(what: &str, s: &str) -> PyResult<T> {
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

/// A validated tetrahedral mesh with one scalar per vertex, as ptkit's readers leave it.
#[pyclass(frozen, module = "ptkit._ptkit", name = "Mesh")]
struct Mesh {
    loaded: Arc<LoadedMesh>,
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
fn mesh_read(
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
fn mesh_from_cells<'py>(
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

/// A transfer function: piecewise-linear chromaticity k (RGB) and extinction τ per
/// world unit over the scalar.
#[pyclass(frozen, module = "ptkit._ptkit", name = "TF")]
struct Tf {
    inner: ptkit::TransferFunction,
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
fn tf_load(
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
fn tf_parse(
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

/// A camera: an orthonormal frame (right = forward × up) at `eye`, an image size and
/// an orthographic or perspective projection (docs/conventions.md).
#[pyclass(frozen, module = "ptkit._ptkit", name = "Camera")]
struct Camera {
    inner: ptkit::Camera,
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
fn camera_fit(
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
fn camera_look_at(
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
fn camera_from_json(text: &str) -> PyResult<Camera> {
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
fn camera_from_vtk(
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

/// `ptkit render` on a mesh, TF and camera: (H, W, 4) float32 premultiplied linear
/// RGBA (row 0 at the top) and the summary `--json` prints, as a JSON string.
#[pyfunction]
#[pyo3(signature = (mesh, tf, camera, backend="cpu", method="partial-pre", order=None, slabs=256, sort="auto", psi="exact", psi_size=512, tf_table_size=256, tf_control_points=false))]
#[allow(clippy::too_many_arguments)]
fn render<'py>(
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

/// `ptkit compare` on two images given as flat float32 arrays of `width`×`height`×4:
/// the metrics (JSON string), the per-pixel max-abs error map (flat float32), the
/// magma heat map (flat RGB bytes) and its scale.
#[pyfunction]
#[pyo3(signature = (a, b, width, height, threshold=None, background="black", flip=true, heat_scale=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn compare<'py>(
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

/// `ptkit check ARGS… --json`: the document, as a JSON string.
#[pyfunction]
fn check_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let doc = py.detach(|| embed::check_doc(&argv)).map_err(py_err)?;
    Ok(doc.to_string())
}

/// `ptkit fuzz ARGS… --json`: the document, as a JSON string.
#[pyfunction]
fn fuzz_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let doc = py.detach(|| embed::fuzz_doc(&argv)).map_err(py_err)?;
    Ok(doc.to_string())
}

/// `ptkit classify ARGS… --json`: the document, as a JSON string.
#[pyfunction]
fn classify_json(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let doc = py.detach(|| embed::classify_doc(&argv)).map_err(py_err)?;
    Ok(doc.to_string())
}

/// The names `--method` accepts, and those the GPU implements.
#[pyfunction]
fn methods() -> (Vec<&'static str>, Vec<&'static str>) {
    (
        ptkit::Method::ALL.iter().map(|m| m.name()).collect(),
        ptkit::Method::GPU.iter().map(|m| m.name()).collect(),
    )
}

#[pymodule]
fn _ptkit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // As the CLI does first thing: no false `error: XDG_RUNTIME_DIR …` line from Mesa's
    // device-select layer when a GPU adapter is first enumerated.
    ptkit::gpu::headless::quiet_wayland_probe();
    let py = m.py();
    m.add("PtkitError", py.get_type::<PtkitError>())?;
    m.add("NoAdapterError", py.get_type::<NoAdapterError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Mesh>()?;
    m.add_class::<Tf>()?;
    m.add_class::<Camera>()?;
    m.add_function(wrap_pyfunction!(mesh_read, m)?)?;
    m.add_function(wrap_pyfunction!(mesh_from_cells, m)?)?;
    m.add_function(wrap_pyfunction!(tf_load, m)?)?;
    m.add_function(wrap_pyfunction!(tf_parse, m)?)?;
    m.add_function(wrap_pyfunction!(camera_fit, m)?)?;
    m.add_function(wrap_pyfunction!(camera_look_at, m)?)?;
    m.add_function(wrap_pyfunction!(camera_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(camera_from_vtk, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(check_json, m)?)?;
    m.add_function(wrap_pyfunction!(fuzz_json, m)?)?;
    m.add_function(wrap_pyfunction!(classify_json, m)?)?;
    m.add_function(wrap_pyfunction!(methods, m)?)?;
    Ok(())
}
