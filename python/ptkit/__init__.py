"""ptkit for Python: GPU Projected Tetrahedra checked against an exact CPU oracle.

numpy in and out, the same library code as the ``ptkit`` command line (no second
implementation): meshes from arrays, VTK-style cells, meshio, PyVista or any file ptkit
reads; transfer functions; cameras, including VTK's; ``render``, ``compare``,
``check``, ``fuzz`` and ``classify``. The GIL is released while Rust works, and errors
are :class:`PtkitError` carrying the CLI's message. See ``docs/python.md``.
"""

from __future__ import annotations

import json
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _ptkit
from ._ptkit import NoAdapterError, PtkitError

__all__ = [
    "Mesh",
    "TF",
    "Camera",
    "render",
    "compare",
    "check",
    "fuzz",
    "classify",
    "PtkitError",
    "NoAdapterError",
    "METHODS",
    "GPU_METHODS",
    "VTK_TET",
]

__version__: str = _ptkit.__version__

METHODS, GPU_METHODS = (tuple(v) for v in _ptkit.methods())

#: VTK cell type numbers (vtkCellType.h) for the volume cells ptkit splits.
VTK_TET, VTK_VOXEL, VTK_HEXAHEDRON, VTK_WEDGE, VTK_PYRAMID = 10, 11, 12, 13, 14

# meshio's cell-block names → VTK cell types. meshio stores every one of these cells in
# VTK's node order (its VTK writer passes the connectivity through unchanged), and
# higher-order cells list their corner nodes first, which is all ptkit reads of them.
_MESHIO_TYPES = {
    "vertex": 1,
    "line": 3,
    "triangle": 5,
    "polygon": 7,
    "quad": 9,
    "tetra": 10,
    "hexahedron": 12,
    "wedge": 13,
    "pyramid": 14,
    "line3": 21,
    "triangle6": 22,
    "quad8": 23,
    "tetra10": 24,
    "hexahedron20": 25,
    "wedge15": 26,
    "pyramid13": 27,
    "quad9": 28,
    "hexahedron27": 29,
    "wedge18": 32,
    "hexahedron24": 33,
    "triangle7": 34,
    "line4": 35,
}

ArrayLike = Any


def _columns(name: str, a: ArrayLike, n: int, what: str) -> Tuple[str, np.ndarray]:
    """A data array as (n, components) float64, the shape ptkit's readers hold."""
    v = np.asarray(a, dtype=np.float64)
    if v.ndim == 1:
        v = v.reshape(-1, 1)
    elif v.ndim > 2:
        v = v.reshape(v.shape[0], -1)
    if v.shape[0] != n:
        raise PtkitError(f"{what}: array `{name}` has {v.shape[0]} tuples, expected {n}")
    return name, np.ascontiguousarray(v)


def _data(d: Optional[Mapping[str, ArrayLike]], n: int, what: str) -> List[Tuple[str, np.ndarray]]:
    return [_columns(str(k), v, n, what) for k, v in (d or {}).items()]


def _indices(a: ArrayLike, name: str, what: str, width: int = 0) -> np.ndarray:
    """``a`` as int64 indices. Integers pass; floats pass only where every value is an
    integer (a fractional, NaN, infinite or out-of-range value is an error naming its
    element: tet and vertex where ``width`` gives the row length, else the entry)."""
    x = np.asarray(a)
    if x.dtype.kind in "iu":
        return x.astype(np.int64, copy=False)
    if x.dtype.kind != "f":
        raise PtkitError(f"{what}: {name} must be integer indices, got dtype {x.dtype}")
    flat = x.reshape(-1)
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(flat) | (flat != np.floor(flat)) | (np.abs(flat) > 2.0**53)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        where = f"tet {k // width}, vertex {k % width}" if width else f"entry {k}"
        raise PtkitError(f"{what}: {name} {where} is {flat[k]!r}, which is not an integer index")
    return x.astype(np.int64)


