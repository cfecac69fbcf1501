#!/usr/bin/env python3
"""figure.svg: one long episode (sfm-far scene 69000, cfm-mcu, unicycle, receding horizon) with
the goal hold off and on: the robot's distance to its goal and its speed over the 40 s.
Needs the Python module (`pip install ./python`). The episode is the evaluation's step for step
(`flowmppi.run_episode`); the planner seed here is the scene index, as in the note's check.

usage: figure.py [OUT.svg]   (from this folder)
"""
import sys
import numpy as np
import flowmppi

SCENE = 69000
out = sys.argv[1] if len(sys.argv) > 1 else "figure.svg"
series = {}
for label, sets in (("off", []), ("on", ["goal_hold.radius_m=0.05"])):
    p = flowmppi.Planner("cfm-mppi-star", "unicycle", config="../../configs/mcu.toml", seed=SCENE,
                         overrides=["horizon.mode=receding", *sets])
    ep = flowmppi.run_episode(p, flowmppi.Environment("sfm-far", scenario=SCENE))
    d = np.linalg.norm(ep.robot[:, :2] - ep.goal, axis=1)
    v = np.linalg.norm(np.diff(ep.robot[:, :2], axis=0), axis=1) / 0.1
    series[label] = (d, v, ep.metrics)

W, H, L, R, T, B = 760, 420, 60, 20, 30, 40
ph = (H - T - B - 30) / 2
colors = {"off": "#d95f02", "on": "#1b9e77"}
parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         '<rect width="100%" height="100%" fill="white"/>']
n = len(series["off"][0])
x = lambda k: L + (W - L - R) * k / (n - 1)
for row, (name, idx, top, ticks) in enumerate((("distance to goal, m (log)", 0, None, None), ("speed, m/s", 1, 2.2, [0, 1, 2]))):
    y0 = T + row * (ph + 30)
    if idx == 0:
        lo, hi = np.log10(0.005), np.log10(30.0)
        y = lambda val: y0 + ph * (1 - (np.log10(max(val, 0.005)) - lo) / (hi - lo))
        ticks = [0.01, 0.05, 0.3, 1, 10]
    else:
        y = lambda val: y0 + ph * (1 - min(val, top) / top)
    parts.append(f'<rect x="{L}" y="{y0:.1f}" width="{W - L - R}" height="{ph:.1f}" fill="none" stroke="#999"/>')
    parts.append(f'<text x="{L}" y="{y0 - 6:.1f}">{name}</text>')
    for t in ticks:
        parts.append(f'<line x1="{L}" x2="{W - R}" y1="{y(t):.1f}" y2="{y(t):.1f}" stroke="#eee"/>')
        parts.append(f'<text x="{L - 6}" y="{y(t) + 4:.1f}" text-anchor="end">{t:g}</text>')
    for label, (d, v, m) in series.items():
        vals = d if idx == 0 else v
        pts = " ".join(f"{x(k):.1f},{y(float(val)):.1f}" for k, val in enumerate(vals))
        parts.append(f'<polyline points="{pts}" fill="none" stroke="{colors[label]}" stroke-width="1.2"/>')
for s in range(0, 41, 5):
    parts.append(f'<text x="{x(s * 10):.1f}" y="{H - B + 16}" text-anchor="middle">{s}</text>')
parts.append(f'<text x="{(W + L) / 2:.0f}" y="{H - 8}" text-anchor="middle">time, s</text>')
for i, (label, (d, v, m)) in enumerate(series.items()):
    parts.append(f'<text x="{W - R - 330}" y="{T + 16 + 15 * i}" fill="{colors[label]}">goal hold {label}: final {d[-1]:.3f} m, '
                 f'path {m["path_len_m"]:.1f} m</text>')
parts.append("</svg>")
open(out, "w").write("\n".join(parts) + "\n")
for label, (d, v, m) in series.items():
    print(label, f"final {d[-1]:.3f} m path {m['path_len_m']:.1f} m collision {m['collision']}")
