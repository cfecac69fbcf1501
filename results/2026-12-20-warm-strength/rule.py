#!/usr/bin/env python3
"""The rule of README.md over the sweeps' points.csv: per variant, each cell's collisions and
mean reach, the collisions summed, and R = sum over cells of (collision % + mean reach m).
Usage: rule.py DIR [DIR ...]   (sweep output directories, e.g. crowd-23000 ucy-off025)"""
import csv
import sys
from collections import defaultdict

cells = defaultdict(dict)  # variant -> (env, robot) -> (collisions, n, pct, reach)
for d in sys.argv[1:]:
    with open(f"{d}/points.csv") as f:
        for r in csv.DictReader(f):
            key = (r["env"], r["dynamics"])
            cells[r["sets"] or "default"][key] = (
                int(r["collisions"]), int(r["scenarios"]), float(r["collision_pct"]), float(r["reach_mean_m"]))
order = sorted({k for v in cells.values() for k in v})
print("| variant | " + " | ".join(f"{e} {d}" for e, d in order) + " | collisions | R |")
print("|---" * (len(order) + 3) + "|")
base = cells.get("default")
for v, c in cells.items():
    if set(c) != set(order):
        print(f"| {v} | incomplete ({len(c)} of {len(order)} cells) |")
        continue
    coll = sum(c[k][0] for k in order)
    n = sum(c[k][1] for k in order)
    r = sum(c[k][2] + c[k][3] for k in order)
    row = " | ".join(f"{c[k][0]} / {c[k][3]:.3f}" for k in order)
    print(f"| {v} | {row} | {coll} of {n} | {r:.2f} |")
