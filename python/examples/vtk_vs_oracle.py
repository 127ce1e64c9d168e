#!/usr/bin/env python3
"""VTK 9.7's volume renderers measured against the exact volume-rendering integral.

For each mesh it renders, under one camera and one transfer function:

* the truth: ptkit's f64 oracle, exact integration of the TF's control points, exact
  per-ray order;
* VTK's projected-tetrahedra mapper and its ray-cast mapper with each of its four ray
  integrators (homogeneous, linear, partial pre-integration, pre-integration),
  offscreen through EGL, each in its own process so that a crash is reported, not
  fatal;
* ptkit's GPU pipeline with each of its methods (wgpu; lavapipe where there is no GPU);

and prints each picture's error against the truth and each VTK picture's against each
of ptkit's methods. The TF is stated as VTK states it (colour, scalar opacity, unit
distance) and translated by ``ptkit.vtk_peer.ptkit_tf`` (τ = opacity / unit distance,
checked first on one tetrahedron: ``--probe``).

    python vtk_vs_oracle.py nasa:comb --size 512 --out docs/peers

writes ``<out>/<name>.png`` (pictures over heat maps of |picture − truth|) and
``<out>/results.json``; ``--markdown FILE`` writes the table as Markdown.
"""

from __future__ import annotations

import argparse
import json
import os
import struct
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import numpy as np

import ptkit
from ptkit import vtk_peer

GPU_METHODS = ["average-colour", "average-scalar", "partial-pre", "pre-integrated"]
HEAT_SCALE = 0.1  # error shown at full brightness in every heat map (linear RGBA units)


def vtk_tf(mesh: ptkit.Mesh):
    """The TF of the comparison in VTK's terms: ptkit's built-in rainbow (colour and
    opacity control points on the mesh's scalar range) with unit distance = the
    bounding-box diagonal / 4 (ptkit's default for built-ins)."""
    lo, hi = np.array(mesh.bounds[0]), np.array(mesh.bounds[1])
    d = float(np.linalg.norm(hi - lo)) / 4
    per_unit = ptkit.TF.load("builtin:rainbow", mesh, unit_distance=1.0)  # τ = opacity
    colour = [(s, r, g, b) for s, r, g, b, _ in per_unit.points]
    opacity = [(s, o) for s, _r, _g, _b, o in per_unit.points]
    return colour, opacity, d


def camera_for(mesh: ptkit.Mesh, size: int) -> ptkit.Camera:
    return ptkit.Camera.fit(mesh, width=size, height=size)


def vtk_worker(spec: str, kind: str, size: int, out: str) -> None:
    mesh = ptkit.Mesh.read(spec)
    colour, opacity, d = vtk_tf(mesh)
    t = time.perf_counter()
    img = vtk_peer.render_vtk(vtk_peer.vtk_grid(mesh), vtk_peer.volume_property(colour, opacity, d), camera_for(mesh, size), kind)
    np.save(out, img)
    print(json.dumps({"seconds": time.perf_counter() - t}))


