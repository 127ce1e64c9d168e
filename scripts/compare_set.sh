#!/usr/bin/env bash
# Compares two directories written by scripts/render_set.sh: every EXR pair with
# `ptkit compare` (the overall max-abs must be 0), every record dump byte for byte.
# (EXR files of identical pixels may still differ in bytes: the writer compresses
# chunks in parallel and stores them in the order they finish.)
# Usage: scripts/compare_set.sh PTKIT_BINARY BEFORE_DIR AFTER_DIR
set -euo pipefail
bin=$1
a=$2
b=$3
n=0
bad=0
for f in "$a"/*.exr; do
  name=$(basename "$f")
  line=$("$bin" compare "$f" "$b/$name" 2>/dev/null | grep '^overall')
  n=$((n + 1))
  case "$line" in
    *" 0.000000e0 "*) ;;
    *) bad=$((bad + 1)); echo "DIFFERS: $name: $line" ;;
  esac
done
for f in "$a"/*.json; do
  n=$((n + 1))
  cmp -s "$f" "$b/$(basename "$f")" || { bad=$((bad + 1)); echo "DIFFERS: $(basename "$f")"; }
done
echo "$n files compared, $bad differ"
[ "$bad" -eq 0 ]
