#!/usr/bin/env python3
"""Tables of run.sh's CSVs, the goal hold off and on side by side.

Long episodes: collisions k of n [Wilson 95 %], the final distance to the goal (mean, median),
the median path length (same scenes, so the difference is what is driven after arrival and
around people), the largest drift after arrival (median, max), the share of the steps after
arrival that held, and the median time to the goal. The "off" side of scenes 0-299 is
../2026-12-24-sfm-far/runs/ (its run.sh makes it; the same binary with the hold off gives its
rows bit for bit).

8 s protocol: collisions [95 %], mean reach (median), episodes ending > 0.5 m short.

usage: summary.py [RUNS_DIR [FAR_OFF_RUNS_DIR]]
"""
import csv, glob, math, os, statistics, sys
here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, '..', 'tools'))
from csv_cells import wilson  # noqa: E402

runs = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, 'runs')
far_off = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, '..', '2026-12-24-sfm-far', 'runs')

def rows_of(paths):
    return [r for p in paths for r in csv.DictReader(open(p))]

def coll(rows):
    n = len(rows); k = sum(int(r['collision']) for r in rows); lo, hi = wilson(k, n)
    return f"{k} of {n}, {100 * k / n:.1f} % [{lo:.1f}, {hi:.1f}]"

def far_row(label, rows):
    reach = [float(r['reach_m']) for r in rows]
    path = [float(r['path_len_m']) for r in rows]
    reached = [int(r['reached_step']) for r in rows if r['reached_step']]
    drift = [float(r['drift_after_reach_m']) for r in rows if r['reached_step']]
    after = sum(int(r['steps']) - int(r['reached_step']) for r in rows if r['reached_step'])
    held = sum(int(r.get('held_steps') or 0) for r in rows)
    t = f"{statistics.median(reached) * 0.1:.1f}" if reached else "–"
    d = f"{statistics.median(drift):.2f} ({max(drift):.2f})" if drift else "–"
    share = f"{100 * held / after:.0f} %" if after else "–"
    print(f"| {label} | {coll(rows)} | {statistics.mean(reach):.3f} ({statistics.median(reach):.3f}) "
          f"| {statistics.median(path):.1f} | {d} | {share} | {len(reached)} of {len(rows)}, {t} |")

print("Long episodes (`sfm-far`, receding horizon, 400 steps):\n")
print("| planner, robot, scenes, hold | collisions [95 %] | final distance m, mean (median) | path m, median "
      "| drift after arrival m, median (max) | steps after arrival held | reached, median time s |")
print("|---|---|---|---|---|---|---|")
for name in ['mcu', 'default', 'mppi']:
    for dyn in ['unicycle', 'double-integrator']:
        off = sorted(glob.glob(os.path.join(far_off, f'far-{name}-{dyn}-s*.csv')))
        on = os.path.join(runs, f'far-{name}-hold-{dyn}-s0.csv')
        if off and os.path.exists(on):
            far_row(f"{name}, {dyn}, 0-299, off", rows_of(off))
            far_row(f"{name}, {dyn}, 0-299, **on**", rows_of([on]))
        for h in ['off', 'hold']:
            p = os.path.join(runs, f'far-{name}-{h}-{dyn}-s69000.csv')
            if os.path.exists(p):
                far_row(f"{name}, {dyn}, 69000-69299, {'**on**' if h == 'hold' else 'off'}", rows_of([p]))

print("\n8 s protocol (shrinking horizon, 80 steps), scenes 69300-69599:\n")
print("| planner, env, robot, hold | collisions [95 %] | mean reach m (median) | > 0.5 m short | held steps |")
print("|---|---|---|---|---|")
for name in ['mcu', 'default']:
    for env in ['sfm', 'sfm-noisy']:
        for dyn in ['unicycle', 'double-integrator']:
            for h in ['off', 'hold']:
                p = os.path.join(runs, f'short-{name}-{h}-{env}-{dyn}-s69300.csv')
                if not os.path.exists(p):
                    continue
                rows = rows_of([p])
                reach = [float(r['reach_m']) for r in rows]
                short = sum(x > 0.5 for x in reach)
                held = sum(int(r.get('held_steps') or 0) for r in rows)
                print(f"| {name}, {env}, {dyn}, {'**on**' if h == 'hold' else 'off'} | {coll(rows)} "
                      f"| {statistics.mean(reach):.3f} ({statistics.median(reach):.3f}) | {short} | {held} |")
