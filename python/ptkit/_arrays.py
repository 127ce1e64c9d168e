"""numpy input in the dtypes and shapes ``_ptkit`` takes: data arrays as (n, components)
float64, indices as int64 (integral floats allowed, anything else an error naming its
element), and VTK's legacy cell layout as offsets and connectivity."""

from __future__ import annotations

from typing import Any, List, Mapping, Optional, Tuple

import numpy as np

from ._ptkit import PtkitError

ArrayLike = Any


def _columns(name: str, a: ArrayLike, n: int, what: str) -> Tuple[str, np.ndarray]:
    """A data array as (n, components) float64, the shape ptkit's readers hold."""
    v = np.asarray(a, dtype=np.float64)
    if v.ndim == 1:
        v = v.reshape(-1, 1)
    elif v.ndim > 2:
        v = v.reshape(v.shape[0], -1)
    if v.shape[0] != n:
        raise PtkitError(f"{what}: array `{name}` has {v.shape[0]} tuples, expected {n}")
    return name, np.ascontiguousarray(v)


def _data(d: Optional[Mapping[str, ArrayLike]], n: int, what: str) -> List[Tuple[str, np.ndarray]]:
    return [_columns(str(k), v, n, what) for k, v in (d or {}).items()]


def _indices(a: ArrayLike, name: str, what: str, width: int = 0) -> np.ndarray:
    """``a`` as int64 indices. Integers pass; floats pass only where every value is an
    integer (a fractional, NaN, infinite or out-of-range value is an error naming its
    element: tet and vertex where ``width`` gives the row length, else the entry)."""
    x = np.asarray(a)
    if x.dtype.kind in "iu":
        return x.astype(np.int64, copy=False)
    if x.dtype.kind != "f":
        raise PtkitError(f"{what}: {name} must be integer indices, got dtype {x.dtype}")
    flat = x.reshape(-1)
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(flat) | (flat != np.floor(flat)) | (np.abs(flat) > 2.0**53)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        where = f"tet {k // width}, vertex {k % width}" if width else f"entry {k}"
        raise PtkitError(f"{what}: {name} {where} is {float(flat[k])!r}, which is not an integer index")
    return x.astype(np.int64)


def _legacy_cells(c: np.ndarray, ncells: int, what: str) -> Tuple[np.ndarray, np.ndarray]:
    """VTK's legacy cell array ``[n, ids..., n, ids...]`` → (offsets, connectivity)."""
    offs = np.empty(ncells + 1, dtype=np.int64)
    keep = np.ones(c.shape[0], dtype=bool)
    pos, total = 0, 0
    for i in range(ncells):
        if pos >= c.shape[0]:
            raise PtkitError(f"{what}: cell array ends at cell {i} of {ncells}")
        n = int(c[pos])
        if n < 0 or pos + 1 + n > c.shape[0]:
            raise PtkitError(f"{what}: cell {i}: count {n} runs past the cell array")
        keep[pos] = False
        offs[i] = total
        total += n
        pos += 1 + n
    offs[ncells] = total
    if pos != c.shape[0]:
        raise PtkitError(f"{what}: {c.shape[0] - pos} values after the last of {ncells} cells")
    return offs, c[keep]
