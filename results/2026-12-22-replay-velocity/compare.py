#!/usr/bin/env python3
"""Window 4 (sweep/points.csv) against the reported window 1 (../2026-12-20-report-kept/points.csv):
per cell collisions and mean reach with Wilson 95 % intervals, and Fisher's exact two-sided p
for CFM-MPPI* pooled over each dataset's four cells. Usage: compare.py > compare.txt"""
import csv, math, os
here = os.path.dirname(os.path.abspath(__file__))
def rows(p):
    return list(csv.DictReader(open(p)))
new = {(r['env'].replace('-vw4', ''), r['dynamics'], r['planner']): r for r in rows(os.path.join(here, 'sweep/points.csv'))}
old = {(r['env'], r['dynamics'], r['planner']): r for r in rows(os.path.join(here, '../2026-12-20-report-kept/points.csv'))}
def wilson(k, n, z=1.96):
    p = k / n; d = 1 + z * z / n; c = (p + z * z / (2 * n)) / d; h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return 100 * (c - h), 100 * (c + h)
def fisher(a, n1, b, n2):
    """Two-sided Fisher exact p for a/n1 against b/n2 (sum of tables no likelier than the seen one)."""
    k = a + b; N = n1 + n2
    def pr(x): return math.comb(n1, x) * math.comb(n2, k - x) / math.comb(N, k)
    seen = pr(a)
    return min(1.0, sum(pr(x) for x in range(max(0, k - n2), min(k, n1) + 1) if pr(x) <= seen * (1 + 1e-9)))
def cell(r):
    k, n = int(r['collisions']), int(r['scenarios']); lo, hi = wilson(k, n)
    return k, n, f"{k}, {100*k/n:.2f} [{lo:.2f}, {hi:.2f}] / {float(r['reach_mean_m']):.3f} ({float(r['reach_median_m']):.3f})"
print("| planner | robot | suite | window 1 (reported) | window 4 |")
print("|---|---|---|---|---|")
pool = {}
for planner in ['cfm-mppi-star', 'mppi']:
    for dyn in ['unicycle', 'double-integrator']:
        for env in ['ucy', 'ucy-clear', 'sdd', 'sdd-clear']:
            key = (env, dyn, planner)
            if key not in new or key not in old:
                continue
            a, n1, ta = cell(old[key]); b, n2, tb = cell(new[key])
            print(f"| {planner} | {dyn} | {env} | {ta} | {tb} |")
            d = pool.setdefault((planner, env[:3]), [0, 0, 0, 0]); d[0] += a; d[1] += n1; d[2] += b; d[3] += n2
print()
for (planner, ds), (a, n1, b, n2) in pool.items():
    print(f"{planner} {ds}: window 1 {a}/{n1}, window 4 {b}/{n2}, Fisher two-sided p = {fisher(a, n1, b, n2):.3f}")
for planner in ['cfm-mppi-star', 'mppi']:
    for dyn in ['unicycle', 'double-integrator']:
        for env in ['ucy', 'ucy-clear', 'sdd', 'sdd-clear']:
            k = (env, dyn, planner); m = (env, dyn, 'mppi')
            if planner == 'cfm-mppi-star' and k in new and m in new:
                c, p = new[k], new[m]
                less = int(c['collisions']) < int(p['collisions']); reach = float(c['reach_mean_m']) <= float(p['reach_mean_m'])
                print(f"window 4 {dyn} {env}: CFM-MPPI* {c['collisions']} vs MPPI {p['collisions']} collisions, reach {float(c['reach_mean_m']):.3f} vs {float(p['reach_mean_m']):.3f}: {'collides less' if less else 'NOT less'}, {'reach no longer' if reach else 'reach LONGER'}")
