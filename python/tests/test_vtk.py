"""ptkit against VTK 9.7's own renderers (offscreen through EGL): the camera mapping
(silhouettes agree to a pixel) and the TF translation (on one tetrahedron).

Skipped where the `vtk` wheel is missing, unless PTKIT_REQUIRE_VTK=1 (CI), where that is
a failure."""

import os

import numpy as np
import pytest

from conftest import require

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

try:
    import vtk  # noqa: F401
except ImportError:  # pragma: no cover
    if require("PTKIT_REQUIRE_VTK"):
        raise
    pytest.skip("the vtk wheel is not installed (pip install vtk)", allow_module_level=True)

import ptkit
from ptkit import vtk_peer

# A distorted cube of 5 tets, off-centre, so that a flip, a rotation, a scale or an
# aspect mistake in the camera mapping moves its silhouette.
CUBE = np.array(
    [[0, 0, 0], [1.1, 0.05, 0], [1.0, 0.9, 0.1], [0.05, 1.2, 0], [0.1, 0, 0.8], [0.9, 0.1, 1.3], [1.2, 1.1, 0.9], [0, 0.95, 1.0]],
    dtype=np.float32,
)


def cube_mesh():
    return ptkit.Mesh.from_cells(
        CUBE, [8, *range(8)], [ptkit.VTK_HEXAHEDRON], point_data={"s": np.linspace(0, 1, 8)}
    )


def grow(mask: np.ndarray) -> np.ndarray:
    """The mask dilated by one pixel (8-neighbourhood)."""
    out = mask.copy()
    p = np.pad(mask, 1)
    h, w = mask.shape
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            out |= p[dy : dy + h, dx : dx + w]
    return out


@pytest.mark.parametrize("parallel", [True, False], ids=["orthographic", "perspective"])
def test_silhouettes_agree_to_a_pixel(parallel):
    w, h = 160, 96  # non-square: an aspect mistake shows
    mesh = cube_mesh()
    # Opaque enough that coverage is a clean mask: τ = 40 per unit makes α reach 1/255
    # within 1e-4 units of a silhouette edge, far less than a pixel (~0.02 units).
    colour = [(0.0, 1, 1, 1), (1.0, 1, 1, 1)]
    opacity = [(0.0, 40.0), (1.0, 40.0)]
    cam = vtk.vtkCamera()
    cam.SetPosition(2.9, 1.6, 3.4)
    cam.SetFocalPoint(0.45, 0.5, 0.5)
    cam.SetViewUp(0.25, 1.0, -0.1)
    if parallel:
        cam.ParallelProjectionOn()
        cam.SetParallelScale(1.05)
    else:
        cam.SetViewAngle(28.0)
    theirs = vtk_peer.render_vtk(vtk_peer.vtk_grid(mesh), vtk_peer.volume_property(colour, opacity, 1.0), cam, "pt", size=(w, h))
    ours_cam = ptkit.Camera.from_vtk_camera(cam, w, h)
    ours = ptkit.render(mesh, vtk_peer.ptkit_tf(colour, opacity, 1.0), ours_cam, backend="cpu", method="exact")
    a = theirs[..., 3] >= 1 / 255
    b = ours[..., 3] >= 0.5 / 255
    assert 2000 < b.sum() < 0.8 * w * h  # a real silhouette, inside the picture
    disagree = a ^ b
    # Every pixel where they disagree lies on the other's silhouette: within one pixel.
    assert not (a & ~grow(b)).any() and not (b & ~grow(a)).any()
    print(f"{'ortho' if parallel else 'persp'}: {b.sum()} covered, {disagree.sum()} disagree, all within 1 px")


def one_tet_setup():
    mesh = ptkit.Mesh(
        np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float32),
        [[0, 1, 2, 3]],
        point_scalars=[0.0, 0.3, 0.6, 1.0],
    )
    cam = ptkit.Camera((0.3, 0.3, 5.0), (0.3, 0.3, 0.0), (0, 1, 0), 64, 48, half_height=0.7)
    return mesh, cam


@pytest.mark.parametrize("kind", vtk_peer.mappers())
def test_tf_translation_on_one_tet(kind):
    # Constant colour and opacity o with unit distance D: along a ray of length l the two
    # readings give α = 1 − exp(−l·o/D) (extinction o/D) and 1 − (1 − o)^(l/D) (the
    # structured ray caster's opacity correction). VTK's unstructured mappers must match
    # the first and miss the second.
    o, d = 0.6, 0.5
    mesh, cam = one_tet_setup()
    colour = [(0.0, 1.0, 0.6, 0.2), (1.0, 1.0, 0.6, 0.2)]
    opacity = [(0.0, o), (1.0, o)]
    theirs = vtk_peer.render_vtk(vtk_peer.vtk_grid(mesh), vtk_peer.volume_property(colour, opacity, d), cam, kind)
    ours = ptkit.render(mesh, vtk_peer.ptkit_tf(colour, opacity, d), cam, backend="cpu", method="exact")
    alt_tau = -np.log(1 - o) / d  # 1 − (1 − o)^(l/D) = 1 − exp(−l·(−ln(1 − o))/D)
    alt = ptkit.render(mesh, ptkit.TF([(0, 1, 0.6, 0.2, alt_tau), (1, 1, 0.6, 0.2, alt_tau)]), cam, backend="cpu", method="exact")
    covered = ours[..., 3] > 0
    inner = covered & ~grow(~covered)  # away from the silhouette (coverage rules differ there)
    err = np.abs(theirs[inner] - ours[inner]).max()
    err_alt = np.abs(theirs[inner] - alt[inner]).max()
    print(f"{kind}: max |VTK − ptkit(τ = o/D)| = {err:.4f}, |VTK − ptkit(1 − (1 − o)^(l/D))| = {err_alt:.4f}")
    # VTK's picture is 8-bit (rounding: 0.5/255); the PT mapper also stores each vertex's
    # colour and opacity in 8 bits and interpolates them (up to 0.5/255 per channel and
    # 0.5/255 of opacity, times dα/do = l/D·e^{−τl} ≤ 1 here): 2/255 in all. With a
    # constant TF the integrators' tables hold the exact values.
    bound = 2.0 / 255
    if kind != "pt":
        # The ray caster samples its pixels off their centres: shifting the oracle's
        # camera, its picture fits best one pixel off along x + y (half a pixel in each, rays
        # through pixel corners, say; this tet cannot tell x from y)
        # (docs/peers.md). On this tet that moves α by at most |∇α|·(√2/2 px), with
        # |∇α| = τ·e^{−τl}·|∇l| ≤ τ·√2/s per pixel (l = 1 − x − y, s = 34.3 px/unit).
        s = (cam.height / 2) / cam.half_height
        bound += (o / d) * np.sqrt(2) / s * np.sqrt(2) / 2
    assert err <= bound
    # The other reading lies well outside that bound: the test tells the two apart.
    assert err_alt > 3 * bound