def run_vtk(spec: str, kind: str, size: int, timeout: float):
    """VTK's picture in a child process: (image or None, seconds, what went wrong)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "img.npy")
        try:
            p = subprocess.run(
                [sys.executable, __file__, "--vtk-worker", spec, kind, str(size), out],
                capture_output=True, text=True, timeout=timeout,
            )
        except subprocess.TimeoutExpired:
            return None, timeout, f"no picture within {timeout:.0f} s"
        if p.returncode != 0:
            sig = f"signal {-p.returncode}" if p.returncode < 0 else f"exit {p.returncode}"
            tail = (p.stderr or p.stdout).strip().splitlines()[-1:] or [""]
            return None, 0.0, f"crashed ({sig}) {tail[0][:120]}"
        secs = json.loads(p.stdout.strip().splitlines()[-1])["seconds"]
        return np.load(out), secs, ""


def metrics(truth: np.ndarray, img: np.ndarray) -> dict:
    doc, heat = ptkit.compare(truth, img, heat_scale=HEAT_SCALE)
    m = doc["metrics"]
    return {
        "max_abs": m["overall"]["max_abs"],
        "rmse": m["overall"]["rmse"],
        "psnr_db": m["psnr_db"],
        "flip_mean": doc["flip"]["mean"] if doc["flip"] else None,
        "heat": heat,
    }


def anomalies(img: np.ndarray) -> str:
    """What a premultiplied picture must not hold: negative values, colour above
    opacity (k ≤ 1 per channel), opacity above 1."""
    notes = []
    if (img < 0).any():
        notes.append(f"{int((img < 0).any(axis=2).sum())} px negative")
    over = (img[..., :3] > img[..., 3:4] + 1.5 / 255).any(axis=2)
    if over.any():
        notes.append(f"{int(over.sum())} px colour > alpha")
    if (img[..., 3] > 1).any():
        notes.append(f"{int((img[..., 3] > 1).sum())} px alpha > 1")
    return "; ".join(notes)


def display(img: np.ndarray) -> np.ndarray:
    """Composited over black, sRGB-encoded, 8-bit (what a person sees)."""
    c = np.clip(img[..., :3], 0, 1)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return (s * 255 + 0.5).astype(np.uint8)


def half(rgb: np.ndarray) -> np.ndarray:
    h, w = rgb.shape[0] // 2 * 2, rgb.shape[1] // 2 * 2
    r = rgb[:h, :w].astype(np.float32)
    return ((r[0::2, 0::2] + r[1::2, 0::2] + r[0::2, 1::2] + r[1::2, 1::2]) / 4 + 0.5).astype(np.uint8)


def write_png(path: Path, rgb: np.ndarray) -> None:
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    path.write_bytes(
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw, 9))
        + chunk(b"IEND", b"")
    )


def probe(size: int = 64) -> list:
    """The TF translation on one tetrahedron: VTK's α against both readings."""
    mesh = ptkit.Mesh(
        np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float32), [[0, 1, 2, 3]],
        point_scalars=[0.0, 0.3, 0.6, 1.0],
    )
    cam = ptkit.Camera((0.3, 0.3, 5.0), (0.3, 0.3, 0.0), (0, 1, 0), size, size * 3 // 4, half_height=0.7)
    rows = []
    for o, d in ((0.6, 0.5), (0.2, 2.0), (1.2, 1.0)):
        colour = [(0.0, 1.0, 0.6, 0.2), (1.0, 1.0, 0.6, 0.2)]
        opacity = [(0.0, o), (1.0, o)]
        ours = ptkit.render(mesh, vtk_peer.ptkit_tf(colour, opacity, d), cam, method="exact")
        alt = None
        if o < 1:
            t = -np.log(1 - o) / d
            alt = ptkit.render(mesh, ptkit.TF([(0, 1, 0.6, 0.2, t), (1, 1, 0.6, 0.2, t)]), cam, method="exact")
        cov = ours[..., 3] > 0
        inner = cov.copy()
        inner[1:-1, 1:-1] &= cov[:-2, 1:-1] & cov[2:, 1:-1] & cov[1:-1, :-2] & cov[1:-1, 2:]
        inner[[0, -1], :] = False
        inner[:, [0, -1]] = False
        for kind in vtk_peer.mappers():
            theirs = vtk_peer.render_vtk(vtk_peer.vtk_grid(mesh), vtk_peer.volume_property(colour, opacity, d), cam, kind)
            rows.append({
                "opacity": o, "unit_distance": d, "mapper": kind,
                "err_extinction": float(np.abs(theirs[inner] - ours[inner]).max()),
                "err_opacity_correction": None if alt is None else float(np.abs(theirs[inner] - alt[inner]).max()),
                "vtk_alpha_max": float(theirs[..., 3].max()), "ptkit_alpha_max": float(ours[..., 3].max()),
            })
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("meshes", nargs="*", default=["nasa:bluntfin", "nasa:comb", "nasa:post"])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--out", type=Path, default=Path("vtk-vs-oracle"))
    ap.add_argument("--markdown", type=Path)
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per VTK picture")
    ap.add_argument("--no-gpu", action="store_true")
    ap.add_argument("--probe", action="store_true", help="only the one-tet check of the TF translation")
    ap.add_argument("--vtk-worker", nargs=4, metavar=("SPEC", "KIND", "SIZE", "OUT"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.vtk_worker:
        spec, kind, size, out = a.vtk_worker
        vtk_worker(spec, kind, int(size), out)
        return 0

    import vtk

    print(f"ptkit {ptkit.__version__}, VTK {vtk.vtkVersion.GetVTKVersion()}, window {os.environ['VTK_DEFAULT_OPENGL_WINDOW']}")
    print("\nTF translation on one tet (max |VTK − ptkit| off the silhouette; VTK is 8-bit):")
    print(f"{'o':>5} {'D':>5} {'mapper':<26} {'τ = o/D':>9} {'1-(1-o)^(l/D)':>14} {'VTK α max':>10} {'ptkit α max':>12}")
    probe_rows = probe()
    for r in probe_rows:
        alt = "-" if r["err_opacity_correction"] is None else f"{r['err_opacity_correction']:.4f}"
        print(f"{r['opacity']:>5} {r['unit_distance']:>5} {r['mapper']:<26} {r['err_extinction']:>9.4f} {alt:>14} "
              f"{r['vtk_alpha_max']:>10.4f} {r['ptkit_alpha_max']:>12.4f}")
    if a.probe:
        return 0

    a.out.mkdir(parents=True, exist_ok=True)
    results = {"size": a.size, "vtk": vtk.vtkVersion.GetVTKVersion(), "heat_scale": HEAT_SCALE, "probe": probe_rows, "meshes": []}
    for spec in a.meshes:
        mesh = ptkit.Mesh.read(spec)
        colour, opacity, d = vtk_tf(mesh)
        tf = vtk_peer.ptkit_tf(colour, opacity, d)
        cam = camera_for(mesh, a.size)
        print(f"\n{spec}: {mesh.num_tets} tets, {a.size}x{a.size}, unit distance {d:.4g}")
        t = time.perf_counter()
        truth = ptkit.render(mesh, tf, cam, backend="cpu", method="exact", tf_control_points=True)
        pictures = [("exact (ptkit oracle)", truth, time.perf_counter() - t, "")]
        ours = {}
        if not a.no_gpu:
            for m in GPU_METHODS:
                t = time.perf_counter()
                img, summary = ptkit.render(mesh, tf, cam, backend="gpu", method=m, return_summary=True)
                ours[m] = img
                pictures.append((f"ptkit GPU {m}", img, time.perf_counter() - t, ""))
            adapter = summary.get("adapter", {})
        for kind in vtk_peer.mappers():
            img, secs, err = run_vtk(spec, kind, a.size, a.timeout)
            label = "VTK PT" if kind == "pt" else f"VTK ray cast {kind.split(':')[1]}"
            pictures.append((label, img, secs, err))
        rows = []
        header = f"{'renderer':<30} {'max-abs':>8} {'RMSE':>9} {'PSNR':>7} {'FLIP':>7} {'s':>7}"
        header += "".join(f" {('RMSE vs ' + m)[:22]:>22}" for m in ours)
        print(header)
        tiles, heats = [], []
        for label, img, secs, err in pictures:
            row = {"renderer": label, "seconds": secs, "error": err}
            if img is None:
                print(f"{label:<30} {err}")
                rows.append(row)
                continue
            mt = metrics(truth, img)
            row.update({k: v for k, v in mt.items() if k != "heat"})
            row["anomalies"] = anomalies(img)
            row["vs_ptkit_rmse"] = {m: metrics(o, img)["rmse"] for m, o in ours.items()} if label.startswith("VTK") else {}
            psnr = "inf" if mt["psnr_db"] is None else f"{mt['psnr_db']:.1f}"
            line = f"{label:<30} {mt['max_abs']:>8.4f} {mt['rmse']:>9.5f} {psnr:>7} {mt['flip_mean'] or 0:>7.4f} {secs:>7.1f}"
            line += "".join(f" {row['vs_ptkit_rmse'][m]:>22.5f}" for m in row["vs_ptkit_rmse"])
            if row["anomalies"]:
                line += f"  [{row['anomalies']}]"
            print(line)
            rows.append(row)
            tiles.append(half(display(img)))
            heats.append(half(mt["heat"]))
        name = spec.replace(":", "_")
        write_png(a.out / f"{name}.png", np.vstack([np.hstack(tiles), np.hstack(heats)]))
        results["meshes"].append({
            "mesh": spec, "tets": mesh.num_tets, "unit_distance": d, "rows": rows,
            "labels": [r["renderer"] for r in rows if "rmse" in r], "png": f"{name}.png",
            "adapter": None if a.no_gpu else adapter,
        })
    (a.out / "results.json").write_text(json.dumps(results, indent=1))
    if a.markdown:
        a.markdown.write_text(markdown(results))
    return 0


def markdown(results: dict) -> str:
    out = []
    for m in results["meshes"]:
        out.append(f"### {m['mesh']} ({m['tets']:,} tets, unit distance {m['unit_distance']:.4g})\n")
        ours = [r["renderer"].removeprefix("ptkit GPU ") for r in m["rows"] if r["renderer"].startswith("ptkit GPU")]
        out.append("| renderer | max-abs | RMSE | PSNR (dB) | FLIP | seconds | " + " | ".join(f"RMSE vs {o}" for o in ours) + " | notes |")
        out.append("|---|---:|---:|---:|---:|---:|" + "---:|" * len(ours) + "---|")
        for r in m["rows"]:
            if "rmse" not in r:
                out.append(f"| {r['renderer']} | – | – | – | – | – |" + " – |" * len(ours) + f" {r['error']} |")
                continue
            psnr = "∞" if r["psnr_db"] is None else f"{r['psnr_db']:.1f}"
            vs = " | ".join(f"{r['vs_ptkit_rmse'][o]:.5f}" if o in r["vs_ptkit_rmse"] else "–" for o in ours)
            flip = "–" if r["flip_mean"] is None else f"{r['flip_mean']:.4f}"
            out.append(f"| {r['renderer']} | {r['max_abs']:.4f} | {r['rmse']:.5f} | {psnr} | {flip} | {r['seconds']:.1f} | {vs} | {r['anomalies']} |")
        out.append(f"\n![{m['mesh']}](peers/{m['png']})\n")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    sys.exit(main())
