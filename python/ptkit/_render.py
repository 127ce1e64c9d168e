"""``render`` and ``compare``: ``ptkit render`` to an (H, W, 4) array, and ``ptkit
compare`` on two such arrays."""

from __future__ import annotations

import json
from typing import Any, Dict, Optional, Tuple

import numpy as np

from . import _ptkit
from ._arrays import ArrayLike
from ._camera import Camera
from ._mesh import Mesh
from ._ptkit import PtkitError
from ._tf import TF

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
