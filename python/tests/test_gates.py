"""check, fuzz and classify: the CLI's JSON documents as dicts; errors as exceptions."""

import os
import subprocess
import sys

import pytest

import ptkit


def test_check_quick_passes(tmp_path):
    doc = ptkit.check(quick=True, methods=["partial-pre"], out=str(tmp_path))
    assert doc["pass"] is True
    # One result per case, level and method: every case of the corpus was gated.
    assert doc["cases"] == len({r["case"] for r in doc["results"]}) > 400
    assert {r["level"] for r in doc["results"]} == {"L1", "L2", "draw", "sort"}
    assert (tmp_path / "check.json").is_file()
    assert doc["adapter"]


def test_check_errors_are_the_clis():
    with pytest.raises(ptkit.PtkitError, match="has no GPU implementation"):
        ptkit.check(quick=True, methods=["exact"])
    with pytest.raises(ptkit.PtkitError, match="unexpected argument"):
        ptkit.check(quick=True, bogus_flag=True)


def test_fuzz_document():
    doc = ptkit.fuzz(cases=300, seed=3, no_repro=True)
    assert doc["cases"] == 300 and doc["seed"] == 3
    assert doc["failures"] == [] and doc["gpu"] is None
    assert sum(f["cases"] for f in doc["families"]) == 300


def test_classify_table_and_one_tet():
    rows = ptkit.classify()
    assert len(rows) == 81
    # DESIGN.md: 50 of the 81 rows are realisable (8 + 6 + 24 + 12 by class).
    classes = [r["class"] for r in rows]
    assert sum(c in (1, 2, 3, 4) for c in classes) == 50
    one = ptkit.classify([0, 0, 10, 0, 0, 10, 3, 3])  # v3 inside the others: class 1
    assert one["agree"] is True and one["table"]["class"] == 1
    with pytest.raises(ptkit.PtkitError, match="expected 8 coordinates"):
        ptkit.classify([0, 0, 1])


def test_no_adapter_is_its_own_exception():
    # In a child process, so that the adapter name reaches wgpu before any context exists.
    code = (
        "import ptkit\n"
        "m = ptkit.Mesh.read('builtin:tet')\n"
        "tf = ptkit.TF.load('builtin:rainbow', m)\n"
        "try:\n"
        "    ptkit.render(m, tf, ptkit.Camera.fit(m, width=8, height=8), backend='gpu')\n"
        "except ptkit.NoAdapterError as e:\n"
        "    print('NoAdapterError:', e)\n"
    )
    env = dict(os.environ, WGPU_ADAPTER_NAME="no-such-adapter-ptkit-test")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert "NoAdapterError: no GPU adapter found" in out.stdout, out.stdout + out.stderr
    assert "mesa-vulkan-drivers" in out.stdout


def test_a_good_gpu_render_prints_nothing():
    # Mesa's device-select layer prints `error: XDG_RUNTIME_DIR …` where that variable is
    # unset; the package must keep a good run silent, on both streams.
    code = (
        "import ptkit\n"
        "m = ptkit.Mesh.read('builtin:tet')\n"
        "tf = ptkit.TF.load('builtin:rainbow', m)\n"
        "img = ptkit.render(m, tf, ptkit.Camera.fit(m, width=8, height=8), backend='gpu')\n"
        "assert img.shape == (8, 8, 4), img.shape\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("XDG_RUNTIME_DIR", "NODEVICE_SELECT")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout == "" and out.stderr == "", (out.stdout, out.stderr)
