#!/usr/bin/env python3
"""The paper-size follow-ups' rule (README.md): KS (paper-ks-*) and KU (paper-uni-*). Per set,
each variant's cells (collisions / mean reach m (median)), the collisions, Σ of
(collision % + mean reach m), and whether the candidate collides no more often with a lower Σ."""
import csv
import os

here = os.path.dirname(os.path.abspath(__file__))
followups = {
    "KS (kept plan, w_safe x 1.2)": {"screen 32000 + ucy-off0625": ["paper-ks-32000", "paper-ks-ucy-off0625"],
                                      "confirmation 33000": ["paper-ks-33000"]},
    "KU (kept plan, unicycle)": {"screen 34000 + ucy-off0875": ["paper-uni-34000", "paper-uni-ucy-off0875"],
                                 "confirmation 35000": ["paper-uni-35000"]},
}
for label, sets in followups.items():
    print(f"\n{label}\n")
    for set_name, dirs in sets.items():
        cells = {}
        for d in dirs:
            p = os.path.join(here, d, "points.csv")
            if not os.path.exists(p):
                continue
            for r in csv.DictReader(open(p)):
                v = "shipped" if r["sets"] == "" else "candidate"
                cells.setdefault(v, {})[(r["env"], r["dynamics"])] = (
                    int(r["collisions"]), float(r["collision_pct"]), float(r["reach_mean_m"]), float(r["reach_median_m"]))
        if len(cells) < 2:
            print(f"{set_name}: not run\n")
            continue
        order = sorted(cells["shipped"])
        print(f"{set_name}\n")
        print("| variant | " + " | ".join(f"{e} {d}" for e, d in order) + " | collisions | Σ |")
        print("|---" * (len(order) + 3) + "|")
        tot = {}
        for v in ("shipped", "candidate"):
            c = cells[v]
            coll = sum(c[x][0] for x in order)
            s = sum(c[x][1] + c[x][2] for x in order)
            tot[v] = (coll, s)
            print(f"| {v} | " + " | ".join(f"{c[x][0]} / {c[x][2]:.3f} ({c[x][3]:.3f})" for x in order)
                  + f" | {coll} | {s:.2f} |")
        ok = tot["candidate"][0] <= tot["shipped"][0] and tot["candidate"][1] < tot["shipped"][1]
        print(f"\n{set_name}: " + ("favours the candidate" if ok else "does not favour it") + "\n")
