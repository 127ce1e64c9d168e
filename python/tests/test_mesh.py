"""Meshes from arrays, VTK cells, meshio, PyVista-like grids and files."""

import types

import numpy as np
import pytest

import ptkit
from conftest import TET_CELLS, TET_POINTS

# One hexahedron (VTK corner order: bottom face counter-clockwise, then the top face).
HEX_POINTS = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
    dtype=np.float32,
)


def test_arrays_round_trip(tet):
    assert tet.num_vertices == 4 and tet.num_tets == 1
    np.testing.assert_array_equal(tet.points, TET_POINTS)
    np.testing.assert_array_equal(tet.scalars, np.array([0.0, 0.25, 0.5, 1.0], np.float32))
    assert tet.tets.dtype == np.uint32 and tet.tets.shape == (1, 4)
    assert tet.bounds == ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    assert tet.scalar_range == (0.0, 1.0)
    assert tet.reoriented == 0


def test_inverted_tet_is_reoriented():
    m = ptkit.Mesh(TET_POINTS, [[0, 2, 1, 3]], point_scalars=np.zeros(4))
    assert m.reoriented == 1
    p = m.points[m.tets[0]].astype(np.float64)
    assert np.linalg.det(p[1:] - p[0]) > 0


def test_cell_scalars_average_to_points():
    # Two tets sharing the face (1, 2, 3), of volumes 1/6 and 1/3: the shared vertices
    # get the volume-weighted mean of both cell values, the others their own cell's.
    pts = np.vstack([TET_POINTS, [[1, 1, 1]]]).astype(np.float32)
    m = ptkit.Mesh(pts, [[0, 1, 2, 3], [4, 1, 3, 2]], cell_scalars=[2.0, 4.0])
    shared = (2.0 / 6 + 4.0 / 3) / (1 / 6 + 1 / 3)
    np.testing.assert_allclose(m.scalars, [2.0, shared, shared, shared, 4.0], rtol=1e-6)
    per_cell = ptkit.Mesh(pts, [[0, 1, 2, 3], [4, 1, 3, 2]], cell_scalars=[2.0, 4.0], cell_data="per-cell")
    assert per_cell.num_vertices == 8  # vertices duplicated per cell


@pytest.mark.parametrize(
    "points, tets, message",
    [
        (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, np.nan]]), TET_CELLS, "non-finite"),
        (TET_POINTS, [[0, 1, 2, 7]], "out of range"),
        (TET_POINTS, [[0, 1, 2, 3.7]], r"tet 0, vertex 3 is 3\.7, which is not an integer index"),
        (TET_POINTS, [[0, 1, 2, 3], [0, np.nan, 2, 3]], "tet 1, vertex 1 is nan"),
        (TET_POINTS, [[0, 1, 2, 3, 4]], r"shape \(M, 4\)"),
        (TET_POINTS, [[0, 1, 2, 1e30]], "tet 0, vertex 3 is 1e[+]?30"),
        (TET_POINTS, [["a", "b", "c", "d"]], "must be integer indices"),
    ],
)
def test_bad_input_raises_with_the_readers_message(points, tets, message):
    with pytest.raises(ptkit.PtkitError, match=message):
        ptkit.Mesh(points, tets, point_scalars=np.zeros(len(points)))


def test_integral_float_indices_are_accepted():
    exact = ptkit.Mesh(TET_POINTS, TET_CELLS, point_scalars=np.zeros(4))
    floats = ptkit.Mesh(TET_POINTS, np.asarray(TET_CELLS, dtype=np.float64), point_scalars=np.zeros(4))
    np.testing.assert_array_equal(floats.tets, exact.tets)


def test_hex_split_matches_the_vtk_reader(tmp_path):
    # The same hexahedron as a legacy VTK file and as VTK-style arrays: ptkit's reader
    # and Mesh.from_cells must split it into the same tets.
    lines = ["# vtk DataFile Version 4.2", "hex", "ASCII", "DATASET UNSTRUCTURED_GRID", "POINTS 8 float"]
    lines += [" ".join(map(str, p)) for p in HEX_POINTS]
    lines += ["CELLS 1 9", "8 0 1 2 3 4 5 6 7", "CELL_TYPES 1", "12"]
    lines += ["POINT_DATA 8", "SCALARS s float 1", "LOOKUP_TABLE default"] + [str(i) for i in range(8)]
    path = tmp_path / "hex.vtk"
    path.write_text("\n".join(lines) + "\n")
    for split in ("five", "six"):
        from_file = ptkit.Mesh.read(str(path), split=split)
        from_cells = ptkit.Mesh.from_cells(
            HEX_POINTS, [8, 0, 1, 2, 3, 4, 5, 6, 7], [ptkit.VTK_HEXAHEDRON],
            point_data={"s": np.arange(8.0)}, split=split,
        )
        np.testing.assert_array_equal(from_cells.tets, from_file.tets)
        np.testing.assert_array_equal(from_cells.scalars, from_file.scalars)
        assert from_cells.num_tets == from_file.num_tets
        # The tets fill the unit cube exactly.
        p = from_cells.points.astype(np.float64)[from_cells.tets]
        vol = np.abs(np.linalg.det(p[:, 1:] - p[:, :1])).sum() / 6
        assert vol == pytest.approx(1.0, abs=1e-12)


