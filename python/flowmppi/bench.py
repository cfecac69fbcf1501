"""Per-call overhead of the binding: ``Planner.plan`` timed from Python beside the same call
timed inside Rust (``time_plan``), on the same planner and observation, each call after a
reset so that every call plans the same first step.

    python -m flowmppi.bench            # prints one line per planner
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from ._native import Environment, Planner, time_plan


def overhead(name: str = "mppi", overrides=None, repeats: int = 200, scenario: int = 0) -> dict:
    """Median seconds of ``plan`` called from Python and timed inside Rust, and the median
    of their paired differences: the binding's overhead per call (argument conversion, the
    output arrays, releasing and taking back the GIL)."""
    env = Environment("sfm", scenario=scenario)
    planner = Planner(name, overrides=overrides, seed=0)
    state, goal, humans = env.robot_start(), env.goal, env.observe()
    for _ in range(5):  # warm up caches and allocations
        planner.reset(0)
        planner.plan(state, goal, humans)
    # Paired rounds (one call timed from Python, then one timed inside Rust), so that a busy
    # machine slows both sides of a pair alike; the overhead is the median paired difference.
    py, rust, diff = [], [], []
    for _ in range(repeats):
        planner.reset(0)
        t0 = time.perf_counter()
        planner.plan(state, goal, humans)
        p = time.perf_counter() - t0
        r = time_plan(planner, state, goal, humans, repeats=1, seed=0)[0]
        py.append(p)
        rust.append(r)
        diff.append(p - r)
    py_med, rust_med = statistics.median(py), statistics.median(rust)
    return {
        "planner": name,
        "overrides": overrides,
        "humans": int(np.asarray(humans).shape[0]),
        "python_median_s": py_med,
        "rust_median_s": rust_med,
        "overhead_s": statistics.median(diff),
    }


def describe(r: dict) -> str:
    return (
        f"bench planner={r['planner']} overrides={r['overrides']} humans={r['humans']} "
        f"python_median_us={r['python_median_s'] * 1e6:.1f} rust_median_us={r['rust_median_s'] * 1e6:.1f} "
        f"overhead_us={r['overhead_s'] * 1e6:.1f}"
    )


if __name__ == "__main__":
    for name, ov in [("mppi", ["mppi.samples=10"]), ("mppi", None), ("cfm-mppi-star", None)]:
        print(describe(overhead(name, ov, repeats=200 if name == "mppi" else 20)))
