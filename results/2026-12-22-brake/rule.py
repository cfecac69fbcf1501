#!/usr/bin/env python3
"""README.md's rule on the sweeps here: per size, robot and set, collisions and
Σ (collision % + mean reach m) over the set's cells, shipped ("") against B."""
import csv
import os

HERE = os.path.dirname(os.path.abspath(__file__))
SETS = {
    "mcu": {"36000": ["mcu-{d}-36000"], "37000": ["mcu-{d}-37000"]},
    "paper": {"36000": ["paper-{d}-36000", "paper-{d}-sdd-off025"], "37000": ["paper-{d}-37000", "paper-{d}-sdd-off075"]},
}
ROBOTS = ["unicycle", "double-integrator"]


def cells(folder):
    path = os.path.join(HERE, folder, "points.csv")
    if not os.path.exists(path):
        return None
    return list(csv.DictReader(open(path)))


for size, sets in SETS.items():
    for robot in ROBOTS:
        verdicts = []
        for k, folders in sets.items():
            rows = []
            for f in folders:
                c = cells(f.format(d=robot))
                if c is None:
                    rows = None
                    break
                rows += c
            if rows is None:
                print(f"{size} {robot} set {k}: not run yet")
                verdicts.append(None)
                continue
            out = {}
            for variant in ["", "refine.keep_braking_plan=true"]:
                mine = [r for r in rows if r["sets"] == variant]
                n = sum(int(r["collisions"]) for r in mine)
                sigma = sum(float(r["collision_pct"]) + float(r["reach_mean_m"]) for r in mine)
                text = ", ".join(
                    f"{r['env']} {r['collisions']} / {float(r['reach_mean_m']):.3f} ({float(r['reach_median_m']):.3f})"
                    for r in mine
                )
                out[variant or "shipped"] = (n, sigma)
                print(f"{size} {robot} set {k} {variant or 'shipped'}: {text}; collisions {n}, Σ {sigma:.2f}")
            (ns, ss), (nb, sb) = out["shipped"], out["refine.keep_braking_plan=true"]
            favours = nb <= ns and sb < ss
            verdicts.append(favours)
            print(f"{size} {robot} set {k}: {'favours B' if favours else 'does not favour B'}")
        if False in verdicts:
            print(f"{size} {robot}: B does not land")
        elif None in verdicts:
            print(f"{size} {robot}: pending")
        else:
            print(f"{size} {robot}: B lands")
        print()