class Mesh:
    """A validated tetrahedral mesh with one scalar per vertex.

    ``Mesh(points, tets, point_scalars=None, cell_scalars=None)`` builds one from numpy
    arrays: points (N, 3), tets (M, 4) and a scalar per point (N,) or per tet (M,);
    per-tet scalars are averaged to the points (volume-weighted) or, with
    ``cell_data="per-cell"``, kept constant per tet, as ptkit's readers do. Inverted
    tets are re-oriented; bad input raises :class:`PtkitError` naming the element.
    """

    __slots__ = ("_native",)

    def __init__(
        self,
        points: ArrayLike,
        tets: ArrayLike,
        point_scalars: Optional[ArrayLike] = None,
        cell_scalars: Optional[ArrayLike] = None,
        *,
        cell_data: str = "average",
    ) -> None:
        t = np.asarray(tets)
        if t.ndim != 2 or t.shape[1] != 4:
            raise PtkitError(f"tets must have shape (M, 4), got {t.shape}")
        t = _indices(t, "tets", "arrays", 4)
        m = t.shape[0]
        pd = {} if point_scalars is None else {"scalar": point_scalars}
        cd = {} if cell_scalars is None else {"scalar": cell_scalars}
        native = Mesh.from_cells(
            points,
            t.reshape(-1),
            np.full(m, VTK_TET, dtype=np.uint8),
            offsets=np.arange(0, 4 * m + 1, 4),
            point_data=pd,
            cell_data=cd,
            cell_data_mode=cell_data,
            what="arrays",
        )._native
        self._native = native

    @classmethod
    def _wrap(cls, native: "_ptkit.Mesh") -> "Mesh":
        self = cls.__new__(cls)
        self._native = native
        return self

    @classmethod
    def read(
        cls, spec: str, *, scalar: Optional[str] = None, split: str = "five", cell_data: str = "average"
    ) -> "Mesh":
        """Any file or built-in spec the CLI reads (.off, .vtk, .vtu, PLOT3D,
        ``builtin:marschner-lobb``, ``nasa:comb``, ...)."""
        return cls._wrap(_ptkit.mesh_read(str(spec), scalar, split, cell_data))

    @classmethod
    def from_cells(
        cls,
        points: ArrayLike,
        cells: ArrayLike,
        celltypes: ArrayLike,
        *,
        offsets: Optional[ArrayLike] = None,
        point_data: Optional[Mapping[str, ArrayLike]] = None,
        cell_data: Optional[Mapping[str, ArrayLike]] = None,
        scalar: Optional[str] = None,
        split: str = "five",
        cell_data_mode: str = "average",
        what: str = "cells",
    ) -> "Mesh":
        """VTK-style arrays: ``celltypes`` (C,) VTK type numbers and ``cells`` either in
        VTK's legacy layout ``[n0, i.., n1, j.., ...]`` or, with ``offsets`` (C + 1,),
        as the flat connectivity. Hexahedra, voxels, wedges and pyramids are split into
        tets exactly as ptkit's VTK readers split them; other cells are skipped."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=np.float32))
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise PtkitError(f"{what}: points must have shape (N, 3), got {pts.shape}")
        types = np.ascontiguousarray(np.asarray(celltypes).reshape(-1), dtype=np.uint8)
        c = _indices(cells, "cells", what).reshape(-1)
        if offsets is None:
            offs, conn = _legacy_cells(c, types.shape[0], what)
        else:
            offs = _indices(offsets, "offsets", what).reshape(-1)
            conn = c
        return cls._wrap(
            _ptkit.mesh_from_cells(
                what,
                pts,
                np.ascontiguousarray(offs),
                np.ascontiguousarray(conn),
                types,
                _data(point_data, pts.shape[0], what),
                _data(cell_data, types.shape[0], what),
                scalar,
                split,
                cell_data_mode,
            )
        )

    @classmethod
    def from_meshio(cls, mesh: Any, **kw: Any) -> "Mesh":
        """A ``meshio.Mesh`` (duck-typed: ``points``, ``cells`` blocks with ``type`` and
        ``data``, ``point_data``, ``cell_data`` per block)."""
        types: List[np.ndarray] = []
        offs: List[np.ndarray] = []
        conn: List[np.ndarray] = []
        base = 0
        for block in mesh.cells:
            kind = block.type
            data = _indices(block.data, f"`{block.type}` cells", "meshio mesh")
            if kind not in _MESHIO_TYPES:
                raise PtkitError(f"meshio mesh: cell type `{kind}` has no VTK equivalent ptkit reads")
            n, k = data.shape[0], (data.shape[1] if data.ndim == 2 else 0)
            types.append(np.full(n, _MESHIO_TYPES[kind], dtype=np.uint8))
            offs.append(base + k * np.arange(n, dtype=np.int64))
            conn.append(data.reshape(-1))
            base += n * k
        ncells = sum(t.shape[0] for t in types)
        offsets = np.concatenate(offs + [np.array([base], dtype=np.int64)])
        cell_data = {
            name: np.concatenate([np.asarray(b).reshape(np.asarray(b).shape[0], -1) for b in blocks])
            for name, blocks in dict(getattr(mesh, "cell_data", {}) or {}).items()
        }
        for name, v in cell_data.items():
            if v.shape[0] != ncells:
                raise PtkitError(f"meshio mesh: cell array `{name}` has {v.shape[0]} tuples, expected {ncells}")
        return cls.from_cells(
            mesh.points,
            np.concatenate(conn) if conn else np.zeros(0, np.int64),
            np.concatenate(types) if types else np.zeros(0, np.uint8),
            offsets=offsets,
            point_data=dict(getattr(mesh, "point_data", {}) or {}),
            cell_data=cell_data,
            what=kw.pop("what", "meshio mesh"),
            **kw,
        )

    @classmethod
    def from_pyvista(cls, grid: Any, **kw: Any) -> "Mesh":
        """A ``pyvista.UnstructuredGrid`` (or a ``vtkUnstructuredGrid`` wrapped by
        PyVista), duck-typed: ``points``, ``celltypes``, ``offsets`` and
        ``cell_connectivity`` (or the legacy ``cells``), ``point_data``, ``cell_data``."""
        if hasattr(grid, "cell_connectivity") and hasattr(grid, "offsets"):
            cells, offsets = grid.cell_connectivity, grid.offsets
        else:
            cells, offsets = grid.cells, None
        pd = {k: np.asarray(grid.point_data[k]) for k in grid.point_data.keys()}
        cd = {k: np.asarray(grid.cell_data[k]) for k in grid.cell_data.keys()}
        return cls.from_cells(
            grid.points,
            cells,
            grid.celltypes,
            offsets=offsets,
            point_data=pd,
            cell_data=cd,
            what=kw.pop("what", "pyvista grid"),
            **kw,
        )

    @classmethod
    def from_any(cls, obj: Any, **kw: Any) -> "Mesh":
        """A ``Mesh``, a path or spec string, a meshio mesh or a PyVista grid,
        recognised by duck typing (neither package is imported)."""
        if isinstance(obj, Mesh):
            return obj
        if isinstance(obj, str) or hasattr(obj, "__fspath__"):
            return cls.read(str(obj), **kw)
        if hasattr(obj, "celltypes") and hasattr(obj, "points"):
            return cls.from_pyvista(obj, **kw)
        if hasattr(obj, "cells") and hasattr(obj, "points") and not hasattr(obj, "celltypes"):
            return cls.from_meshio(obj, **kw)
        raise PtkitError(
            f"cannot make a mesh from {type(obj).__name__}: expected a path or spec, "
            "a meshio.Mesh, a pyvista.UnstructuredGrid or a ptkit.Mesh"
        )

    points = property(lambda self: self._native.points, doc="(N, 3) float32 vertex positions.")
    scalars = property(lambda self: self._native.scalars, doc="(N,) float32 per-vertex scalars.")
    tets = property(lambda self: self._native.tets, doc="(M, 4) uint32 tets, positively oriented.")
    num_vertices = property(lambda self: self._native.num_vertices)
    num_tets = property(lambda self: self._native.num_tets)
    bounds = property(lambda self: self._native.bounds, doc="((xmin, ymin, zmin), (xmax, ymax, zmax)).")
    scalar_range = property(lambda self: self._native.scalar_range)
    scalar_name = property(lambda self: self._native.scalar_name)
    source = property(lambda self: self._native.source)
    reoriented = property(lambda self: self._native.reoriented)
    zero_volume = property(lambda self: self._native.zero_volume)
    skipped_cells = property(lambda self: self._native.skipped_cells)
    source_cells = property(lambda self: self._native.source_cells)
    notes = property(lambda self: self._native.notes)

    def write(self, path: Any) -> None:
        """Writes .off, .vtk or .vtu (by extension), as ``ptkit convert``."""
        self._native.write(str(path))

    def __repr__(self) -> str:
        return repr(self._native)


def _legacy_cells(c: np.ndarray, ncells: int, what: str) -> Tuple[np.ndarray, np.ndarray]:
    """VTK's legacy cell array ``[n, ids..., n, ids...]`` → (offsets, connectivity)."""
    offs = np.empty(ncells + 1, dtype=np.int64)
    keep = np.ones(c.shape[0], dtype=bool)
    pos, total = 0, 0
    for i in range(ncells):
        if pos >= c.shape[0]:
            raise PtkitError(f"{what}: cell array ends at cell {i} of {ncells}")
        n = int(c[pos])
        if n < 0 or pos + 1 + n > c.shape[0]:
            raise PtkitError(f"{what}: cell {i}: count {n} runs past the cell array")
        keep[pos] = False
        offs[i] = total
        total += n
        pos += 1 + n
    offs[ncells] = total
    if pos != c.shape[0]:
        raise PtkitError(f"{what}: {c.shape[0] - pos} values after the last of {ncells} cells")
    return offs, c[keep]


