#!/usr/bin/env bash
# Renders a fixed set of scenes with the GPU pipeline into DIR (EXR + pass-1 record dumps),
# so that a refactor can be checked bit for bit: run it before and after, then
# `cmp` every file (identical bytes) or `ptkit compare` a pair (max-abs 0).
# Usage: scripts/render_set.sh PTKIT_BINARY DIR
set -euo pipefail
bin=$1
out=$2
mkdir -p "$out"
r() { # name, then render arguments
  local name=$1
  shift
  "$bin" render --backend gpu "$@" --out "$out/$name.exr" >"$out/$name.log" 2>&1 ||
    { echo "FAILED: $name"; cat "$out/$name.log"; exit 1; }
}
for m in average-colour average-scalar partial-pre pre-integrated; do
  r "ml-$m" --method "$m" --size 128x128
  r "ml-$m-persp" --method "$m" --size 128x96 --perspective
  r "comb-$m" nasa:comb --method "$m" --size 256x256
  r "jit-$m" fixtures/meshes/jittered4.vtu --method "$m" --size 96x96 --azimuth 70
  r "ml5-$m" fixtures/meshes/ml5.vtk --method "$m" --size 96x96 --zoom 1.5
done
r comb-slab nasa:comb --order slab --size 192x192
r comb-mpvonc nasa:comb --order mpvonc --size 192x192
r comb-gpusort nasa:comb --sort gpu --size 192x192 --perspective
r comb-psi64 nasa:comb --psi-size 64 --size 192x192
r comb-tf-table nasa:comb --tf-table-size 17 --size 192x192 --method average-scalar
r comb-preset nasa:comb --tf fixtures/tf/paraview-preset.json --size 160x160
r tet nasa:comb --size 64x64 --dump-records "$out/comb-records.json" --zoom 4
r bluntfin nasa:bluntfin --size 200x150 --elevation -10
r post nasa:post --size 150x200 --method average-colour
r tetoff fixtures/meshes/tet.off --size 64x64 --azimuth 10
echo "rendered $(ls "$out"/*.exr | wc -l) images into $out"
