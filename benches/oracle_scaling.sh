#!/usr/bin/env bash
# How the oracle's exact render scales: image side 128..1024 on ML-59, and tet count
# 10 K..10 M (builtin:marschner-lobb:N, N = 13, 28, 59, 127) at 512², one run each:
#   benches/oracle_scaling.sh PTKIT OUTDIR
set -u
P=$1 OUT=$2
export PTKIT_NO_CACHE=1
mkdir -p "$OUT"
run() { # label args...
  local label=$1; shift
  /usr/bin/time -f "TIME %e %U %M" "$P" render "$@" --backend cpu --method exact --out "$OUT/x.exr" >/dev/null 2>"$OUT/err"
  echo "$label $(grep -o 'builtin:[^ ]* ([0-9]* tets)' "$OUT/err") $(grep -o 'in [0-9.]* s' "$OUT/err" | awk '{print "render_s="$2}') $(grep TIME "$OUT/err" | awk '{print "wall_s="$2" user_s="$3" rss_mb="int($4/1024)}')"
}
for s in 128 256 512 1024; do run size=$s builtin:marschner-lobb:59 --size ${s}x${s}; done
for n in 13 28 59 127; do run tets builtin:marschner-lobb:$n; done
