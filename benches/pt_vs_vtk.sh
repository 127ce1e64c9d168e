#!/usr/bin/env bash
# ptkit's GPU frame against VTK's projected-tetrahedra mapper, side by side, on one scene:
#   benches/pt_vs_vtk.sh PTKIT VTK_PYTHON OUTDIR [MESH] [SIZES]
# MESH (default builtin:marschner-lobb:59, 975,560 tets) goes to a .vtu with `ptkit
# convert`, so both draw the same tets; the scene is `ptkit render`'s default
# (orthographic, azimuth 30°, elevation 20°, builtin:rainbow), which vtk_raycast.py
# rebuilds in VTK. Per size: `ptkit bench --frames 5` (partial-pre; its median frame) and
# VTK's median of 5 Render()s after the first; then the ratio VTK / ptkit (> 1: ptkit
# faster). Both on the same Mesa (lavapipe for ptkit, llvmpipe GL for VTK via EGL).
set -eu
PTKIT=$1 PY=$2 OUT=$3 MESH=${4:-builtin:marschner-lobb:59} SIZES=${5:-"64 512 1024"}
HERE=$(cd "$(dirname "$0")" && pwd)
export VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow NODEVICE_SELECT=1
mkdir -p "$OUT"
[ -f "$OUT/mesh.vtu" ] || "$PTKIT" convert "$MESH" "$OUT/mesh.vtu" >/dev/null
echo "mesh $MESH; load $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%6s %12s %12s %8s\n' size ptkit_s vtk_pt_s vtk/ptkit
for s in $SIZES; do
  "$PTKIT" bench "$MESH" --frames 5 --size "${s}x${s}" --json >"$OUT/ptkit-$s.json"
  p=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['variants'][0]['stages_s']['frame']['median'])" "$OUT/ptkit-$s.json")
  "$PY" "$HERE/vtk_raycast.py" "$OUT/mesh.vtu" --mapper pt --renders 6 --size "$s" >"$OUT/vtk-$s.json"
  v=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['median_after_first_s'])" "$OUT/vtk-$s.json")
  python3 -c "import sys; p,v=float(sys.argv[2]),float(sys.argv[3]); print('%6s %12.3f %12.3f %8.2f' % (sys.argv[1], p, v, v/p))" "$s" "$p" "$v"
done