ControlPoint = Union[Sequence[float], Mapping[str, float]]


class TF:
    """A transfer function: piecewise-linear chromaticity k (RGB) and extinction τ per
    world unit of the scalar.

    ``TF(points)`` takes control points as (s, r, g, b, tau) or dicts with those keys;
    ``tau_mode="opacity_per_unit_distance"`` reads tau as VTK's opacity per
    ``unit_distance`` world units (τ = opacity / unit_distance), as ptkit's JSON does.
    """

    __slots__ = ("_native",)

    def __init__(
        self,
        points: Iterable[ControlPoint],
        *,
        tau_mode: str = "extinction",
        unit_distance: Optional[float] = None,
        normalized: bool = False,
        scalar_range: Optional[Tuple[float, float]] = None,
    ) -> None:
        pts = []
        for p in points:
            if isinstance(p, Mapping):
                pts.append({k: float(p[k]) for k in ("s", "r", "g", "b", "tau")})
            else:
                s, r, g, b, tau = (float(x) for x in p)
                pts.append({"s": s, "r": r, "g": g, "b": b, "tau": tau})
        doc: Dict[str, Any] = {"points": pts, "tau_mode": tau_mode, "normalized": normalized}
        if unit_distance is not None:
            doc["unit_distance"] = unit_distance
        rng = scalar_range if scalar_range is not None else (0.0, 1.0)
        self._native = _ptkit.tf_parse(json.dumps(doc), rng, None, None, "control points")

    @classmethod
    def _wrap(cls, native: "_ptkit.TF") -> "TF":
        self = cls.__new__(cls)
        self._native = native
        return self

    @classmethod
    def load(
        cls,
        spec: str,
        mesh: Optional[Mesh] = None,
        *,
        unit_distance: Optional[float] = None,
        scalar_range: Optional[Tuple[float, float]] = None,
        bounds: Optional[Tuple[Sequence[float], Sequence[float]]] = None,
    ) -> "TF":
        """``builtin:rainbow|grey-ramp|peaks``, a ptkit TF JSON file or a ParaView preset
        (``FILE.json#Name``), placed on the mesh's scalar range, with the CLI's
        unit-distance rule: ``unit_distance`` if given, else diagonal / 4 for built-ins
        and 1 (VTK's default) for files."""
        if mesh is not None:
            scalar_range = scalar_range or mesh.scalar_range
            bounds = bounds or mesh.bounds
        if scalar_range is None or bounds is None:
            raise PtkitError("TF.load needs a mesh, or both scalar_range and bounds")
        b = (tuple(map(float, bounds[0])), tuple(map(float, bounds[1])))
        return cls._wrap(_ptkit.tf_load(str(spec), tuple(scalar_range), b, unit_distance))

    @classmethod
    def from_json(
        cls,
        doc: Union[str, Mapping[str, Any], Sequence[Any]],
        *,
        scalar_range: Tuple[float, float] = (0.0, 1.0),
        unit_distance: Optional[float] = None,
        name: Optional[str] = None,
    ) -> "TF":
        """ptkit's TF JSON or a ParaView preset (or a list of presets, ``name`` picking
        one), as text or already parsed; a preset's opacities are per
        ``unit_distance`` (default 1)."""
        text = doc if isinstance(doc, str) else json.dumps(doc)
        return cls._wrap(_ptkit.tf_parse(text, tuple(scalar_range), unit_distance, name, "<json>"))

    @classmethod
    def paraview(
        cls,
        preset: Union[str, Mapping[str, Any]],
        *,
        scalar_range: Tuple[float, float] = (0.0, 1.0),
        unit_distance: Optional[float] = None,
        name: Optional[str] = None,
    ) -> "TF":
        """A ParaView colour-map preset: a file path (``FILE.json#Name`` allowed) or the
        preset's JSON object."""
        if isinstance(preset, str):
            return cls.load(preset, unit_distance=unit_distance, scalar_range=scalar_range, bounds=((0, 0, 0), (1, 1, 1)))
        return cls.from_json(preset, scalar_range=scalar_range, unit_distance=unit_distance, name=name)

    @property
    def points(self) -> List[Tuple[float, float, float, float, float]]:
        """Control points (s, r, g, b, tau), tau as extinction per world unit."""
        return self._native.points

    @property
    def domain(self) -> Tuple[float, float]:
        return self._native.domain

    def eval(self, s: float) -> Tuple[Tuple[float, float, float], float]:
        """(k, tau) at scalar s."""
        k, tau = self._native.eval(float(s))
        return tuple(k), tau  # type: ignore[return-value]

    def table_tf(self, n: int = 256) -> "TF":
        """The TF the GPU sees: the interpolant of its n-texel table."""
        return TF._wrap(self._native.table_tf(int(n)))

    def scale_tau(self, factor: float) -> "TF":
        return TF._wrap(self._native.scale_tau(float(factor)))

    def to_json(self) -> str:
        return self._native.to_json()

    def __repr__(self) -> str:
        return repr(self._native)


