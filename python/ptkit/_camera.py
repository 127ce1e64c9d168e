"""``Camera``: ptkit's camera from a look-at, the CLI's default fit, its JSON form or a
``vtkCamera``."""

from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from . import _ptkit
from ._arrays import ArrayLike
from ._mesh import Mesh
from ._ptkit import PtkitError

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
