#!/usr/bin/env python3
"""UCY and SDD (coll % / reach m): the default suites, the clear suites, reference.md §9."""
import re
from pathlib import Path

HERE = Path(__file__).parent
REF = {  # reference.md §9, read off the published figure: UCY uni, UCY DI, SDD uni, SDD DI
    "mppi": "1.67/0.18 1.67/0.13 1.33/0.13 1.33/0.10",
    "cfm": "0/0.06 0/0.07 0.33/0.05 1.0/0.07",
    "cfm-mppi": "0.33/0.13 0/0.13 0/0.07 0.33/0.10",
    "cfm-mppi-star": "0/0.07 0/0.08 0/0.06 0/0.06",
}
COLS = [(e, d) for e in ("ucy", "sdd") for d in ("unicycle", "double-integrator")]
SHORT = {"unicycle": "uni", "double-integrator": "DI"}


def runs(path):
    out = {}
    for line in path.read_text().splitlines():
        kv = dict(re.findall(r"(\S+?)=(\S+)", line))
        if "planner" in kv:
            out[(kv["planner"], kv["env"], kv["dynamics"])] = kv
    return out


def main():
    default = runs(HERE.parent / "2026-12-13-300" / "summaries.txt")
    clear = runs(HERE / "summaries.txt")
    print("| method | suite | " + " | ".join(f"{e.upper()} {SHORT[d]}" for e, d in COLS) + " |")
    print("|" + "---|" * (len(COLS) + 2))
    for p in ("mppi", "cfm", "cfm-mppi", "cfm-mppi-star"):
        for name, rs in (("default", default), ("clear", clear)):
            cells = []
            for e, d in COLS:
                r = rs.get((p, e, d))
                cells.append(f"{float(r['collision_pct']):.1f} / {float(r['reach_m']):.2f}" if r else "–")
            print(f"| ours {p} | {name} | " + " | ".join(cells) + " |")
        print(f"| ref {p} | ? | " + " | ".join(c.replace("/", " / ") for c in REF[p].split()) + " |")


if __name__ == "__main__":
    main()
