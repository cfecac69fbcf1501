#!/usr/bin/env python3
"""The rule of README.md over the sweeps' points.csv: per size and set, each cell's
collisions / mean reach (median) for the shipped configuration and the kept plan, the
collisions summed, R = sum over cells of (collision % + mean reach m), the share of steps the
kept plan won (from the per-scenario runs), and the verdict.
Usage: rule.py K   (K = 28000, the screen; 29000, the confirmation)"""
import csv
import os
import sys
from collections import defaultdict

here = os.path.dirname(os.path.abspath(__file__))
k = sys.argv[1] if len(sys.argv) > 1 else "28000"
groups = {"CFM-MPPI* (paper size)": [f"paper-{k}"] + (["paper-ucy-off0375"] if k == "28000" else []),
          "cfm-mcu (configs/mcu.toml)": [f"mcu-{k}"]}
name = {"": "shipped", "refine.keep_previous_plan=true": "kept plan"}


def kept_share(run):
    """Steps won by the kept plan, of all planning steps, in one per-scenario CSV."""
    with open(run) as f:
        rows = list(csv.DictReader(f))
    kept = sum(int(r.get("kept_plans", 0) or 0) for r in rows)
    steps = sum(int(r["steps"]) for r in rows)
    return kept, steps


for size, dirs in groups.items():
    cells = defaultdict(dict)  # variant -> (env, robot) -> (collisions, n, pct, reach, median)
    kept = defaultdict(lambda: [0, 0])
    for d in dirs:
        p = os.path.join(here, d, "points.csv")
        if not os.path.exists(p):
            continue
        with open(p) as f:
            for r in csv.DictReader(f):
                v = name.get(r["sets"], r["sets"])
                cells[v][(r["env"], r["dynamics"])] = (
                    int(r["collisions"]), int(r["scenarios"]), float(r["collision_pct"]),
                    float(r["reach_mean_m"]), float(r["reach_median_m"]))
                run = os.path.join(here, d, r["run"])
                if os.path.exists(run):
                    a, b = kept_share(run)
                    kept[v][0] += a
                    kept[v][1] += b
    if not cells:
        continue
    order = sorted({c for v in cells.values() for c in v})
    print(f"\n{size}, scenes {k}\n")
    print("| variant | " + " | ".join(f"{e} {d}" for e, d in order) + " | collisions | R | steps kept |")
    print("|---" * (len(order) + 4) + "|")
    summary = {}
    for v in ("shipped", "kept plan"):
        c = cells.get(v, {})
        if set(c) != set(order):
            print(f"| {v} | incomplete ({len(c)} of {len(order)} cells) |")
            continue
        coll = sum(c[x][0] for x in order)
        n = sum(c[x][1] for x in order)
        r = sum(c[x][2] + c[x][3] for x in order)
        summary[v] = (coll, r)
        row = " | ".join(f"{c[x][0]} / {c[x][3]:.3f} ({c[x][4]:.3f})" for x in order)
        share = f"{100 * kept[v][0] / kept[v][1]:.1f} %" if kept[v][1] else "-"
        print(f"| {v} | {row} | {coll} of {n} | {r:.2f} | {share} |")
    if len(summary) == 2:
        (cs, rs), (ck, rk) = summary["shipped"], summary["kept plan"]
        ok = ck <= cs and rk < rs
        print(f"\nkept plan against shipped: collisions {ck} vs {cs}, R {rk:.2f} vs {rs:.2f}: "
              + ("favours the kept plan" if ok else "does not favour it"))
