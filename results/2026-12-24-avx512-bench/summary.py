#!/usr/bin/env python3
"""The README table from bench.txt: per cell the median over rounds of each run's median and
p90 (ms; the eead120 binary reports no p99), and for the full horizon also the p99."""
import re, statistics, sys
from collections import defaultdict
path = sys.argv[1] if len(sys.argv) > 1 else __file__.rsplit('/', 1)[0] + '/bench.txt'
runs = defaultdict(list)
for line in open(path):
    f = dict(re.findall(r'(\w+)=(\S+)', line))
    runs[(f['planner'], f['dynamics'], f['build'])].append(f)
med = lambda v, k: statistics.median(float(x[k]) for x in v)
print('| planner | robot | eead120, H = 79: median (p90) | now, H = 79 | now / eead120 | now, receding, H = 80 (CFM 79): median (p90, p99) | rounds |')
print('|---|---|---|---|---|---|---|')
for planner in ['cfm-mppi-star', 'mppi']:
    for dyn in ['unicycle', 'double-integrator']:
        b, n, h = (runs[(planner, dyn, k)] for k in ['base', 'new', 'new-h80'])
        ratio = med(n, 'step_ms_median') / med(b, 'step_ms_median')
        print(f"| {planner} | {dyn} | {med(b, 'step_ms_median'):.2f} ({med(b, 'step_ms_p90'):.2f}) "
              f"| {med(n, 'step_ms_median'):.2f} ({med(n, 'step_ms_p90'):.2f}) | {ratio:.2f} "
              f"| {med(h, 'step_ms_median'):.2f} ({med(h, 'step_ms_p90'):.2f}, {med(h, 'step_ms_p99'):.2f}) | {len(n)} |")
