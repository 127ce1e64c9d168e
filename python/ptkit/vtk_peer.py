"""VTK's own volume renderers on a ptkit mesh, for measuring them against the oracle.

Needs the ``vtk`` wheel (9.7); it renders offscreen through EGL when
``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`` is set before VTK is imported (Mesa's
``libegl1 libegl-mesa0 libgl1-mesa-dri`` on a machine with no GPU). Nothing here is
imported by ``import ptkit``.

The transfer function is stated once, as VTK states it: colour control points
``(s, r, g, b)``, scalar-opacity control points ``(s, o)`` and the opacity unit distance
D. :func:`ptkit_tf` translates it into ptkit's τ the way VTK's unstructured mappers use
it: every one of them (the projected-tetrahedra mapper's fragment shader, and each ray
integrator of the ray-cast mapper, through its attenuation table) takes the scalar
opacity divided by D as the extinction coefficient, α = 1 − exp(−o/D · l). That is
checked on a single tetrahedron by ``python/tests/test_vtk.py`` (and printed by the
example) against the other reading, the structured ray caster's opacity correction
1 − (1 − o)^(Δ/D), which the figures rule out for these mappers.
"""

from __future__ import annotations

import os
from typing import Any, List, Sequence, Tuple

import numpy as np

from . import TF, Camera, Mesh, PtkitError

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

#: The ray-cast mapper's integrators, by the name the tables use.
INTEGRATORS = ("homogeneous", "linear", "partial-pre", "pre-integration")

ColourPoint = Tuple[float, float, float, float]
OpacityPoint = Tuple[float, float]


def _vtk() -> Any:
    try:
        import vtk  # noqa: F401
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise PtkitError("ptkit.vtk_peer needs the `vtk` package (pip install vtk)") from e
    return vtk


def _interp(points: Sequence[Sequence[float]], s: float, col: int) -> float:
    xs = [p[0] for p in points]
    ys = [p[col] for p in points]
    return float(np.interp(s, xs, ys))


def ptkit_tf(colour: Sequence[ColourPoint], opacity: Sequence[OpacityPoint], unit_distance: float) -> TF:
    """VTK's (colour, scalar opacity, unit distance) as a ptkit TF: k = the colour
    function, τ = opacity / unit distance, both piecewise linear in s (RGB colour
    space), on the union of the two functions' nodes so that the result is exact."""
    nodes = sorted({float(p[0]) for p in colour} | {float(p[0]) for p in opacity})
    pts = []
    for s in nodes:
        k = [_interp(colour, s, c) for c in (1, 2, 3)]
        o = _interp(opacity, s, 1)
        pts.append((s, k[0], k[1], k[2], o / unit_distance))
    return TF(pts)


def vtk_grid(mesh: Mesh) -> Any:
    """The mesh as a ``vtkUnstructuredGrid`` of tetrahedra with point scalars."""
    vtk = _vtk()
    from vtkmodules.util import numpy_support as ns

    pts = vtk.vtkPoints()
    pts.SetData(ns.numpy_to_vtk(np.ascontiguousarray(mesh.points, dtype=np.float32), deep=True))
    tets = mesh.tets.astype(np.int64)
    m = tets.shape[0]
    cells = vtk.vtkCellArray()
    offsets = ns.numpy_to_vtkIdTypeArray(np.arange(0, 4 * m + 1, 4, dtype=np.int64), deep=True)
    conn = ns.numpy_to_vtkIdTypeArray(np.ascontiguousarray(tets.reshape(-1)), deep=True)
    cells.SetData(offsets, conn)
    grid = vtk.vtkUnstructuredGrid()
    grid.SetPoints(pts)
    grid.SetCells(vtk.VTK_TETRA, cells)
    s = ns.numpy_to_vtk(np.ascontiguousarray(mesh.scalars, dtype=np.float32), deep=True)
    s.SetName(mesh.scalar_name or "scalar")
    grid.GetPointData().SetScalars(s)
    return grid


def volume_property(colour: Sequence[ColourPoint], opacity: Sequence[OpacityPoint], unit_distance: float) -> Any:
    vtk = _vtk()
    ctf = vtk.vtkColorTransferFunction()
    ctf.SetColorSpaceToRGB()
    for s, r, g, b in colour:
        ctf.AddRGBPoint(s, r, g, b)
    otf = vtk.vtkPiecewiseFunction()
    for s, o in opacity:
        otf.AddPoint(s, o)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(unit_distance)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    return prop


