"""``check``, ``fuzz`` and ``classify``: the CLI's gates with keyword arguments as its
flags, their ``--json`` documents as Python values."""

from __future__ import annotations

import json
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from . import _ptkit

def _argv(positional: Sequence[str], options: Mapping[str, Any]) -> List[str]:
    """Keyword arguments in the CLI's words: ``psi_size=256`` → ``--psi-size 256``,
    ``quick=True`` → ``--quick``, lists → comma-separated or repeated as the CLI takes
    them."""
    argv = [str(p) for p in positional]
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            argv.append(flag)
        elif isinstance(value, (list, tuple)):
            for v in value:
                argv += [flag, str(v)]
        else:
            argv += [flag, str(value)]
    return argv


def check(*meshes: str, **options: Any) -> Dict[str, Any]:
    """``ptkit check [MESHES...] --json`` as a dict (also written to
    ``<out>/check.json``); keyword arguments are the CLI's flags (``quick=True``,
    ``size=128``, ``methods=["partial-pre"]``, ``order="mpvonc"``, ``out="dir"``, ...).
    A failing gate is ``doc["pass"] == False``, not an exception."""
    return json.loads(_ptkit.check_json(_argv(meshes, options)))


def fuzz(**options: Any) -> Dict[str, Any]:
    """``ptkit fuzz --json`` as a dict; keyword arguments are the CLI's flags
    (``cases=1000``, ``seed=1``, ``family=["needle"]``, ``gpu=True``,
    ``no_repro=True``, ...). Failures are in ``doc["failures"]``."""
    return json.loads(_ptkit.fuzz_json(_argv((), options)))


def classify(coords: Optional[Sequence[float]] = None) -> Any:
    """``ptkit classify --json``: with no argument the 81-row table (a list of dicts);
    with eight screen coordinates x0 y0 .. x3 y3 (pixels, y down) one projected tet
    classified by the table path and by direct geometry (a dict with ``agree``)."""
    if coords is None:
        return json.loads(_ptkit.classify_json(["--table"]))
    c = [repr(float(x)) for x in np.asarray(coords, dtype=np.float64).reshape(-1)]
    return json.loads(_ptkit.classify_json(c))
