#!/usr/bin/env python3
"""Markdown tables from a `flowmppi sweep` points.csv, beside the paper (reference.md §9).

usage: table.py POINTS.csv [--point N]

One table per planner: rows = environments, columns = robots; each cell
"collision % [Wilson 95 %] / mean reach m ±95 % (median)". The paper's cell follows in brackets
where reference.md §9 has one.
"""
import csv
import sys

PAPER = {  # (planner, env, dynamics) -> (collision %, reach m), reference.md §9
}
_ROWS = {
    "mppi": [(1.67, 0.18), (1.67, 0.13), (1.33, 0.13), (1.33, 0.10), (7.3, 2.45), (31, 0.55), (7.7, 2.62), (33, 0.55)],
    "cfm": [(0, 0.06), (0, 0.07), (0.33, 0.05), (1.0, 0.07), (7.7, 0.84), (8.0, 0.68), (7.0, 0.94), (11.3, 0.64)],
    "cfm-mppi": [(0.33, 0.13), (0, 0.13), (0, 0.07), (0.33, 0.10), (7.0, 1.12), (4.7, 0.91), (8.3, 1.18), (9.3, 0.87)],
    "cfm-mppi-star": [(0, 0.07), (0, 0.08), (0, 0.06), (0, 0.06), (2.3, 0.72), (3.0, 0.67), (4.0, 0.81), (4.7, 0.62)],
}
_COLS = [("ucy", "unicycle"), ("ucy", "double-integrator"), ("sdd", "unicycle"), ("sdd", "double-integrator"),
         ("sfm", "unicycle"), ("sfm", "double-integrator"), ("sfm-noisy", "unicycle"), ("sfm-noisy", "double-integrator")]
for p, cells in _ROWS.items():
    for (e, d), c in zip(_COLS, cells):
        PAPER[(p, e, d)] = c


def main():
    args = sys.argv[1:]
    point = None
    if "--point" in args:
        i = args.index("--point")
        point = args[i + 1]
        del args[i:i + 2]
    rows = list(csv.DictReader(open(args[0])))
    if point is not None:
        rows = [r for r in rows if r["point"] == point]
    print("Cells: collision % [Wilson 95 %] / mean reach m ±95 % (median); the paper's in brackets.\n")
    print_tables(rows, paper_cell)


def paper_cell(p, e, d, r):
    """One cell: the point's rate, interval and reach, then the paper's figure where §9 has one."""
    if r is None:
        return "–"
    c = (f"{float(r['collision_pct']):.2f} [{float(r['collision_lo_pct']):.2f}, "
         f"{float(r['collision_hi_pct']):.2f}] / {float(r['reach_mean_m']):.3f}"
         f" ±{(float(r['reach_hi_m']) - float(r['reach_lo_m'])) / 2:.3f}"
         f" ({float(r['reach_median_m']):.3f})")
    ref = PAPER.get((p, e, d))
    if ref:
        c += f" [paper {ref[0]:g} / {ref[1]:g}]"
    return c


def print_tables(rows, cell):
    """One markdown table per planner of points.csv `rows`: environments down, robots across,
    each cell `cell(planner, env, dynamics, row or None)`."""
    planners = list(dict.fromkeys(r["planner"] for r in rows))
    envs = list(dict.fromkeys(r["env"] for r in rows))
    dyns = list(dict.fromkeys(r["dynamics"] for r in rows))
    by_cell = {}
    for r in rows:
        by_cell.setdefault((r["planner"], r["env"], r["dynamics"]), r)
    for p in planners:
        print(f"### {p}\n")
        print("| env | " + " | ".join(dyns) + " |")
        print("|---|" + "---|" * len(dyns))
        for e in envs:
            cells = [cell(p, e, d, by_cell.get((p, e, d))) for d in dyns]
            print(f"| {e} | " + " | ".join(cells) + " |")
        print()

if __name__ == "__main__":
    main()
