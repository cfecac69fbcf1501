#!/usr/bin/env python3
"""The pooled two-set rule of a paper-size check, per robot (as in 2026-12-22-margin/):

Per robot and set, pool the set's cells: collisions (count) and Σ = Σ_cells (collision % +
mean reach m).
1. Set 1: the candidates are the variants whose pooled collisions are ≤ shipped's (the `""`
   variant); the one with the lowest Σ is chosen if its Σ is lower than shipped's, else
   nothing lands for that robot and set 2 is not run for it.
2. Set 2: the chosen variant lands if its pooled collisions are ≤ shipped's and its Σ is
   lower, and its crowd cells keep issue 15's bounds (sfm: collision ≤ 1.0 %, sfm-noisy:
   ≤ 2.0 %, both mean reach ≤ 0.5 m); `--no-crowd-bounds` drops that last condition (the
   rule as 2026-12-22-margin/ pre-registered it, before its amendment).

Sweep folders are DIR/ROBOT-CELL (each with a points.csv, one row per variant and env).

usage:
  pooled_rule.py DIR --set1 CELL,CELL --set2 CELL,CELL --variants V1 V2 ... [--robots R,R]
      print every verdict (for both robots unless --robots names fewer)
  pooled_rule.py DIR --set1 ... --set2 ... --variants ... --chosen ROBOT
      print set 1's chosen variant for ROBOT (empty: none)
"""
import argparse
import csv
import os
import sys

BOUNDS = {"sfm": (1.0, 0.5), "sfm-noisy": (2.0, 0.5)}

ap = argparse.ArgumentParser()
ap.add_argument("dir")
ap.add_argument("--set1", required=True)
ap.add_argument("--set2", required=True)
ap.add_argument("--variants", nargs="+", required=True)
ap.add_argument("--chosen")
ap.add_argument("--no-crowd-bounds", action="store_true")
ap.add_argument("--robots", default="double-integrator,unicycle", help="robots the check runs")
a = ap.parse_args()
SETS = {1: a.set1.split(","), 2: a.set2.split(",")}


def rows_of(robot, s):
    rows = []
    for cell in SETS[s]:
        path = os.path.join(a.dir, f"{robot}-{cell}", "points.csv")
        if not os.path.exists(path):
            return None
        rows += list(csv.DictReader(open(path)))
    return rows


def pooled(rows, variant):
    mine = [r for r in rows if r["sets"] == variant]
    envs = {r["env"] for r in rows}
    if len(mine) != len(envs):
        return None
    n = sum(int(r["collisions"]) for r in mine)
    sigma = sum(float(r["collision_pct"]) + float(r["reach_mean_m"]) for r in mine)
    text = ", ".join(
        f"{r['env']} {r['collisions']} / {float(r['reach_mean_m']):.3f} ({float(r['reach_median_m']):.3f})"
        for r in mine
    )
    bounded = all(
        float(r["collision_pct"]) <= BOUNDS[r["env"]][0] and float(r["reach_mean_m"]) <= BOUNDS[r["env"]][1]
        for r in mine
        if r["env"] in BOUNDS
    )
    return n, sigma, text, bounded


def chosen(robot, verbose=False):
    rows = rows_of(robot, 1)
    if rows is None:
        return None
    shipped = pooled(rows, "")
    if shipped is None:
        return None
    best = None
    for v in [""] + a.variants:
        p = pooled(rows, v)
        if p is None:
            return None
        if verbose:
            print(f"{robot} set 1 {v or 'shipped'}: {p[2]}; collisions {p[0]}, Σ {p[1]:.2f}")
        if v and p[0] <= shipped[0] and (best is None or p[1] < best[1][1]):
            best = (v, p)
    if best is not None and best[1][1] < shipped[1]:
        return best[0]
    return ""


if a.chosen:
    c = chosen(a.chosen)
    if c is None:
        sys.exit(f"set 1 of {a.chosen} has not run")
    print(c)
    sys.exit(0)

for robot in a.robots.split(","):
    c = chosen(robot, verbose=True)
    if c is None:
        print(f"{robot}: set 1 pending\n")
        continue
    if not c:
        print(f"{robot}: set 1 chooses nothing; nothing lands\n")
        continue
    print(f"{robot}: set 1 chooses {c}")
    rows = rows_of(robot, 2)
    s, b = (pooled(rows, ""), pooled(rows, c)) if rows else (None, None)
    if s is None or b is None:
        print(f"{robot}: set 2 pending\n")
        continue
    print(f"{robot} set 2 shipped: {s[2]}; collisions {s[0]}, Σ {s[1]:.2f}")
    bounds = "" if a.no_crowd_bounds else f", crowd bounds {'kept' if b[3] else 'BROKEN'}"
    print(f"{robot} set 2 {c}: {b[2]}; collisions {b[0]}, Σ {b[1]:.2f}{bounds}")
    lands = b[0] <= s[0] and b[1] < s[1] and (b[3] or a.no_crowd_bounds)
    print(f"{robot}: {c} {'lands' if lands else 'does not land'}\n")
