#!/usr/bin/env python3
"""Summarises `ptkit check` reports (check.json): per report, the adapter, the number of
L2 results, their median tightness (median error/budget over covered pixels), the
median and largest worst-pixel ratio, and the failures."""
import json
import statistics
import sys

for path in sys.argv[1:]:
    doc = json.load(open(path))
    l2 = [r for r in doc["results"] if r.get("l2")]
    tight = [r["l2"]["median_tightness"] for r in l2 if r["l2"].get("median_tightness") is not None]
    worst = [r["worst"] for r in l2]
    failed = sum(not r["pass"] for r in doc["results"])
    print(
        f"{path}: {doc['adapter'].split(' (')[0]}: {len(doc['results'])} checks, {failed} failed; "
        f"L2 {len(l2)}: median tightness {statistics.median(tight):.3e}, "
        f"worst/budget median {statistics.median(worst):.3f}, max {max(worst):.3f}"
    )