Vec3 = Sequence[float]


class Camera:
    """A camera in ptkit's conventions (docs/conventions.md): eye, orthonormal frame
    forward/up/right (right = forward × up), image size, orthographic ``half_height`` or
    perspective ``fov_y_deg``; pixel (i, j) has its centre at (i + 0.5, j + 0.5), row 0
    at the top."""

    __slots__ = ("_native",)

    def __init__(
        self,
        eye: Vec3,
        target: Vec3,
        up: Vec3 = (0.0, 1.0, 0.0),
        width: int = 512,
        height: int = 512,
        *,
        half_height: Optional[float] = None,
        fov_y_deg: Optional[float] = None,
    ) -> None:
        self._native = _ptkit.camera_look_at(
            _vec(eye), _vec(target), _vec(up), int(width), int(height), half_height, fov_y_deg
        )

    @classmethod
    def _wrap(cls, native: "_ptkit.Camera") -> "Camera":
        self = cls.__new__(cls)
        self._native = native
        return self

    @classmethod
    def fit(
        cls,
        mesh: Union[Mesh, Tuple[Vec3, Vec3]],
        *,
        azimuth: float = 30.0,
        elevation: float = 20.0,
        zoom: float = 1.0,
        width: int = 512,
        height: int = 512,
        perspective: bool = False,
    ) -> "Camera":
        """The CLI's default view (``--azimuth``, ``--elevation``, ``--zoom``, ``--size``,
        ``--perspective``) of a mesh or bounds."""
        bounds = mesh.bounds if isinstance(mesh, Mesh) else mesh
        b = (_vec(bounds[0]), _vec(bounds[1]))
        return cls._wrap(
            _ptkit.camera_fit(b, azimuth, elevation, zoom, int(width), int(height), perspective)
        )

    @classmethod
    def from_json(cls, text: str) -> "Camera":
        """The serde form that ``--camera FILE.json`` reads."""
        return cls._wrap(_ptkit.camera_from_json(text))

    @classmethod
    def from_vtk(
        cls,
        position: Vec3,
        focal_point: Vec3,
        view_up: Vec3,
        view_angle: Optional[float] = None,
        parallel_scale: Optional[float] = None,
        width: int = 512,
        height: int = 512,
        *,
        horizontal_view_angle: bool = False,
    ) -> "Camera":
        """What a ``vtkCamera`` with these settings shows in a width × height viewport:
        give ``view_angle`` (degrees, perspective) or ``parallel_scale`` (parallel
        projection). VTK's rows count from the bottom: VTK row j is ptkit row
        height − 1 − j (``np.flipud`` of a VTK image). docs/python.md has the mapping."""
        return cls._wrap(
            _ptkit.camera_from_vtk(
                _vec(position),
                _vec(focal_point),
                _vec(view_up),
                int(width),
                int(height),
                None if view_angle is None else float(view_angle),
                None if parallel_scale is None else float(parallel_scale),
                horizontal_view_angle,
            )
        )

    @classmethod
    def from_vtk_camera(cls, cam: Any, width: int, height: int) -> "Camera":
        """A live ``vtkCamera`` (duck-typed: ``GetPosition``, ``GetFocalPoint``,
        ``GetViewUp``, ``GetParallelProjection``, ...). Settings ptkit cannot express
        (a window centre off the origin, shear, off-axis or user transforms) raise."""
        for getter, default in (("GetWindowCenter", (0.0, 0.0)), ("GetViewShear", (0.0, 0.0, 1.0))):
            if hasattr(cam, getter) and tuple(getattr(cam, getter)()) != default:
                raise PtkitError(f"vtkCamera: {getter[3:]} {tuple(getattr(cam, getter)())} is not VTK's default {default}; ptkit cannot express it")
        if hasattr(cam, "GetUseOffAxisProjection") and cam.GetUseOffAxisProjection():
            raise PtkitError("vtkCamera: off-axis projection is not supported")
        for getter in ("GetUserTransform", "GetUserViewTransform"):
            if hasattr(cam, getter) and getattr(cam, getter)() is not None:
                raise PtkitError(f"vtkCamera: {getter[3:]} is set; ptkit cannot express it")
        parallel = bool(cam.GetParallelProjection())
        horizontal = bool(cam.GetUseHorizontalViewAngle()) if hasattr(cam, "GetUseHorizontalViewAngle") else False
        return cls.from_vtk(
            cam.GetPosition(),
            cam.GetFocalPoint(),
            cam.GetViewUp(),
            view_angle=None if parallel else cam.GetViewAngle(),
            parallel_scale=cam.GetParallelScale() if parallel else None,
            width=width,
            height=height,
            horizontal_view_angle=horizontal,
        )

    eye = property(lambda self: self._native.eye)
    forward = property(lambda self: self._native.forward)
    up = property(lambda self: self._native.up)
    right = property(lambda self: self._native.right)
    width = property(lambda self: self._native.width)
    height = property(lambda self: self._native.height)
    kind = property(lambda self: self._native.kind, doc='"orthographic" or "perspective".')
    half_height = property(lambda self: self._native.half_height)
    fov_y_deg = property(lambda self: self._native.fov_y_deg)

    def project(self, points: ArrayLike) -> np.ndarray:
        """World points (N, 3) → (N, 3) of (x_px, y_px, depth), y down."""
        p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
        return self._native.project(p)

    def with_size(self, width: int, height: int) -> "Camera":
        return Camera._wrap(self._native.with_size(int(width), int(height)))

    def to_json(self) -> str:
        return self._native.to_json()

    def __repr__(self) -> str:
        return repr(self._native)


