"""Shared fixtures of the ptkit Python tests (run by scripts/test-all.sh)."""

import os

import numpy as np
import pytest

import ptkit

# A positively oriented unit-corner tet and a scalar per vertex.
TET_POINTS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float32)
TET_CELLS = np.array([[0, 1, 2, 3]])


@pytest.fixture
def tet() -> ptkit.Mesh:
    return ptkit.Mesh(TET_POINTS, TET_CELLS, point_scalars=[0.0, 0.25, 0.5, 1.0])


def require(env: str) -> bool:
    """True where CI demands what a test needs (a skip would then hide a failure)."""
    return os.environ.get(env) == "1"