def test_wedge_and_pyramid_split():
    # A wedge (6 corners) and a pyramid (5): 3 and 2 tets whose volumes add up.
    wedge = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1]], np.float32)
    m = ptkit.Mesh.from_cells(wedge, [6, 0, 1, 2, 3, 4, 5], [ptkit.VTK_WEDGE], point_data={"s": np.zeros(6)})
    assert m.num_tets == 3
    pyramid = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]], np.float32)
    m = ptkit.Mesh.from_cells(pyramid, [5, 0, 1, 2, 3, 4], [ptkit.VTK_PYRAMID], point_data={"s": np.zeros(5)})
    assert m.num_tets == 2
    p = m.points.astype(np.float64)[m.tets]
    assert np.abs(np.linalg.det(p[:, 1:] - p[:, :1])).sum() / 6 == pytest.approx(1 / 3, abs=1e-7)


def test_offsets_layout_equals_legacy_layout():
    a = ptkit.Mesh.from_cells(HEX_POINTS, [8, *range(8)], [12], point_data={"s": np.arange(8.0)})
    b = ptkit.Mesh.from_cells(HEX_POINTS, list(range(8)), [12], offsets=[0, 8], point_data={"s": np.arange(8.0)})
    np.testing.assert_array_equal(a.tets, b.tets)


def test_unknown_cell_type_and_short_cell_array():
    with pytest.raises(ptkit.PtkitError, match="unknown VTK cell type 99"):
        ptkit.Mesh.from_cells(HEX_POINTS, [8, *range(8)], [99])
    with pytest.raises(ptkit.PtkitError, match="runs past the cell array"):
        ptkit.Mesh.from_cells(HEX_POINTS, [8, 0, 1], [12])


def test_meshio_mesh_by_duck_typing():
    meshio = pytest.importorskip("meshio")
    m = meshio.Mesh(
        HEX_POINTS,
        [("hexahedron", np.arange(8).reshape(1, 8)), ("triangle", np.array([[0, 1, 2]]))],
        point_data={"temperature": np.arange(8.0)},
    )
    mesh = ptkit.Mesh.from_any(m)
    ref = ptkit.Mesh.from_cells(HEX_POINTS, [8, *range(8)], [12], point_data={"t": np.arange(8.0)})
    # A skipped cell makes the reader renumber the points it keeps, so compare the tets
    # by their corners' coordinates.
    assert tet_corners(mesh) == tet_corners(ref)
    assert mesh.scalar_name == "temperature"
    assert mesh.skipped_cells == 1  # the triangle


def tet_corners(m):
    return sorted(tuple(map(tuple, m.points[t].tolist())) for t in m.tets)


def test_pyvista_grid_by_duck_typing():
    # The attributes of pyvista.UnstructuredGrid that Mesh.from_pyvista reads, on a stand-in
    # (PyVista itself is not a dependency).
    grid = types.SimpleNamespace(
        points=HEX_POINTS.astype(np.float64),
        celltypes=np.array([12], np.uint8),
        offsets=np.array([0, 8]),
        cell_connectivity=np.arange(8),
        point_data={},
        cell_data={"pressure": np.array([5.0])},
    )
    mesh = ptkit.Mesh.from_any(grid)
    assert mesh.scalar_name == "pressure"
    np.testing.assert_allclose(mesh.scalars, 5.0)


def test_builtin_and_nasa_specs():
    m = ptkit.Mesh.read("builtin:tet")
    assert m.num_tets == 1
    with pytest.raises(ptkit.PtkitError, match="unknown NASA data set `nope`"):
        ptkit.Mesh.read("nasa:nope")
    with pytest.raises(ptkit.PtkitError, match="cannot make a mesh from int"):
        ptkit.Mesh.from_any(3)


def test_write_and_read_back(tmp_path, tet):
    path = tmp_path / "t.vtu"
    tet.write(path)
    back = ptkit.Mesh.read(str(path))
    np.testing.assert_array_equal(back.points, tet.points)
    np.testing.assert_array_equal(back.tets, tet.tets)
