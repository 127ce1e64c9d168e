"""ptkit for Python: GPU Projected Tetrahedra checked against an exact CPU oracle.

numpy in and out, the same library code as the ``ptkit`` command line (no second
implementation): meshes from arrays, VTK-style cells, meshio, PyVista or any file ptkit
reads; transfer functions; cameras, including VTK's; ``render``, ``compare``,
``check``, ``fuzz`` and ``classify``. The GIL is released while Rust works, and errors
are :class:`PtkitError` carrying the CLI's message. See ``docs/python.md``.
"""

from __future__ import annotations

# `_ptkit` is the first import, before the submodules load numpy: its module init sets
# `XDG_RUNTIME_DIR` where it is unset (`quiet_wayland_probe`, src/gpu/headless.rs), so
# Mesa's device-select layer prints no false `error: XDG_RUNTIME_DIR …` line when a GPU
# adapter is enumerated, and the environment is process-wide: the earlier it is set, the
# fewer threads can be reading it.
from . import _ptkit
from ._ptkit import NoAdapterError, PtkitError
from ._arrays import ArrayLike  # noqa: F401 (public, outside __all__)
from ._camera import Camera, Vec3  # noqa: F401
from ._gates import check, classify, fuzz
from ._mesh import VTK_HEXAHEDRON, VTK_PYRAMID, VTK_TET, VTK_VOXEL, VTK_WEDGE, Mesh  # noqa: F401
from ._render import compare, render
from ._tf import TF, ControlPoint  # noqa: F401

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

# The public classes and functions are documented and imported as `ptkit.NAME`, and
# their `__module__` says so (in repr, help and pickling by reference) rather than
# naming the private module that defines them.
for _public in (Mesh, TF, Camera, render, compare, check, fuzz, classify):
    _public.__module__ = __name__
del _public
