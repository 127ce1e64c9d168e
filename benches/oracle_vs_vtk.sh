#!/usr/bin/env bash
# Oracle before/after and VTK's ray caster, alternating, ROUNDS rounds, one line each:
#   benches/oracle_vs_vtk.sh BEFORE_PTKIT AFTER_PTKIT VTK_PYTHON OUTDIR [ROUNDS]
# Meshes: ML-59 (975 560 tets) and the three NASA sets, 512², exact order and integral
# (`ptkit render --backend cpu --method exact`), VTK's default integrator; wall time, CPU
# seconds (user + system) and peak RSS from /usr/bin/time, the 1-minute load average
# before each run. PTKIT_NO_CACHE=1 (`render` does not use the cache, but
# be sure). Datasets from PTKIT_DATASETS.
set -u
BEFORE=$1 AFTER=$2 PY=$3 OUT=$4 ROUNDS=${5:-3}
HERE=$(cd "$(dirname "$0")" && pwd)
export PTKIT_NO_CACHE=1 VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow
mkdir -p "$OUT"
meshes="builtin:marschner-lobb:59 nasa:comb nasa:bluntfin nasa:post"
for m in $meshes; do
  n=${m##*:}; [ "$n" = 59 ] && n=ml59
  [ -f "$OUT/$n.vtu" ] || "$AFTER" convert "$m" "$OUT/$n.vtu" >/dev/null 2>&1
done
line() { # label mesh cmd...
  local label=$1 mesh=$2; shift 2
  local load; load=$(cut -d' ' -f1 /proc/loadavg)
  /usr/bin/time -f "TIME %e %U %S %M" "$@" >"$OUT/last.out" 2>"$OUT/last.err"
  local r; r=$(grep TIME "$OUT/last.err" | tail -1 | awk '{print "wall_s="$2" user_s="$3" cpu_s="$3+$4" rss_mb="int($5/1024)}')
  local extra=""
  [ "$label" = vtk ] && extra=$(grep -oE '"first_render(_cpu)?_s": [0-9.]*' "$OUT/last.out" | tr -d '" ' | tr : = | tr '\n' ' ')
  [ "$label" != vtk ] && extra=$(grep -o 'in [0-9.]* s' "$OUT/last.err" | awk '{print "render_s="$2}')
  echo "$label mesh=$mesh $r $extra load1=$load"
}
for round in $(seq 1 "$ROUNDS"); do
  for m in $meshes; do
    n=${m##*:}; [ "$n" = 59 ] && n=ml59
    line before "$n" "$BEFORE" render "$m" --backend cpu --method exact --out "$OUT/$n-before.exr"
    line after "$n" "$AFTER" render "$m" --backend cpu --method exact --out "$OUT/$n-after.exr"
    line vtk "$n" "$PY" "$HERE/vtk_raycast.py" "$OUT/$n.vtu" --integrator preint --threads 2
  done
done
