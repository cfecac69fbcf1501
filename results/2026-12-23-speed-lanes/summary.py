#!/usr/bin/env python3
"""Medians over rounds of each run's median and p90 step time (ms), per planner, robot and
build, and new/old of the medians, from bench.txt (run.sh) or the file named."""
import collections, pathlib, re, statistics, sys

rows = collections.defaultdict(list)
src = pathlib.Path(__file__).parent / (sys.argv[1] if len(sys.argv) > 1 else "bench.txt")
for line in src.read_text().splitlines():
    f = dict(re.findall(r"(\w+)=(\S+)", line))
    rows[(f["planner"], f["dynamics"], f["build"])].append((float(f["step_ms_median"]), float(f["step_ms_p90"])))
print("| planner | robot | old median (p90) | new median (p90) | new / old | rounds |")
print("|---|---|---|---|---|---|")
for planner, dyn in sorted({(p, d) for p, d, _ in rows}):
    o, n = rows[(planner, dyn, "old")], rows[(planner, dyn, "new")]
    om, op = statistics.median(x[0] for x in o), statistics.median(x[1] for x in o)
    nm, np_ = statistics.median(x[0] for x in n), statistics.median(x[1] for x in n)
    print(f"| {planner} | {dyn} | {om:.2f} ({op:.2f}) | {nm:.2f} ({np_:.2f}) | {nm / om:.2f} | {len(o)}/{len(n)} |")
