"""render against a closed form, the GPU path, compare, and the GIL."""

import threading
import time

import numpy as np
import pytest

import ptkit
from conftest import TET_CELLS, TET_POINTS

K = np.array([1.0, 0.5, 0.25])
TAU = 1.5  # extinction per world unit


def constant_tf() -> ptkit.TF:
    return ptkit.TF([(0.0, *K, TAU), (1.0, *K, TAU)])


def slab_camera(width=32, height=24):
    # Looks down −z at the corner tet x, y, z ≥ 0, x + y + z ≤ 1; pixel centres avoid the
    # faces x = 0 and y = 0 (parallel to the rays), where the thickness jumps.
    return ptkit.Camera((0.3, 0.3, 5.0), (0.3, 0.3, 0.0), (0, 1, 0), width, height, half_height=0.7)


def closed_form(cam) -> np.ndarray:
    """A constant TF over a ray of length l: alpha = 1 − e^{−τl}, C = k·alpha; along −z the
    corner tet is l = 1 − x − y thick where x, y ≥ 0."""
    w, h = cam.width, cam.height
    s = (h / 2) / cam.half_height
    i, j = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    x = cam.eye[0] + (i - w / 2) / s
    y = cam.eye[1] + (h / 2 - j) / s
    inside = (x >= 0) & (y >= 0)
    l = np.where(inside, np.clip(1 - x - y, 0, None), 0.0)
    alpha = 1 - np.exp(-TAU * l)
    return np.dstack([K[0] * alpha, K[1] * alpha, K[2] * alpha, alpha])


@pytest.mark.parametrize("method", ["exact", "partial-pre", "average-colour", "average-scalar"])
def test_oracle_matches_the_closed_form(method):
    mesh = ptkit.Mesh(TET_POINTS, TET_CELLS, point_scalars=[0.0, 0.3, 0.6, 1.0])
    cam = slab_camera()
    img = ptkit.render(mesh, constant_tf(), cam, backend="cpu", method=method)
    assert img.shape == (24, 32, 4) and img.dtype == np.float32
    truth = closed_form(cam)
    # With τ and k constant every one of these methods is exact; what is left is the f64
    # result stored as f32 (half an ulp, 3e-8 near 1) and f64 clipping (1e-15).
    np.testing.assert_allclose(img, truth, rtol=0, atol=1e-7)
    assert (truth[..., 3] > 0).sum() > 100  # the tet covers a real part of the picture


def test_render_summary_and_bad_arguments(tet):
    img, summary = ptkit.render(tet, constant_tf(), slab_camera(), method="exact", return_summary=True)
    assert summary["tets"] == 1 and summary["method"] == "exact"
    with pytest.raises(ptkit.PtkitError, match="--method exact is the oracle's"):
        ptkit.render(tet, constant_tf(), slab_camera(), backend="gpu", method="exact")
    with pytest.raises(ptkit.PtkitError, match="invalid backend `tpu`"):
        ptkit.render(tet, constant_tf(), slab_camera(), backend="tpu")
    with pytest.raises(ptkit.PtkitError, match="(?i)method"):
        ptkit.render(tet, constant_tf(), slab_camera(), method="magic")


def test_gpu_render_matches_the_closed_form():
    mesh = ptkit.Mesh(TET_POINTS, TET_CELLS, point_scalars=[0.0, 0.3, 0.6, 1.0])
    cam = slab_camera()
    img = ptkit.render(mesh, constant_tf(), cam, backend="gpu", method="average-colour")
    truth = closed_form(cam)
    # Away from the projected edges (coverage rules may differ there by a pixel) the GPU's
    # f32 thickness interpolation is within ~1e-6 of the tet's size; times dα/dl ≤ τ = 1.5
    # that is 2e-6, and 1e-5 leaves room for f32 exp and the blend.
    interior = np.zeros(truth.shape[:2], bool)
    core = truth[..., 3] > 0
    interior[1:-1, 1:-1] = core[1:-1, 1:-1] & core[:-2, 1:-1] & core[2:, 1:-1] & core[1:-1, :-2] & core[1:-1, 2:]
    outside = ~core
    outside[1:-1, 1:-1] &= ~(core[:-2, 1:-1] | core[2:, 1:-1] | core[1:-1, :-2] | core[1:-1, 2:])
    assert np.abs(img[interior] - truth[interior]).max() < 1e-5
    assert np.abs(img[outside]).max() == 0.0


def test_compare_metrics_and_heat_map():
    a = np.zeros((8, 10, 4), np.float32)
    same, heat = ptkit.compare(a, a)
    assert same["metrics"]["overall"]["max_abs"] == 0.0 and same["metrics"]["psnr_db"] is None
    b = a.copy()
    b[3, 7] = [0.5, 0.0, 0.0, 0.25]
    doc, heat = ptkit.compare(a, b)
    m = doc["metrics"]
    assert m["overall"]["max_abs"] == 0.5
    assert (m["worst"]["x"], m["worst"]["y"]) == (7, 3)
    assert m["over_threshold"] == 1
    assert doc["error_map"].shape == (8, 10) and doc["error_map"][3, 7] == 0.5
    assert heat.shape == (8, 10, 3) and heat.dtype == np.uint8
    # Zero error is black; the largest is magma's brightest entry (scale = largest error).
    assert heat[0, 0].tolist() == [0, 0, 0] and heat[3, 7].sum() > 600
    assert doc["flip"]["max"] > 0
    with pytest.raises(ptkit.PtkitError, match="image sizes differ"):
        ptkit.compare(a, np.zeros((8, 11, 4), np.float32))


def test_the_gil_is_released_while_rust_renders():
    mesh = ptkit.Mesh.read("builtin:marschner-lobb")
    tf = ptkit.TF.load("builtin:rainbow", mesh)
    cam = ptkit.Camera.fit(mesh, width=96, height=96)
    done = threading.Event()
    elapsed = []

    def work():
        t = time.perf_counter()
        ptkit.render(mesh, tf, cam, backend="cpu", method="exact")
        elapsed.append(time.perf_counter() - t)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    th.join()
    # A render that held the GIL would leave this loop no turn until it returned; with
    # the GIL released the main thread ticks about once a millisecond throughout.
    assert elapsed[0] > 0.05
    assert ticks >= 0.25 * elapsed[0] / 0.001, (ticks, elapsed)
