"""An episode run from Python gives the Rust evaluation's controls, bit for bit, and the
crowd, the replay suites and the metrics are reachable from Python."""

import numpy as np
import pytest

import flowmppi


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


@pytest.mark.parametrize(
    "planner, dynamics, env, scenario",
    [
        ("cfm-mppi-star", "unicycle", "sfm", 0),
        ("mppi", "double-integrator", "sfm-noisy", 1),
    ],
)
def test_python_episode_matches_the_rust_evaluation_bit_for_bit(planner, dynamics, env, scenario):
    # The Rust evaluation: eval::runner::run_episode, the planner seeded with the scenario
    # index, the built-in default configuration and model -- what `flowmppi eval` runs.
    rust = flowmppi.eval_episode(planner, dynamics, env, scenario)
    # The same episode stepped from Python.
    p = flowmppi.Planner(planner, dynamics=dynamics, seed=scenario)
    ep = flowmppi.run_episode(p, flowmppi.Environment(env, scenario=scenario))
    assert ep.controls.shape == (80, 2) == rust["controls"].shape
    assert np.array_equal(bits(ep.controls), bits(rust["controls"]))
    assert np.array_equal(bits(ep.robot), bits(rust["robot"]))
    assert all(np.array_equal(bits(a), bits(b)) for a, b in zip(ep.observed, rust["observed"]))
    for key in ("collision", "first_collision_step", "collision_steps", "reach_m", "min_dist_m", "path_len_m"):
        assert ep.metrics[key] == rust["metrics"][key], key
    assert ep.metrics["steps"] == 80 and ep.metrics["planner_errors"] == 0


def test_environment_api():
    env = flowmppi.Environment("sfm", scenario=3)
    assert (env.name, env.scenario, env.steps) == ("sfm", 3, 80)
    assert np.array_equal(env.goal, [6.0, 6.0])
    h = env.humans()
    assert h.shape == (20, 4) and h.dtype == np.float32
    assert np.array_equal(env.observe(), h)  # exact observations in "sfm"
    env.step(env.robot_start())
    assert not np.array_equal(env.humans(), h)
    starts, goals, speeds = flowmppi.sfm_crowd(3)
    assert np.array_equal(starts, h[:, :2]) and goals.shape == (20, 2) and speeds.shape == (20,)
    noisy = flowmppi.Environment("sfm-noisy", scenario=3)
    assert np.array_equal(noisy.humans(), h) and not np.array_equal(noisy.observe(), h)
    with pytest.raises(ValueError, match="unknown environment"):
        flowmppi.Environment("moon")
    with pytest.raises(ValueError, match="needs suite="):
        flowmppi.Environment("ucy", 0)
    with pytest.raises(ValueError, match=r"robot_state must have shape"):
        env.step([0, 0])


def write_suite(path):
    """A two-scenario suite in the text format of host/src/data/suite.rs."""
    lines = ["flowmppi-suite 1", "name tiny", "rule test", "selection test", "candidates 2", "scenarios 2"]
    for k in range(2):
        path_xy = " ".join(f"{0.05 * t:.4f} {0.0:.4f}" for t in range(81))
        walker = " ".join(f"{4.0 - 0.05 * t:.4f} {0.3 + 0.1 * k:.4f}" for t in range(81))
        late = " ".join("- -" if t < 20 else f"{2.0:.4f} {1.0 + 0.01 * t:.4f}" for t in range(81))
        lines.append(f"scenario test {k} {10 * k} 0.0000 0.0000 0.000000 4.0000 0.0000 2")
        lines.append(f"path {path_xy}")
        lines.append(f"agent 7 Pedestrian {walker}")
        lines.append(f"agent 8 Biker {late}")
    path.write_text("\n".join(lines) + "\n")


def test_replay_suite_episode_and_metrics(tmp_path):
    f = tmp_path / "tiny.suite"
    write_suite(f)
    suite = flowmppi.Suite(str(f))
    assert (suite.name, len(suite)) == ("tiny", 2)
    assert suite.scenario(1)["agents"] == 2
    env = suite.env(1)
    assert env.humans().shape == (1, 4)  # agent 8 enters at step 20
    p = flowmppi.Planner("mppi", overrides=["mppi.samples=32"], seed=1)
    ep = flowmppi.run_episode(p, env)
    rust = flowmppi.eval_episode("mppi", env="replay", scenario=1, suite=suite, overrides=["mppi.samples=32"])
    assert np.array_equal(bits(ep.controls), bits(rust["controls"]))
    assert ep.metrics["reach_m"] == rust["metrics"]["reach_m"]
    assert ep.humans[25].shape == (2, 4)
    with pytest.raises(ValueError, match="past the end"):
        suite.env(2)
    with pytest.raises(ValueError, match="reading suite"):
        flowmppi.Suite(str(tmp_path / "missing.suite"))


def test_metrics_score_an_episode():
    m = flowmppi.Metrics(0, [0.0, 0.0])
    m.record_plan(5.0, False)
    m.record_instant(1, [0.1, 0.0], [[0.4, 0.0, 0.0, 0.0]])
    m.record_plan(150.0, True)
    m.record_instant(2, [0.2, 0.0], np.zeros((0, 4)))
    d = m.finish([1.0, 0.0])
    assert d["collision"] and d["first_collision_step"] == 1
    assert d["min_dist_m"] == pytest.approx(0.3)
    assert d["deadline_misses"] == 1 and d["planner_errors"] == 1
    assert d["reach_m"] == pytest.approx(0.8)
    with pytest.raises(ValueError, match="already finished"):
        m.finish([1.0, 0.0])
