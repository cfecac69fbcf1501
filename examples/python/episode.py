# %% [markdown]
# # One crowd episode from Python
#
# CFM-MPPI* (the Rust planner, through the `flowmppi` module) drives a unicycle through the
# social-force crowd of scenario 0, stepped from Python; then the same episode from the Rust
# evaluation, to show they agree bit for bit, and a plot when matplotlib is installed.
#
# Run it as a script (`python examples/python/episode.py [--out episode.png]`) or cell by
# cell (the `# %%` markers) in VS Code or Jupyter. Needs `pip install ./python`.

# %%
import argparse
import time

import numpy as np

import flowmppi

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--planner", default="cfm-mppi-star", choices=flowmppi.PLANNERS)
parser.add_argument("--dynamics", default="unicycle", choices=["unicycle", "double-integrator"])
parser.add_argument("--env", default="sfm", choices=["sfm", "sfm-noisy"])
parser.add_argument("--scenario", type=int, default=0)
parser.add_argument("--out", default="episode.png", help="where to save the plot")
args, _ = parser.parse_known_args()  # tolerate a notebook's own arguments

# %% The closed loop in Python: observe, plan, step the robot, step the crowd, score.
planner = flowmppi.Planner(args.planner, dynamics=args.dynamics, seed=args.scenario)
env = flowmppi.Environment(args.env, scenario=args.scenario)
robot = flowmppi.Robot(args.dynamics)

state, goal = env.robot_start(), env.goal
path, crowd = [state], [env.humans()]
metrics = flowmppi.Metrics(args.scenario, state[:2])
for k in range(env.steps):
    seen = env.observe()
    t0 = time.perf_counter()
    control, plan = planner.plan(state, goal, seen)
    metrics.record_plan((time.perf_counter() - t0) * 1e3, False)
    state = robot.step(state, control)
    env.step(state)
    metrics.record_instant(k + 1, state[:2], env.humans())
    path.append(state)
    crowd.append(env.humans())
m = metrics.finish(goal)
path, crowd = np.array(path), np.array(crowd)  # (81, 5), (81, 20, 4)
print(f"{args.planner} in {args.env} {args.scenario}: collision={m['collision']} "
      f"reach={m['reach_m']:.2f} m min_dist={m['min_dist_m']:.2f} m path={m['path_len_m']:.2f} m")

# %% The same episode from the Rust evaluation (what `flowmppi eval` runs) and from
# flowmppi.run_episode: the controls are the same bits.
rust = flowmppi.eval_episode(args.planner, args.dynamics, args.env, args.scenario)
ep = flowmppi.run_episode(flowmppi.Planner(args.planner, dynamics=args.dynamics, seed=args.scenario),
                          flowmppi.Environment(args.env, scenario=args.scenario))
same = np.array_equal(ep.controls.view(np.uint32), rust["controls"].view(np.uint32))
print(f"controls bit-identical to the Rust evaluation: {same}; "
      f"median plan {np.median(ep.metrics['step_ms']):.1f} ms from Python")

# %% Plot: the robot's path, the humans' tracks, their positions at the end.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot (pip install matplotlib)")
else:
    fig, ax = plt.subplots(figsize=(6, 6))
    for i in range(crowd.shape[1]):
        ax.plot(crowd[:, i, 0], crowd[:, i, 1], color="0.7", lw=0.8)
        ax.add_patch(plt.Circle(crowd[-1, i, :2], 0.25, color="0.5", alpha=0.5))
    ax.plot(path[:, 0], path[:, 1], color="tab:blue", lw=2, label=f"robot ({args.planner})")
    ax.plot(*goal, marker="*", color="tab:red", ms=14, ls="none", label="goal")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{args.env} scenario {args.scenario}: reach {m['reach_m']:.2f} m, "
                 f"collision {m['collision']}")
    ax.legend(loc="upper left")
    fig.savefig(args.out, dpi=120, bbox_inches="tight")
    print(f"wrote {args.out}")
