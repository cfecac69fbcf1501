#!/usr/bin/env python3
"""The rules of README.md over set-*/*/points.csv: per variant and set the four cells and the
rule value (sum of collision % + mean reach m); per check the pooled collisions and reach."""
import csv, glob, math
from collections import defaultdict

C3 = "sampler.cold_schedule=[0.0,0.6,0.85,1.0]"
NAMES = {("s40", ""): "A", ("s40", C3): "A3", ("s56", C3): "B", ("s48", ""): "C",
         ("h64-s64", ""): "D", ("s56-cold4", ""): "E"}
CELLS = [("sfm", "unicycle"), ("sfm-noisy", "unicycle"), ("sfm", "double-integrator"), ("sfm-noisy", "double-integrator")]
CHECKS = [("first check", ("19000", "20000"), ["A", "A3", "B"]),
          ("second check", ("21000", "22000"), ["A", "C"]),
          ("third and fourth checks", ("19000", "20000", "21000", "22000"), ["A", "D", "E"])]

def wilson(k, n, z=1.96):
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (100 * (c - h), 100 * (c + h))

rows = defaultdict(dict)  # (variant, set) -> {(env, dynamics): row}
for f in sorted(glob.glob("set-*/*/points.csv")):
    s, d = f.split("/")[0][4:], f.split("/")[1]
    for r in csv.DictReader(open(f)):
        v = NAMES.get((d, r["sets"]))
        if v:
            rows[(v, s)][(r["env"], r["dynamics"])] = r

print("| variant | set | sfm uni | sfm-noisy uni | sfm DI | sfm-noisy DI | rule |")
print("|---|---|---|---|---|---|---|")
for (v, s) in sorted(rows):
    d = rows[(v, s)]
    if len(d) < 4:
        continue
    rule = sum(float(d[c]["collision_pct"]) + float(d[c]["reach_mean_m"]) for c in CELLS)
    txt = [f'{float(d[c]["collision_pct"]):.2f} / {float(d[c]["reach_mean_m"]):.3f} ({float(d[c]["reach_median_m"]):.3f})' for c in CELLS]
    print(f"| {v} | {s} | " + " | ".join(txt) + f" | {rule:.2f} |")

for name, sets, variants in CHECKS:
    print(f"\nPooled over the {name}, sets {', '.join(sets)}:\n")
    print("| variant | robot | collisions | collision % [Wilson 95 %] | mean reach m (mean of cells) |")
    print("|---|---|---|---|---|")
    for v in variants:
        if not all(len(rows.get((v, s), {})) == 4 for s in sets):
            print(f"| {v} | (incomplete) | | | |")
            continue
        K = N = 0
        for robot in ["unicycle", "double-integrator"]:
            cs = [rows[(v, s)][c] for s in sets for c in CELLS if c[1] == robot]
            k = sum(int(r["collisions"]) for r in cs)
            n = sum(int(r["scenarios"]) for r in cs)
            reach = sum(float(r["reach_mean_m"]) for r in cs) / len(cs)
            lo, hi = wilson(k, n)
            print(f"| {v} | {robot} | {k} of {n} | {100*k/n:.2f} [{lo:.2f}, {hi:.2f}] | {reach:.3f} |")
            K += k; N += n
        lo, hi = wilson(K, N)
        print(f"| {v} | both | {K} of {N} | {100*K/N:.2f} [{lo:.2f}, {hi:.2f}] | |")
