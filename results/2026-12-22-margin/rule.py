#!/usr/bin/env python3
"""README.md's rule on the sweeps here: per robot and set, pooled collisions and
Σ (collision % + mean reach m) over the set's three cells.

  rule.py                  print every verdict
  rule.py --chosen ROBOT   print set 1's chosen variant for ROBOT (empty: none)
"""
import csv
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SETS = {1: ["{d}-38000", "{d}-sdd-off075"], 2: ["{d}-39000", "{d}-sdd-entry-off025"]}
ROBOTS = ["double-integrator", "unicycle"]
CANDIDATES = ["cost.prediction_margin_gain=0.15", "cost.prediction_margin_gain=0.3"]


def rows_of(robot, s):
    rows = []
    for f in SETS[s]:
        path = os.path.join(HERE, f.format(d=robot), "points.csv")
        if not os.path.exists(path):
            return None
        rows += list(csv.DictReader(open(path)))
    return rows


def pooled(rows, variant):
    mine = [r for r in rows if r["sets"] == variant]
    if len(mine) != 3:
        return None
    n = sum(int(r["collisions"]) for r in mine)
    sigma = sum(float(r["collision_pct"]) + float(r["reach_mean_m"]) for r in mine)
    text = ", ".join(
        f"{r['env']} {r['collisions']} / {float(r['reach_mean_m']):.3f} ({float(r['reach_median_m']):.3f})"
        for r in mine
    )
    return n, sigma, text


def chosen(robot, verbose=False):
    rows = rows_of(robot, 1)
    if rows is None:
        return None
    shipped = pooled(rows, "")
    best = None
    for v in [""] + CANDIDATES:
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


if len(sys.argv) == 3 and sys.argv[1] == "--chosen":
    c = chosen(sys.argv[2])
    if c is None:
        sys.exit(f"set 1 of {sys.argv[2]} has not run")
    print(c)
    sys.exit(0)

for robot in ROBOTS:
    c = chosen(robot, verbose=True)
    if c is None:
        print(f"{robot}: set 1 pending\n")
        continue
    if not c:
        print(f"{robot}: set 1 chooses nothing; nothing lands\n")
        continue
    print(f"{robot}: set 1 chooses {c}")
    rows = rows_of(robot, 2)
    s, b = (pooled(rows, "") , pooled(rows, c)) if rows else (None, None)
    if s is None or b is None:
        print(f"{robot}: set 2 pending\n")
        continue
    print(f"{robot} set 2 shipped: {s[2]}; collisions {s[0]}, Σ {s[1]:.2f}")
    print(f"{robot} set 2 {c}: {b[2]}; collisions {b[0]}, Σ {b[1]:.2f}")
    print(f"{robot}: {c} {'lands' if b[0] <= s[0] and b[1] < s[1] else 'does not land'}\n")
