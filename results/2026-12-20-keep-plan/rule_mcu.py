#!/usr/bin/env python3
"""The microcontroller follow-up's rule (README.md) over mcu-{uni,di}-{30000,31000}/points.csv:
per robot, each variant's cells (collisions / mean reach m (median)), Σ of (collision % + mean
reach m) per set, the candidate (lowest Σ on set 1 among the non-shipped variants) and the
verdict."""
import csv
import os

here = os.path.dirname(os.path.abspath(__file__))
name = {"": "shipped", "refine.keep_previous_plan=true": "K",
        "refine.keep_previous_plan=true;sampler.flow_reward=predicted;sampler.flow_guided_steps=15": "KG"}
for robot, tag in (("unicycle", "uni"), ("double-integrator", "di")):
    sets = {}
    for k in ("30000", "31000"):
        p = os.path.join(here, f"mcu-{tag}-{k}", "points.csv")
        if not os.path.exists(p):
            continue
        for r in csv.DictReader(open(p)):
            v = name.get(r["sets"], r["sets"])
            sets.setdefault(k, {}).setdefault(v, {})[r["env"]] = (
                int(r["collisions"]), float(r["collision_pct"]), float(r["reach_mean_m"]), float(r["reach_median_m"]))
    print(f"\n{robot}\n")
    print("| variant | set | sfm | sfm-noisy | collisions | Σ |")
    print("|---|---|---|---|---|---|")
    sigma = {}
    for k, vs in sets.items():
        for v, c in vs.items():
            coll = sum(x[0] for x in c.values())
            s = sum(x[1] + x[2] for x in c.values())
            sigma[(k, v)] = (coll, s)
            cells = " | ".join(f"{c[e][0]} / {c[e][2]:.3f} ({c[e][3]:.3f})" for e in ("sfm", "sfm-noisy"))
            print(f"| {v} | {k} | {cells} | {coll} | {s:.2f} |")
    if "30000" not in sets:
        continue
    cands = [v for v in sets["30000"] if v != "shipped"]
    cand = min(cands, key=lambda v: sigma[("30000", v)][1])
    ok = all(k in sets and sigma[(k, cand)][0] <= sigma[(k, "shipped")][0] and sigma[(k, cand)][1] < sigma[(k, "shipped")][1]
             for k in ("30000", "31000"))
    print(f"\ncandidate {cand}: " + ("lands (both sets: no more collisions, lower Σ)" if ok else "does not land"))
