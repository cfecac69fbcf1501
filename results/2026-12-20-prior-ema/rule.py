#!/usr/bin/env python3
"""The rule of README.md over the sweeps' points.csv: per planner and model, each cell's
collisions / mean reach (median), the collisions summed, and R = sum over cells of
(collision % + mean reach m); then the verdict against the shipped model.
Usage: rule.py [K]   (K = 27000, the screen, default; 28000 the confirmation)"""
import csv
import os
import sys
from collections import defaultdict

here = os.path.dirname(os.path.abspath(__file__))
k = sys.argv[1] if len(sys.argv) > 1 else "27000"
groups = {"CFM-MPPI* (paper size, f32)": [f"crowd-{k}"] + (["ucy-off075"] if k == "27000" else []),
          "cfm-mcu (int8)": [f"mcu-{k}"]}
for planner, dirs in groups.items():
    cells = defaultdict(dict)  # model -> (env, robot) -> (collisions, n, pct, reach, median)
    for d in dirs:
        base = os.path.join(here, d)
        if not os.path.isdir(base):
            continue
        for model in sorted(os.listdir(base)):
            p = os.path.join(base, model, "points.csv")
            if not os.path.exists(p):
                continue
            with open(p) as f:
                for r in csv.DictReader(f):
                    cells[model][(r["env"], r["dynamics"])] = (
                        int(r["collisions"]), int(r["scenarios"]), float(r["collision_pct"]),
                        float(r["reach_mean_m"]), float(r["reach_median_m"]))
    if not cells:
        continue
    order = sorted({c for v in cells.values() for c in v})
    print(f"\n{planner}, scenes {k}\n")
    print("| model | " + " | ".join(f"{e} {d}" for e, d in order) + " | collisions | R |")
    print("|---" * (len(order) + 3) + "|")
    summary = {}
    for m, c in cells.items():
        if set(c) != set(order):
            print(f"| {m} | incomplete ({len(c)} of {len(order)} cells) |")
            continue
        coll = sum(c[x][0] for x in order)
        n = sum(c[x][1] for x in order)
        r = sum(c[x][2] + c[x][3] for x in order)
        summary[m] = (coll, r)
        row = " | ".join(f"{c[x][0]} / {c[x][3]:.3f} ({c[x][4]:.3f})" for x in order)
        print(f"| {m} | {row} | {coll} of {n} | {r:.2f} |")
    if "shipped" in summary and "ema160" in summary:
        (cs, rs), (ce, re) = summary["shipped"], summary["ema160"]
        ok = ce <= cs and re < rs
        print(f"\nema160 against shipped: collisions {ce} vs {cs}, R {re:.2f} vs {rs:.2f}: "
              + ("both conditions hold" if ok else "fails"))
