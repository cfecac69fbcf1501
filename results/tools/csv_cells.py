#!/usr/bin/env python3
"""One markdown row per `flowmppi eval` CSV: collisions k of n, collision % [Wilson 95 %],
mean reach m, median reach m, share of episodes ending more than 0.5 m from the goal.

usage: csv_cells.py FILE.csv ...   (the row is named after the file, without its folder and .csv)
"""
import csv, math, os, statistics, sys

def wilson(k, n, z=1.96):
    p = k / n; d = 1 + z * z / n; c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return 100 * max(0.0, c - h), 100 * min(1.0, c + h)

if __name__ == "__main__":
    print("| run | collisions | collision % [95 %] | mean reach m | median reach m | > 0.5 m short |")
    print("|---|---|---|---|---|---|")
    for path in sys.argv[1:]:
        rows = list(csv.DictReader(open(path)))
        n = len(rows)
        k = sum(int(r['collision']) for r in rows)
        reach = [float(r['reach_m']) for r in rows]
        lo, hi = wilson(k, n)
        far = 100 * sum(x > 0.5 for x in reach) / n
        name = os.path.basename(path)[:-4]
        print(f"| {name} | {k} of {n} | {100 * k / n:.2f} [{lo:.2f}, {hi:.2f}] | {statistics.mean(reach):.3f} "
              f"| {statistics.median(reach):.3f} | {far:.1f} % |")
