#!/usr/bin/env python3
"""The long-episode table of run.sh's CSVs: collisions k of n [Wilson 95 %], episodes that
reached the goal (came within the goal tolerance at some step) and their median time, the
final distance to the goal (mean, median), the largest drift after arrival (median, max) and
the closest approach to a human (mean).

usage: summary.py [RUNS_DIR]
"""
import csv, glob, math, os, statistics, sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'tools'))
from csv_cells import wilson  # noqa: E402

runs = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), 'runs')
print("| planner | robot | collisions [95 %] | reached | time to goal s, median | final distance m, mean (median) "
      "| drift after arrival m, median (max) | closest approach m, mean |")
print("|---|---|---|---|---|---|---|---|")
for name in ['default', 'mcu', 'mppi']:
    for dyn in ['unicycle', 'double-integrator']:
        paths = sorted(glob.glob(os.path.join(runs, f'far-{name}-{dyn}-s*.csv')))
        if not paths:
            continue
        rows = [r for p in paths for r in csv.DictReader(open(p))]
        n = len(rows)
        k = sum(int(r['collision']) for r in rows)
        lo, hi = wilson(k, n)
        reached = [int(r['reached_step']) for r in rows if r['reached_step']]
        drift = [float(r['drift_after_reach_m']) for r in rows if r['drift_after_reach_m']]
        reach = [float(r['reach_m']) for r in rows]
        md = statistics.mean(float(r['min_dist_m']) for r in rows)
        t = f"{statistics.median(reached) * 0.1:.1f}" if reached else "–"
        d = f"{statistics.median(drift):.2f} ({max(drift):.2f})" if drift else "–"
        print(f"| {name} | {dyn} | {k} of {n}, {100 * k / n:.1f} % [{lo:.1f}, {hi:.1f}] | {len(reached)} of {n} | {t} "
              f"| {statistics.mean(reach):.3f} ({statistics.median(reach):.3f}) | {d} | {md:.2f} |")
