#!/usr/bin/env python3
"""Applies README.md's rule to set-45000/ and set-46000/ and prints the reported scenes (set-0/). Prints rule.txt."""
import csv, math, os
here = os.path.dirname(os.path.abspath(__file__))
P = 'planner.cfm-mppi-star.robot.unicycle.sampler.'
name = {'': 'pair (2 steps, goal 0.6)', P + 'goal_weight=0.3': '2 steps alone', P + 'flow_guided_steps=4': 'goal 0.6 alone',
        P + 'flow_guided_steps=4;' + P + 'goal_weight=0.3': 'neither (this morning)'}
def wilson(k, n, z=1.96):
    p = k / n; d = 1 + z * z / n; c = (p + z * z / (2 * n)) / d; h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return 100 * (c - h), 100 * (c + h)
def load(s):
    by = {}
    for r in csv.DictReader(open(os.path.join(here, f'set-{s}/points.csv'))):
        by.setdefault(name[r['sets']], {})[r['env']] = r
    return by
sets = {s: load(s) for s in ['45000', '46000', '0']}
print("| scenes | variant | sfm | sfm-noisy |")
print("|---|---|---|---|")
for s, by in sets.items():
    for v, d in by.items():
        cells = ' | '.join(f"{d[e]['collisions']}, {float(d[e]['collision_pct']):.2f} / {float(d[e]['reach_mean_m']):.3f} ({float(d[e]['reach_median_m']):.3f})" for e in ['sfm', 'sfm-noisy'])
        print(f"| {s} | {v} | {cells} |")
print()
tot = {}
for v in name.values():
    k = sum(int(sets[s][v][e]['collisions']) for s in ['45000', '46000'] for e in ['sfm', 'sfm-noisy'])
    sig = sum(float(sets[s][v][e]['collision_pct']) + float(sets[s][v][e]['reach_mean_m']) for s in ['45000', '46000'] for e in ['sfm', 'sfm-noisy'])
    reach = sum(float(sets[s][v][e]['reach_mean_m']) for s in ['45000', '46000'] for e in ['sfm', 'sfm-noisy']) / 4
    lo, hi = wilson(k, 1200); tot[v] = (k, sig)
    print(f"{v}: {k} of 1,200 fresh, {100*k/1200:.2f} % [{lo:.2f}, {hi:.2f}], mean reach {reach:.3f} m, sigma {sig:.3f}")
pair, neither = tot['pair (2 steps, goal 0.6)'], tot['neither (this morning)']
if pair[0] <= neither[0] and pair[1] < neither[1]:
    print("decision: the pair stays")
else:
    ok = [v for v in tot if tot[v][0] <= neither[0]]
    print(f"decision: cfm-mcu's unicycle becomes {min(ok, key=lambda v: tot[v][1])}")
