"""The closed loop in Python, step for step the Rust evaluation's
(``flowmppi_host::eval::runner::run_episode``), so that both give the same controls."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ._native import Environment, Metrics, Planner, Robot


@dataclass
class Episode:
    """One episode: ``controls (T, 2)``, ``robot (T+1, 5)`` states, the true ``humans`` and
    the ``observed`` ones per instant (lists of ``(n, 4)``), the ``goal (2,)`` and the
    evaluation's ``metrics`` (a dict: collision, reach_m, min_dist_m, step_ms, …)."""

    controls: np.ndarray
    robot: np.ndarray
    humans: list = field(default_factory=list)
    observed: list = field(default_factory=list)
    goal: np.ndarray = field(default_factory=lambda: np.zeros(2, np.float32))
    metrics: dict = field(default_factory=dict)


def run_episode(
    planner: Planner,
    env: Environment,
    robot: Optional[Robot] = None,
    max_steps: Optional[int] = None,
    collision_radius: float = 0.5,
    deadline_ms: float = 100.0,
) -> Episode:
    """Runs ``env`` (at time 0) with ``planner`` (reset it first for a fresh episode).

    Step ``k``: observe the humans at ``k·dt``; plan (timed); execute the control with the
    robot model (when ``plan`` raises ``ValueError`` the robot brakes and the step counts as
    a planner error); move the humans; score robot and true humans at ``(k+1)·dt``.
    """
    robot = robot or Robot(planner.dynamics)
    goal = env.goal
    state = env.robot_start()
    steps = env.steps if max_steps is None else min(max_steps, env.steps)
    metrics = Metrics(env.scenario, state[:2], collision_radius, deadline_ms)
    states, humans, observed, controls = [state], [env.humans()], [], []
    for k in range(steps):
        seen = env.observe()
        t0 = time.perf_counter()
        try:
            control, _ = planner.plan(state, goal, seen)
            failed = False
        except ValueError:
            control, failed = None, True
        ms = (time.perf_counter() - t0) * 1e3
        if failed:
            control = robot.brake(state)
        metrics.record_plan(ms, failed)
        if planner.last_step_intervened:
            metrics.record_intervention()
        state = robot.step(state, control)
        env.step(state)
        now = env.humans()
        metrics.record_instant(k + 1, state[:2], now)
        states.append(state)
        humans.append(now)
        observed.append(seen)
        controls.append(control)
    return Episode(
        controls=np.array(controls, dtype=np.float32).reshape(-1, 2),
        robot=np.array(states, dtype=np.float32),
        humans=humans,
        observed=observed,
        goal=goal,
        metrics=metrics.finish(goal),
    )
