#!/usr/bin/env python3
"""Reference configuration against the default, cell by cell.

usage: compare.py POINTS.csv OLD_SUMMARIES.txt[:SUFFIX] ...

POINTS.csv is a `flowmppi sweep` points.csv (the default configuration); each OLD_SUMMARIES
file holds `summary …` lines of `flowmppi eval` runs with the reference configuration. A
`:SUFFIX` appends to the env names of that file (e.g. `:-clear` for the clear suites, whose
runs were named `ucy`/`sdd`). Prints one markdown table per planner: rows = environments,
columns = robots, cells "reference → default" as collision % / mean reach m.
"""
import csv
import sys

from table import print_tables


def parse_summaries(path, suffix):
    out = {}
    for line in open(path):
        if not line.startswith("summary "):
            continue
        kv = dict(t.split("=", 1) for t in line.split()[1:] if "=" in t)
        out[(kv["planner"], kv["env"] + suffix, kv["dynamics"])] = (float(kv["collision_pct"]), float(kv["reach_m"]))
    return out


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    old = {}
    for arg in sys.argv[2:]:
        path, _, suffix = arg.partition(":")
        old.update(parse_summaries(path, suffix))
    print("Cells: collision % / mean reach m, reference configuration → default.\n")

    def cell(p, e, d, new):
        ref = old.get((p, e, d))
        n = f"{float(new['collision_pct']):.2f} / {float(new['reach_mean_m']):.3f}" if new else "–"
        o = f"{ref[0]:.2f} / {ref[1]:.3f}" if ref else "–"
        return f"{o} → {n}"

    print_tables(rows, cell)

if __name__ == "__main__":
    main()