def _vec(v: Any) -> Tuple[float, float, float]:
    a = [float(x) for x in v]
    if len(a) != 3:
        raise PtkitError(f"expected 3 coordinates, got {len(a)}")
    return (a[0], a[1], a[2])


def render(
    mesh: Any,
    tf: TF,
    camera: Camera,
    backend: str = "cpu",
    method: str = "partial-pre",
    order: Optional[str] = None,
    *,
    slabs: int = 256,
    sort: str = "auto",
    psi: str = "exact",
    psi_size: int = 512,
    tf_table_size: int = 256,
    tf_control_points: bool = False,
    return_summary: bool = False,
) -> Any:
    """``ptkit render``: an (H, W, 4) float32 array of linear premultiplied RGBA, row 0
    at the top. ``backend`` "cpu" is the f64 oracle (``method`` may be "exact", ``order``
    defaults to its exact per-ray order), "gpu" the wgpu pipeline (``order`` defaults to
    the centroid sort). With ``return_summary`` also the dict ``--json`` prints."""
    m = Mesh.from_any(mesh)
    image, summary = _ptkit.render(
        m._native,
        tf._native,
        camera._native,
        backend,
        method,
        order,
        slabs,
        sort,
        psi,
        psi_size,
        tf_table_size,
        tf_control_points,
    )
    return (image, json.loads(summary)) if return_summary else image


