#!/usr/bin/env bash
# Time and peak memory against tet count, builtin:marschner-lobb:N at 512², `ptkit
# render`'s default scene (partial-pre for the GPU, the exact method for the oracle):
#   benches/scale.sh PTKIT OUTDIR [NS] [FLOOR_NS]
# Per N: `ptkit render --backend gpu` and `--backend cpu --method exact` (each its own
# process, so its peak RSS is its own; PTKIT_NO_CACHE=1), and for FLOOR_NS (default:
# the largest N) `ptkit bench --floor --frames 1`: pass 2 against its floor in one
# process. Prints one row per N; the JSON of every run stays in OUTDIR.
set -u
P=$1 OUT=$2 NS=${3:-"13 28 59 127 193"}
FLOOR_NS=${4:-${NS##* }}
export PTKIT_NO_CACHE=1 NODEVICE_SELECT=1
mkdir -p "$OUT"
echo "$("$P" --version); load $(cut -d' ' -f1-3 /proc/loadavg)"
# run NAME ARGS...: ARGS under /usr/bin/time, JSON to OUT/NAME.json, "wall_s rss_kb".
run() {
  local name=$1
  shift
  /usr/bin/time -f "%e %M" -o "$OUT/$name.time" "$P" "$@" --json >"$OUT/$name.json" 2>"$OUT/$name.err" ||
    { echo "$name failed: $(tail -3 "$OUT/$name.err")" >&2; return 1; }
}
printf '%4s %11s %9s %9s %9s %9s %9s %9s\n' N tets gpu_s gpu_B/tet pass2_s cpu_s cpu_B/tet gpu/cpu
for n in $NS; do
  m=builtin:marschner-lobb:$n
  run gpu-$n render "$m" --backend gpu --size 512x512 --out "$OUT/gpu-$n.exr" || continue
  run cpu-$n render "$m" --backend cpu --method exact --size 512x512 --out "$OUT/cpu-$n.exr" || continue
  python3 - "$OUT" "$n" <<'EOF'
import json, sys
out, n = sys.argv[1], sys.argv[2]
def load(name):
    j = json.load(open(f"{out}/{name}-{n}.json"))
    wall, kb = open(f"{out}/{name}-{n}.time").read().split()
    return j, float(wall), int(kb) * 1024
g, gw, grss = load("gpu")
c, cw, crss = load("cpu")
t = g["tets"]
print("%4s %11d %9.2f %9.1f %9.2f %9.2f %9.1f %9.2f" % (
    n, t, g["seconds"], grss / t, g["timings"]["pass2"], c["seconds"], crss / t,
    g["seconds"] / c["seconds"]))
EOF
done
for n in $FLOOR_NS; do
  run floor-$n bench builtin:marschner-lobb:$n --floor --frames 1 --size 512x512 || continue
  python3 - "$OUT" "$n" <<'EOF'
import json, sys
out, n = sys.argv[1], sys.argv[2]
j = json.load(open(f"{out}/floor-{n}.json"))
wall, kb = open(f"{out}/floor-{n}.time").read().split()
tets = j["tets"]
print(f"floor N={n} ({tets} tets, {j['chunks']} chunks): bench process peak RSS "
      f"{int(kb) * 1024 / tets:.1f} B/tet, {float(wall):.0f} s")
for v, r in zip(j["variants"], j["floor"]):
    print("  %-18s frame %8.2f s  pass 2 %8.2f s = %5.2fx floor (wall), %5.2fx (device clock)" % (
        r["name"], v["stages_s"]["frame"]["median"], r["wall"], r["wall_ratio"], r["gpu_ratio"]))
EOF
done
