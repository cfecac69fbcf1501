#!/usr/bin/env python3
"""Markdown tables of the robot-facing runs (run.sh): the safety filter with and without,
the suites a robot can finish, and the long receding-horizon episodes.

usage: tables.py DIR   (DIR holds the eval CSVs that run.sh writes)
"""
import csv
import math
import os
import statistics
import sys


def wilson(k, n, z=1.96):
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (100 * max(0.0, c - h), 100 * min(1.0, c + h))


def load(path):
    return list(csv.DictReader(open(path)))


def cell(rows):
    n = len(rows)
    k = sum(r["collision"] == "1" for r in rows)
    lo, hi = wilson(k, n)
    reach = [float(r["reach_m"]) for r in rows]
    m = statistics.mean(reach)
    h = 1.96 * statistics.stdev(reach) / math.sqrt(n) if n > 1 else float("nan")
    return f"{100 * k / n:.2f} [{lo:.2f}, {hi:.2f}] / {m:.3f} ±{h:.3f} ({statistics.median(reach):.3f})"


def interventions(rows):
    steps = sum(int(r["steps"]) for r in rows)
    iv = sum(int(r.get("safety_interventions") or 0) for r in rows)
    return f"{100 * iv / steps:.2f} % of steps" if steps else "-"


def main():
    d = sys.argv[1]
    f = lambda name: os.path.join(d, name + ".csv")
    have = lambda name: os.path.exists(f(name))
    robots = ["unicycle", "double-integrator"]
    print("## Suites a robot can finish (SDD, new rule), 300 scenarios\n")
    print("Cells: collision % [Wilson 95 %] / mean reach m ±95 % (median).\n")
    print("| suite | robot | CFM-MPPI* | MPPI |")
    print("|---|---|---|---|")
    for s, name in [("sdd", "SDD"), ("sddc", "SDD clear")]:
        for r in robots:
            a, b = f"{s}-{r}-cfm-mppi-star", f"{s}-{r}-mppi"
            if have(a) and have(b):
                print(f"| {name} | {r} | {cell(load(f(a)))} | {cell(load(f(b)))} |")
    print("\n## The safety filter, CFM-MPPI*, 300 scenarios per cell\n")
    print("Without: the default configuration (results/2026-12-16-300/ for sfm, sfm-noisy, UCY and")
    print("UCY clear; the SDD rows above for SDD). With: `--set safety.enabled=true`.\n")
    print("| env | robot | without | with | interventions |")
    print("|---|---|---|---|---|")
    base = {}
    pts = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "2026-12-16-300", "points.csv")
    for row in csv.DictReader(open(pts)):
        if row["planner"] == "cfm-mppi-star":
            base[(row["env"], row["dynamics"])] = row
    for e, label in [("sfm", "sfm"), ("sfmn", "sfm-noisy"), ("ucy", "ucy"), ("ucyc", "ucy-clear"), ("sdd", "sdd"), ("sddc", "sdd-clear")]:
        for r in robots:
            w = f"safe-{e}-{r}"
            if not have(w):
                continue
            if e in ("sdd", "sddc") and have(f"{e}-{r}-cfm-mppi-star"):
                wo = cell(load(f(f"{e}-{r}-cfm-mppi-star")))
            else:
                b = base.get((label, r))
                wo = (f"{float(b['collision_pct']):.2f} [{float(b['collision_lo_pct']):.2f}, {float(b['collision_hi_pct']):.2f}] / "
                      f"{float(b['reach_mean_m']):.3f} ({float(b['reach_median_m']):.3f})") if b else "-"
            rows = load(f(w))
            print(f"| {label} | {r} | {wo} | {cell(rows)} | {interventions(rows)} |")
    print("\n## Long episodes: `--env sfm-far --set horizon.mode=receding`, 20 scenarios\n")
    print("400 steps (40 s), goals 10-20 m away. Success: reached within 0.3 m and no collision.")
    print("Time to goal and drift over the episodes that reached it.\n")
    print("| robot | filter | success % | collision % [95 %] | reached % | time to goal s (median) | path m (mean) | drift after reach m (max) | final distance m (mean) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in robots:
        for tag, label in [("", "off"), ("-safe", "on")]:
            n = f"far-{r}{tag}"
            if not have(n):
                continue
            rows = load(f(n))
            k = len(rows)
            col = sum(x["collision"] == "1" for x in rows)
            reached = [x for x in rows if x["reached_step"]]
            succ = sum(1 for x in reached if x["collision"] == "0")
            lo, hi = wilson(col, k)
            t = statistics.median(int(x["reached_step"]) * 0.1 for x in reached) if reached else float("nan")
            drift = max(float(x["drift_after_reach_m"]) for x in reached) if reached else float("nan")
            path = statistics.mean(float(x["path_len_m"]) for x in rows)
            fin = statistics.mean(float(x["reach_m"]) for x in rows)
            print(f"| {r} | {label} | {100 * succ / k:.1f} | {100 * col / k:.1f} [{lo:.1f}, {hi:.1f}] | {100 * len(reached) / k:.1f} | {t:.1f} | {path:.1f} | {drift:.3f} | {fin:.3f} |")


if __name__ == "__main__":
    main()