def compare(
    a: ArrayLike,
    b: ArrayLike,
    *,
    threshold: Optional[float] = None,
    background: str = "black",
    flip: bool = True,
    heat_scale: Optional[float] = None,
) -> Tuple[Dict[str, Any], np.ndarray]:
    """``ptkit compare`` on two (H, W, 4) images (``a`` the reference): the metrics dict
    (max-abs and RMSE per channel and overall, PSNR, worst pixel, pixels over
    ``threshold``, FLIP, plus ``error_map``: the (H, W) per-pixel max-abs error) and the
    (H, W, 3) uint8 magma heat map of that error."""
    ia = np.asarray(a, dtype=np.float32)
    ib = np.asarray(b, dtype=np.float32)
    for name, im in (("a", ia), ("b", ib)):
        if im.ndim != 3 or im.shape[2] != 4:
            raise PtkitError(f"compare: image {name} must have shape (H, W, 4), got {im.shape}")
    if ia.shape != ib.shape:
        raise PtkitError(
            f"image sizes differ: {ia.shape[1]}x{ia.shape[0]} vs {ib.shape[1]}x{ib.shape[0]}"
        )
    h, w = ia.shape[:2]
    text, emap, heat, _scale = _ptkit.compare(
        np.ascontiguousarray(ia).reshape(-1),
        np.ascontiguousarray(ib).reshape(-1),
        w,
        h,
        threshold,
        background,
        flip,
        heat_scale,
    )
    doc = json.loads(text)
    doc["error_map"] = emap.reshape(h, w)
    return doc, np.frombuffer(heat, dtype=np.uint8).reshape(h, w, 3)


