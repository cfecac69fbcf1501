#!/usr/bin/env python3
"""Applies the pre-registered rule of README.md to points.csv: for each cell (env, robot,
planner) the ziggurat point against the polar point's 95 % intervals (collision rate: Wilson;
mean reach: the interval of the mean), printed as a Markdown table, then the verdict."""
import csv
import os
import sys

path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "points.csv")
rows = list(csv.DictReader(open(path)))
by = {}
for r in rows:
    method = "ziggurat" if "normals=ziggurat" in r["sets"] else "polar"
    by[(r["env"], r["dynamics"], r["planner"], method)] = r

def f(r, k):
    return float(r[k])

def side(x, lo, hi):
    return "worse" if x > hi else "better" if x < lo else "within"

worse = better = clearly = 0
print("| env | robot | planner | collision % polar [95 %] | ziggurat [95 %] | | mean reach m polar [95 %] | ziggurat [95 %] | |")
print("|---|---|---|---|---|---|---|---|---|")
cells = sorted({k[:3] for k in by}, key=lambda k: (k[2], k[1], [r["env"] for r in rows].index(k[0])))
for env, dyn, planner in cells:
    p, z = by[(env, dyn, planner, "polar")], by[(env, dyn, planner, "ziggurat")]
    out = []
    for m, lo, hi in [("collision_pct", "collision_lo_pct", "collision_hi_pct"), ("reach_mean_m", "reach_lo_m", "reach_hi_m")]:
        s = side(f(z, m), f(p, lo), f(p, hi))
        worse += s == "worse"
        better += s == "better"
        if f(z, lo) > f(p, hi):
            clearly += 1
            s = "clearly worse"
        out.append((f"{f(p, m):.2f} [{f(p, lo):.2f}, {f(p, hi):.2f}]" if m == "collision_pct" else f"{f(p, m):.3f} [{f(p, lo):.3f}, {f(p, hi):.3f}]",
                    f"{f(z, m):.2f} [{f(z, lo):.2f}, {f(z, hi):.2f}]" if m == "collision_pct" else f"{f(z, m):.3f} [{f(z, lo):.3f}, {f(z, hi):.3f}]", s))
    print(f"| {env} | {dyn} | {planner} | " + " | ".join(" | ".join(o) for o in out) + " |")
n = 2 * len(cells)
print()
print(f"{n} tests: {worse} worse, {better} better, {clearly} clearly worse.")
eligible = clearly == 0 and worse <= 4
print("Verdict:", "eligible as the default (pending every table rerun)" if eligible else "not eligible")
