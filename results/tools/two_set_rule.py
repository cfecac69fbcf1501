#!/usr/bin/env python3
"""The two-set adoption rule of a sweep folder: the candidate is the lowest rule value (Σ over
sfm and sfm-noisy of collision % + mean reach m) on set 1 among the variants that collide no
more often than shipped (the `""` variant) there; it is adopted only if on set 2 its rule value
is lower than shipped's too and over both sets it collides no more often.

usage: two_set_rule.py DIR SET1 SET2   (reads DIR/set-SET1/points.csv and DIR/set-SET2/points.csv)
"""
import csv, math, os, sys
here, first, second = sys.argv[1], sys.argv[2], sys.argv[3]
def wilson(k, n, z=1.96):
    p = k / n; d = 1 + z * z / n; c = (p + z * z / (2 * n)) / d; h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return 100 * (c - h), 100 * (c + h)
sets = {}
for s in [first, second]:
    by = {}
    for r in csv.DictReader(open(os.path.join(here, f'set-{s}/points.csv'))):
        by.setdefault(r['sets'] or 'shipped', {})[r['env']] = r
    sets[s] = by
def sigma(d): return sum(float(d[e]['collision_pct']) + float(d[e]['reach_mean_m']) for e in ['sfm', 'sfm-noisy'])
def coll(d): return sum(int(d[e]['collisions']) for e in ['sfm', 'sfm-noisy'])
print("| set | variant | sfm | sfm-noisy | collisions of 600 | rule value |")
print("|---|---|---|---|---|---|")
for s, by in sets.items():
    for v, d in by.items():
        cells = ' | '.join(f"{float(d[e]['collision_pct']):.2f} / {float(d[e]['reach_mean_m']):.3f} ({float(d[e]['reach_median_m']):.3f})" for e in ['sfm', 'sfm-noisy'])
        print(f"| {s} | {v} | {cells} | {coll(d)} | {sigma(d):.3f} |")
s1, s2 = sets[first], sets[second]
ok = [v for v in s1 if coll(s1[v]) <= coll(s1['shipped'])]
cand = min(ok, key=lambda v: sigma(s1[v]))
print(f"\ncandidate from set 1: {cand} (rule value {sigma(s1[cand]):.3f} against shipped {sigma(s1['shipped']):.3f})")
both = lambda v: coll(s1[v]) + coll(s2[v])
a = sigma(s2[cand]) < sigma(s2['shipped']); b = both(cand) <= both('shipped')
print(f"set 2: rule value {sigma(s2[cand]):.3f} against shipped {sigma(s2['shipped']):.3f}: {'lower' if a else 'NOT lower'}")
print(f"both sets: {both(cand)} collisions of 1,200 against shipped {both('shipped')}: {'no more' if b else 'MORE'}")
print(f"decision: {'ADOPT ' + cand if cand != 'shipped' and a and b else 'keep shipped'}")
print()
for v in s1:
    k = both(v); lo, hi = wilson(k, 1200)
    reach = [float(x[v][e]['reach_mean_m']) for x in (s1, s2) for e in ['sfm', 'sfm-noisy']]
    print(f"{v}: {k} of 1,200, {100*k/1200:.2f} % [{lo:.2f}, {hi:.2f}], mean reach over the four cells {sum(reach)/4:.3f} m")
