#!/usr/bin/env python3
"""The rule of README.md over set-*/s*/points.csv: per variant and set, the four cells, the rule
value (sum of collision % + mean reach m), and the pooled collision counts."""
import csv, glob, math, sys
from collections import defaultdict

def wilson(k, n, z=1.96):
    if n == 0:
        return (0.0, 0.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (100 * (c - h), 100 * (c + h))

rows = defaultdict(dict)  # (variant, set) -> {(env, dyn): row}
for f in sorted(glob.glob("set-*/s*/points.csv")):
    s = f.split("/")[0][4:]
    size = f.split("/")[1]
    for r in csv.DictReader(open(f)):
        v = {("s40", ""): "A", ("s56", "sampler.cold_schedule=[0.0,0.6,0.85,1.0]"): "B", ("s48", ""): "C"}.get((size, r["sets"]))
        if v is None:
            v = "A3" if size == "s40" else "?"
        rows[(v, s)][(r["env"], r["dynamics"])] = r
print("| variant | set | sfm uni | sfm-noisy uni | sfm DI | sfm-noisy DI | rule |")
print("|---|---|---|---|---|---|---|")
cells = [("sfm", "unicycle"), ("sfm-noisy", "unicycle"), ("sfm", "double-integrator"), ("sfm-noisy", "double-integrator")]
tot = defaultdict(lambda: [0, 0, 0.0, 0])
for (v, s) in sorted(rows):
    d = rows[(v, s)]
    if len(d) < 4:
        continue
    rule = sum(float(d[c]["collision_pct"]) + float(d[c]["reach_mean_m"]) for c in cells)
    txt = [f'{float(d[c]["collision_pct"]):.2f} / {float(d[c]["reach_mean_m"]):.3f} ({float(d[c]["reach_median_m"]):.3f})' for c in cells]
    print(f"| {v} | {s} | " + " | ".join(txt) + f" | {rule:.2f} |")
    check = ("19000", "20000") if s in ("19000", "20000") else ("21000", "22000")
    for c in cells:
        t = tot[(v, c[1], check)]
        t[0] += int(d[c]["collisions"]); t[1] += int(d[c]["scenarios"]); t[2] += float(d[c]["reach_mean_m"]); t[3] += 1
for check, sets, variants in [("first", ("19000", "20000"), ["A", "A3", "B"]), ("second", ("21000", "22000"), ["A", "C"])]:
  print()
  print(f"Pooled over the {check} check's sets {sets[0]} and {sets[1]}:")
  print()
  print("| variant | robot | collisions | collision % [Wilson 95 %] | mean reach m (mean of cells) |")
  print("|---|---|---|---|---|")
  for v in variants:
    K = N = 0
    for robot in ["unicycle", "double-integrator"]:
        k, n, r, m = tot[(v, robot, sets)]
        if n == 0:
            continue
        lo, hi = wilson(k, n)
        print(f"| {v} | {robot} | {k} of {n} | {100*k/n:.2f} [{lo:.2f}, {hi:.2f}] | {r/m:.3f} |")
        K += k; N += n
    if N:
        lo, hi = wilson(K, N)
        print(f"| {v} | both | {K} of {N} | {100*K/N:.2f} [{lo:.2f}, {hi:.2f}] | |")
