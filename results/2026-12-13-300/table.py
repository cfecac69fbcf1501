#!/usr/bin/env python3
"""Markdown tables of summaries.txt beside reference.md §9 (coll % / reach m)."""
import re, sys
from pathlib import Path

REF = {  # reference.md §9, read off the published figure
    "mppi": "1.67/0.18 1.67/0.13 1.33/0.13 1.33/0.10 7.3/2.45 31/0.55 7.7/2.62 33/0.55",
    "cfm": "0/0.06 0/0.07 0.33/0.05 1.0/0.07 7.7/0.84 8.0/0.68 7.0/0.94 11.3/0.64",
    "cfm-mppi": "0.33/0.13 0/0.13 0/0.07 0.33/0.10 7.0/1.12 4.7/0.91 8.3/1.18 9.3/0.87",
    "cfm-mppi-star": "0/0.07 0/0.08 0/0.06 0/0.06 2.3/0.72 3.0/0.67 4.0/0.81 4.7/0.62",
}
COLS = [(e, d) for e in ("ucy", "sdd", "sfm", "sfm-noisy") for d in ("unicycle", "double-integrator")]
SHORT = {"unicycle": "uni", "double-integrator": "DI"}


def main(path):
    runs = {}
    for line in Path(path).read_text().splitlines():
        kv = dict(re.findall(r"(\S+?)=(\S+)", line))
        if "planner" in kv:
            runs[(kv["planner"], kv["env"], kv["dynamics"])] = kv
    head = "| method | " + " | ".join(f"{e.upper() if e in ('ucy', 'sdd') else e} {SHORT[d]}" for e, d in COLS) + " |"
    print(head)
    print("|" + "---|" * (len(COLS) + 1))
    for p in ("mppi", "cfm", "cfm-mppi", "cfm-mppi-star"):
        cells = []
        for e, d in COLS:
            r = runs.get((p, e, d))
            cells.append(f"{float(r['collision_pct']):.1f} / {float(r['reach_m']):.2f}" if r else "–")
        print(f"| ours {p} | " + " | ".join(cells) + " |")
        print(f"| ref {p} | " + " | ".join(c.replace("/", " / ") for c in REF[p].split()) + " |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_name("summaries.txt"))