def _argv(positional: Sequence[str], options: Mapping[str, Any]) -> List[str]:
    """Keyword arguments in the CLI's words: ``psi_size=256`` → ``--psi-size 256``,
    ``quick=True`` → ``--quick``, lists → comma-separated or repeated as the CLI takes
    them."""
    argv = [str(p) for p in positional]
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            argv.append(flag)
        elif isinstance(value, (list, tuple)):
            for v in value:
                argv += [flag, str(v)]
        else:
            argv += [flag, str(value)]
    return argv


def check(*meshes: str, **options: Any) -> Dict[str, Any]:
    """``ptkit check [MESHES...] --json`` as a dict (also written to
    ``<out>/check.json``); keyword arguments are the CLI's flags (``quick=True``,
    ``size=128``, ``methods=["partial-pre"]``, ``order="mpvonc"``, ``out="dir"``, ...).
    A failing gate is ``doc["pass"] == False``, not an exception."""
    return json.loads(_ptkit.check_json(_argv(meshes, options)))


def fuzz(**options: Any) -> Dict[str, Any]:
    """``ptkit fuzz --json`` as a dict; keyword arguments are the CLI's flags
    (``cases=1000``, ``seed=1``, ``family=["needle"]``, ``gpu=True``,
    ``no_repro=True``, ...). Failures are in ``doc["failures"]``."""
    return json.loads(_ptkit.fuzz_json(_argv((), options)))


def classify(coords: Optional[Sequence[float]] = None) -> Any:
    """``ptkit classify --json``: with no argument the 81-row table (a list of dicts);
    with eight screen coordinates x0 y0 .. x3 y3 (pixels, y down) one projected tet
    classified by the table path and by direct geometry (a dict with ``agree``)."""
    if coords is None:
        return json.loads(_ptkit.classify_json(["--table"]))
    c = [repr(float(x)) for x in np.asarray(coords, dtype=np.float64).reshape(-1)]
    return json.loads(_ptkit.classify_json(c))
