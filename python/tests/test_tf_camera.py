"""Transfer functions (control points, ParaView presets, ptkit JSON, built-ins) and
cameras (ptkit's own, fitted, JSON, VTK's numbers)."""

import json
import math

import numpy as np
import pytest

import ptkit


def test_control_points_and_eval():
    tf = ptkit.TF([(0, 1, 0, 0, 2.0), (1, 0, 0, 1, 4.0)])
    assert tf.domain == (0.0, 1.0)
    k, tau = tf.eval(0.25)
    assert k == pytest.approx((0.75, 0.0, 0.25)) and tau == pytest.approx(2.5)
    # Dicts are accepted too, and the JSON round-trips.
    again = ptkit.TF.from_json(tf.to_json())
    assert again.points == tf.points


def test_opacity_per_unit_distance_is_vtk_tau():
    # VTK's rule: tau = opacity / unit distance.
    tf = ptkit.TF([(0, 1, 1, 1, 0.5), (1, 1, 1, 1, 0.25)], tau_mode="opacity_per_unit_distance", unit_distance=0.5)
    assert [p[4] for p in tf.points] == pytest.approx([1.0, 0.5])


def test_bad_control_points_carry_the_cli_message():
    with pytest.raises(ptkit.PtkitError, match="(?i)sort|increas|order"):
        ptkit.TF([(1, 1, 1, 1, 1), (0, 1, 1, 1, 1)])
    with pytest.raises(ptkit.PtkitError, match="(?i)negative|tau"):
        ptkit.TF([(0, 1, 1, 1, -1), (1, 1, 1, 1, 1)])


def test_builtin_unit_distance_rule_is_the_clis(tet):
    # Built-ins default to diagonal / 4 (ptkit render's rule); an explicit D overrides.
    d = math.sqrt(3) / 4
    auto = ptkit.TF.load("builtin:grey-ramp", tet)
    explicit = ptkit.TF.load("builtin:grey-ramp", tet, unit_distance=d)
    np.testing.assert_allclose(np.array(auto.points), np.array(explicit.points))
    one = ptkit.TF.load("builtin:grey-ramp", tet, unit_distance=1.0)
    assert [p[4] for p in auto.points] == pytest.approx([p[4] / d for p in one.points])
    with pytest.raises(ptkit.PtkitError, match="unknown built-in TF"):
        ptkit.TF.load("builtin:nope", tet)


def test_paraview_preset(tmp_path):
    preset = {
        "Name": "two",
        "RGBPoints": [0.0, 1, 0, 0, 10.0, 0, 0, 1],
        "Points": [0.0, 0.2, 0.5, 0.0, 10.0, 0.8, 0.5, 0.0],
    }
    tf = ptkit.TF.paraview(preset, unit_distance=2.0)
    taus = [p[4] for p in tf.points]
    assert taus[0] == pytest.approx(0.1) and taus[-1] == pytest.approx(0.4)
    # From a file, with the `FILE.json#Name` pick of a preset list; files default to D = 1.
    path = tmp_path / "presets.json"
    path.write_text(json.dumps([{"Name": "other", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}, preset]))
    from_file = ptkit.TF.paraview(f"{path}#two", scalar_range=(0.0, 10.0))
    assert [p[4] for p in from_file.points][-1] == pytest.approx(0.8)


def test_camera_look_at_and_project():
    cam = ptkit.Camera((0, 0, 5), (0, 0, 0), (0, 1, 0), 40, 20, half_height=2.0)
    assert cam.kind == "orthographic" and cam.right == pytest.approx([1, 0, 0])
    # Orthographic: x = W/2 + x_world·s, y = H/2 − y_world·s, s = (H/2)/half_height.
    p = cam.project([[1.0, 0.5, 0.0]])
    assert p[0] == pytest.approx([20 + 5.0, 10 - 2.5, 5.0])
    back = ptkit.Camera.from_json(cam.to_json())
    assert back.to_json() == cam.to_json()
    with pytest.raises(ptkit.PtkitError, match="exactly one of"):
        ptkit.Camera((0, 0, 5), (0, 0, 0), (0, 1, 0), 4, 4)
    with pytest.raises(ptkit.PtkitError, match="impossible"):
        cam.with_size(0, 10)


def test_fit_is_the_clis_default_view(tet):
    cam = ptkit.Camera.fit(tet, width=64, height=32)
    assert (cam.width, cam.height, cam.kind) == (64, 32, "orthographic")
    # The bounding sphere (radius √3/2) fills the shorter side at zoom 1.
    assert cam.half_height == pytest.approx(math.sqrt(3) / 2)
    persp = ptkit.Camera.fit(tet, perspective=True)
    assert persp.fov_y_deg == pytest.approx(30.0)


def test_from_vtk_frame_and_projection():
    # VTK: direction of projection = focal − position; right = dop × up, up re-orthogonalised.
    cam = ptkit.Camera.from_vtk((0, 0, 10), (0, 0, 0), (0, 1, 0.5), view_angle=30.0, width=64, height=48)
    assert cam.forward == pytest.approx([0, 0, -1])
    assert cam.up == pytest.approx([0, 1, 0])
    assert cam.right == pytest.approx([1, 0, 0])
    assert cam.fov_y_deg == pytest.approx(30.0)
    ortho = ptkit.Camera.from_vtk((1, 2, 3), (1, 2, 0), (0, 1, 0), parallel_scale=2.5, width=10, height=20)
    assert ortho.half_height == pytest.approx(2.5)
    # A horizontal view angle spans the width: tan(fov_y/2) = tan(fov_x/2)·H/W.
    h = ptkit.Camera.from_vtk((0, 0, 10), (0, 0, 0), (0, 1, 0), view_angle=40.0, width=80, height=40, horizontal_view_angle=True)
    assert math.tan(math.radians(h.fov_y_deg) / 2) == pytest.approx(math.tan(math.radians(20)) / 2)
    with pytest.raises(ptkit.PtkitError, match="parallel to the direction of projection"):
        ptkit.Camera.from_vtk((0, 0, 10), (0, 0, 0), (0, 0, 1), view_angle=30.0)
    with pytest.raises(ptkit.PtkitError, match="coincide"):
        ptkit.Camera.from_vtk((0, 0, 0), (0, 0, 0), (0, 1, 0), view_angle=30.0)


def test_from_vtk_camera_duck_typed():
    class FakeVtkCamera:
        def GetPosition(self): return (0.0, 0.0, 7.0)
        def GetFocalPoint(self): return (0.0, 0.0, 0.0)
        def GetViewUp(self): return (0.0, 1.0, 0.0)
        def GetParallelProjection(self): return 1
        def GetParallelScale(self): return 1.5
        def GetViewAngle(self): return 30.0
        def GetWindowCenter(self): return (0.0, 0.0)

    cam = ptkit.Camera.from_vtk_camera(FakeVtkCamera(), 30, 20)
    assert cam.half_height == pytest.approx(1.5) and cam.eye == pytest.approx([0, 0, 7])

    class Shifted(FakeVtkCamera):
        def GetWindowCenter(self): return (0.5, 0.0)

    with pytest.raises(ptkit.PtkitError, match="WindowCenter"):
        ptkit.Camera.from_vtk_camera(Shifted(), 30, 20)
