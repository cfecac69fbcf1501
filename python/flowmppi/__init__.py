"""flowmppi for Python: the Rust CFM-MPPI and MPPI social-navigation planners, the
social-force crowd, the replay suites and the evaluation's metrics, numpy in and out.

    import flowmppi
    planner = flowmppi.Planner("cfm-mppi-star", dynamics="unicycle", seed=0)
    env = flowmppi.Environment("sfm", scenario=0)
    control, sequence = planner.plan(env.robot_start(), env.goal, env.observe())

    episode = flowmppi.run_episode(planner, env)      # the closed loop, in Python
    episode.metrics["collision"], episode.metrics["reach_m"]

Arrays are float32: robot state ``(5,) = [x, y, heading, vx, vy]`` (m, rad, m/s), goal
``(2,)``, humans ``(n, 4) = [x, y, vx, vy]`` per row, controls ``(2,)`` and sequences
``(h, 2)`` in the robot's units (unicycle ``(v, ω)``, double integrator ``(a_x, a_y)``).
World frame, metres, seconds; one step is ``DT`` = 0.1 s. Bad input raises ``ValueError``.
"""

from ._native import (
    DT,
    HORIZON,
    PLANNERS,
    Environment,
    Metrics,
    Planner,
    Robot,
    Suite,
    __version__,
    eval_episode,
    sfm_crowd,
    time_plan,
)
from .episode import Episode, run_episode

__all__ = [
    "DT",
    "HORIZON",
    "PLANNERS",
    "Environment",
    "Episode",
    "Metrics",
    "Planner",
    "Robot",
    "Suite",
    "__version__",
    "eval_episode",
    "run_episode",
    "sfm_crowd",
    "time_plan",
]