def _mapper(kind: str) -> Any:
    vtk = _vtk()
    if kind == "pt":
        return vtk.vtkProjectedTetrahedraMapper()
    if kind.startswith("raycast:"):
        name = kind.split(":", 1)[1]
        integrator = {
            "homogeneous": vtk.vtkUnstructuredGridHomogeneousRayIntegrator,
            "linear": vtk.vtkUnstructuredGridLinearRayIntegrator,
            "partial-pre": vtk.vtkUnstructuredGridPartialPreIntegration,
            "pre-integration": vtk.vtkUnstructuredGridPreIntegration,
        }[name]()
        m = vtk.vtkUnstructuredGridVolumeRayCastMapper()
        m.SetRayIntegrator(integrator)
        # One ray per pixel centre, whatever the frame rate: what the oracle casts.
        m.AutoAdjustSampleDistancesOff()
        m.SetImageSampleDistance(1.0)
        return m
    raise PtkitError(f"unknown VTK mapper `{kind}` (expected pt or raycast:{'|'.join(INTEGRATORS)})")


def mappers() -> List[str]:
    """Every VTK unstructured-grid renderer measured: PT and the ray caster's four integrators."""
    return ["pt"] + [f"raycast:{i}" for i in INTEGRATORS]


def render_vtk(
    grid: Any,
    prop: Any,
    camera: Any,
    kind: str = "pt",
    size: Any = None,
) -> np.ndarray:
    """VTK's picture of ``grid`` with ``prop``, as an (H, W, 4) float32 array in ptkit's
    convention (row 0 at the top, premultiplied RGBA over a transparent black
    background). ``camera`` is a ptkit :class:`Camera` (set on VTK's camera by
    :func:`set_vtk_camera`) or a ``vtkCamera`` used as it is, with ``size`` (W, H).
    VTK's framebuffer is 8-bit: values are multiples of 1/255 and saturate at 1."""
    vtk = _vtk()
    from vtkmodules.util import numpy_support as ns

    if isinstance(camera, Camera):
        w, h = camera.width, camera.height
    else:
        if size is None:
            raise PtkitError("render_vtk: a vtkCamera needs size=(width, height)")
        w, h = size
    vol = vtk.vtkVolume()
    m = _mapper(kind)
    m.SetInputData(grid)
    vol.SetMapper(m)
    vol.SetProperty(prop)
    ren = vtk.vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.SetBackgroundAlpha(0.0)
    ren.AddVolume(vol)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetMultiSamples(0)  # no MSAA: one coverage sample per pixel centre, as ptkit
    win.SetAlphaBitPlanes(1)
    win.AddRenderer(ren)
    win.SetSize(w, h)
    if isinstance(camera, Camera):
        set_vtk_camera(ren.GetActiveCamera(), camera)
    else:
        ren.GetActiveCamera().DeepCopy(camera)
    ren.ResetCameraClippingRange()
    win.Render()
    w2i = vtk.vtkWindowToImageFilter()
    w2i.SetInput(win)
    w2i.SetInputBufferTypeToRGBA()
    w2i.ReadFrontBufferOff()
    w2i.Update()
    img = ns.vtk_to_numpy(w2i.GetOutput().GetPointData().GetScalars()).reshape(h, w, 4)
    win.Finalize()
    # VTK's rows count from the bottom.
    return np.ascontiguousarray(np.flipud(img).astype(np.float32) / 255.0)


def set_vtk_camera(cam: Any, camera: Camera) -> None:
    """Sets a ``vtkCamera`` to what ptkit's camera sees (the inverse of
    :meth:`ptkit.Camera.from_vtk_camera`): focal point one unit along ``forward``."""
    eye = np.array(camera.eye)
    cam.SetPosition(*eye)
    cam.SetFocalPoint(*(eye + np.array(camera.forward)))
    cam.SetViewUp(*camera.up)
    if camera.kind == "orthographic":
        cam.ParallelProjectionOn()
        cam.SetParallelScale(camera.half_height)
    else:
        cam.ParallelProjectionOff()
        cam.SetViewAngle(camera.fov_y_deg)
