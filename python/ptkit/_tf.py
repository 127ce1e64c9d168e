"""``TF``: a transfer function from control points, a spec (built-in, ptkit TF file,
ParaView preset) or JSON."""

from __future__ import annotations

import json
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _ptkit
from ._mesh import Mesh
from ._ptkit import PtkitError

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
