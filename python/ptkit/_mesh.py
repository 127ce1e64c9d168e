"""``Mesh``: a validated tetrahedral mesh, from numpy arrays, VTK-style cells, meshio,
PyVista or any file or spec ptkit reads."""

from __future__ import annotations

from typing import Any, List, Mapping, Optional

import numpy as np

from . import _ptkit
from ._arrays import ArrayLike, _data, _indices, _legacy_cells
from ._ptkit import PtkitError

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
