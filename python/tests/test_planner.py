"""The planner API: numpy in and out, bad input raises ValueError, never a crash."""

import math

import numpy as np
import pytest

import flowmppi

STATE = np.array([0.0, 0.0, 0.0, 0.0, 0.0], np.float32)
GOAL = np.array([6.0, 6.0], np.float32)
HUMANS = np.array([[2.0, 2.0, -0.5, 0.0], [4.0, 1.0, 0.0, 0.5]], np.float32)


@pytest.mark.parametrize("name", flowmppi.PLANNERS)
@pytest.mark.parametrize("dynamics", ["unicycle", "double-integrator"])
def test_every_planner_plans_on_both_robots(name, dynamics):
    p = flowmppi.Planner(name, dynamics=dynamics, seed=3, overrides=["mppi.samples=20", "refine.samples=8"])
    assert (p.name, p.dynamics) == (name, dynamics)
    control, seq = p.plan(STATE, GOAL, HUMANS)
    assert control.shape == (2,) and control.dtype == np.float32
    assert seq.shape == (flowmppi.HORIZON, 2) and seq.dtype == np.float32
    assert np.array_equal(seq[0], control)
    assert np.all(np.abs(control) <= 2.0)
    assert math.isfinite(p.last_cost)
    # The horizon shrinks by one step per call (an 80-step episode).
    _, seq2 = p.plan(STATE, GOAL, HUMANS)
    assert seq2.shape == (flowmppi.HORIZON - 1, 2)


def test_same_seed_same_bits_and_reset_repeats():
    a = flowmppi.Planner("cfm-mppi-star", seed=5)
    b = flowmppi.Planner("cfm-mppi-star", seed=5)
    ua, sa = a.plan(STATE, GOAL, HUMANS)
    ub, sb = b.plan(STATE, GOAL, HUMANS)
    assert np.array_equal(sa.view(np.uint32), sb.view(np.uint32))
    a.reset(5)
    uc, _ = a.plan(STATE, GOAL, HUMANS)
    assert np.array_equal(ua.view(np.uint32), uc.view(np.uint32))
    assert len(a.candidates()) == 200  # the paper's S = 200 guided samples
    assert flowmppi.Planner("mppi").candidates() == []


def test_array_likes_and_no_humans_are_accepted():
    p = flowmppi.Planner("mppi", overrides={"mppi.samples": 16})
    for humans in (None, [], np.zeros((0, 4)), np.zeros((0,))):
        control, _ = p.plan([0, 0, 0, 0, 0], (6, 6), humans)
        assert control.shape == (2,)
    p.plan(STATE.astype(np.float64), GOAL.astype(np.float64), HUMANS.astype(np.float64).tolist())
    p.plan(STATE, GOAL, np.asfortranarray(np.vstack([HUMANS, HUMANS]))[::2])  # strided views


@pytest.mark.parametrize(
    "state, goal, humans, message",
    [
        (np.zeros(4), GOAL, HUMANS, r"robot_state must have shape \(5,\)"),
        (np.zeros((1, 5)), GOAL, HUMANS, r"robot_state must have shape \(5,\)"),
        (STATE, np.zeros(3), HUMANS, r"goal must have shape \(2,\)"),
        (STATE, GOAL, np.zeros((2, 3)), r"humans must have shape \(n, 4\)"),
        (STATE, GOAL, np.zeros(4), r"humans must have shape \(n, 4\)"),
        (STATE, GOAL, np.zeros((1, 2, 4)), r"humans must have shape \(n, 4\)"),
        ("abc", GOAL, HUMANS, r"robot_state: not an array of numbers"),
        (STATE, GOAL, [[1, 2, 3, 4], [1, 2]], r"humans: not an array of numbers"),
        # What the core rejects, in the core's words.
        (np.array([np.nan, 0, 0, 0, 0]), GOAL, HUMANS, r"^robot state is not finite$"),
        (np.array([0, 0, np.inf, 0, 0]), GOAL, HUMANS, r"^robot state is not finite$"),
        (STATE, np.array([np.nan, 1.0]), HUMANS, r"^goal is not finite$"),
    ],
)
@pytest.mark.parametrize("name", ["mppi", "cfm-mppi-star"])
def test_bad_arrays_raise_value_error(name, state, goal, humans, message):
    p = flowmppi.Planner(name, overrides=["mppi.samples=8", "refine.samples=8"])
    with pytest.raises(ValueError, match=message):
        p.plan(state, goal, humans)
    # ... and the planner stays usable.
    control, _ = p.plan(STATE, GOAL, HUMANS)
    assert np.all(np.isfinite(control))


def test_nan_humans_follow_the_core_rule():
    # A human with a non-finite position is ignored, one with a non-finite velocity counts as
    # standing still: the same bits as without that human, or with it at zero velocity.
    p = flowmppi.Planner("mppi", overrides=["mppi.samples=16"])

    def first_control(humans):
        p.reset(0)
        return p.plan(STATE, GOAL, humans)[0].view(np.uint32)

    without = first_control(HUMANS[:1])
    assert np.array_equal(first_control(np.vstack([HUMANS[:1], [[np.nan, 1.0, 0.0, 0.0]]])), without)
    standing = first_control(np.vstack([HUMANS[:1], [[1.0, 1.0, 0.0, 0.0]]]))
    assert np.array_equal(first_control(np.vstack([HUMANS[:1], [[1.0, 1.0, np.inf, np.nan]]])), standing)
    assert not np.array_equal(standing, without)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"name": "nope"}, "unknown planner"),
        ({"dynamics": "boat"}, "unknown dynamics"),
        ({"overrides": ["mppi.samples=0"]}, "mppi.samples"),
        ({"overrides": ["sampler.nonsense=1"]}, "nonsense"),
        ({"overrides": ["noequals"]}, "KEY=VALUE"),
        ({"config": "/nonexistent/planner.toml"}, "reading /nonexistent/planner.toml"),
        ({"model": b"FMVF not a blob"}, "not a valid model blob"),
        ({"model": "/nonexistent/model.fmb"}, "reading model"),
        ({"model": 42}, "model must be"),
    ],
)
def test_bad_construction_raises_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        flowmppi.Planner(**kwargs)


def test_models_and_configs(tmp_path):
    for model in ("mlp-h128", "mlp-h128-int8"):
        flowmppi.Planner("cfm", model=model).plan(STATE, GOAL, HUMANS)
    cfg = tmp_path / "p.toml"
    cfg.write_text("[refine]\nsamples = 8\n")
    for config in ("reference", "default", str(cfg), cfg):
        flowmppi.Planner("cfm-mppi-star", config=config).plan(STATE, GOAL, HUMANS)
    bad = tmp_path / "bad.toml"
    bad.write_text("[refine]\nsamples = -1\n")
    with pytest.raises(ValueError):
        flowmppi.Planner(config=bad)


def test_a_warm_start_that_runs_into_a_human_restarts_cold():
    # CFM-MPPI*'s default samples cold when its previous plan (towards the goal, up the
    # diagonal) comes within 0.5 m of a human's prediction; with the clearance at 0 it never does.
    human = np.array([[0.6, 0.6, 0.0, 0.0]], np.float32)
    none = np.zeros((0, 4), np.float32)
    for dynamics in ("unicycle", "double-integrator"):
        for overrides, restarts in (([], True), (["warm.restart_clearance_m=0"], False)):
            p = flowmppi.Planner("cfm-mppi-star", dynamics=dynamics, seed=3, overrides=["refine.samples=8", *overrides])
            p.plan(STATE, GOAL, none)
            assert not p.last_step_restarted, "the first step is cold anyway"
            p.plan(STATE, GOAL, human)
            assert p.last_step_restarted == restarts, (dynamics, overrides)


def test_the_previous_plan_can_be_kept_as_a_candidate():
    # Off nothing is kept; on (the default's unicycle), the first step has nothing to keep
    # and in an empty scene the last plan wins again within a few steps of the robot following it.
    none = np.zeros((0, 4), np.float32)
    for dynamics in ("unicycle", "double-integrator"):
        robot = flowmppi.Robot(dynamics)
        off = flowmppi.Planner(
            "cfm-mppi-star", dynamics=dynamics, seed=3, overrides=["refine.samples=8", "refine.keep_previous_plan=false"]
        )
        on = flowmppi.Planner(
            "cfm-mppi-star", dynamics=dynamics, seed=3, overrides=["refine.samples=8", "refine.keep_previous_plan=true"]
        )
        u, _ = on.plan(STATE, GOAL, none)
        assert not on.last_step_kept_plan, "nothing to keep at the first step"
        s, kept = STATE, []
        for _ in range(10):
            off.plan(s, GOAL, none)
            assert not off.last_step_kept_plan
            s = robot.step(s, u)
            u, _ = on.plan(s, GOAL, none)
            kept.append(on.last_step_kept_plan)
        assert any(kept), dynamics


def _candidate_wins(planner, override, goal, won_attr):
    """Steps a robot for 10 steps towards `goal` in an empty scene, with and without `override`;
    returns, per dynamics, whether the candidate the override keeps ever won (it never may
    without it)."""
    none = np.zeros((0, 4), np.float32)
    wins = {}
    for dynamics in ("unicycle", "double-integrator"):
        robot = flowmppi.Robot(dynamics)
        base = ["refine.samples=8"] if planner == "cfm-mppi-star" else []
        off = flowmppi.Planner(planner, dynamics=dynamics, seed=3, overrides=base)
        on = flowmppi.Planner(planner, dynamics=dynamics, seed=3, overrides=base + [override])
        s, won = STATE, []
        for _ in range(10):
            off.plan(s, goal, none)
            assert not getattr(off, won_attr)
            u, _ = on.plan(s, goal, none)
            won.append(getattr(on, won_attr))
            s = robot.step(s, u)
        wins[dynamics] = any(won)
    return wins


def test_a_braking_plan_can_be_kept_as_a_candidate():
    # A robot standing at its goal keeps standing: the braking plan wins.
    wins = _candidate_wins(
        "cfm-mppi-star", "refine.keep_braking_plan=true", STATE[:2].copy(), "last_step_braking_plan"
    )
    assert all(wins.values()), wins


def test_a_goal_plan_can_be_kept_as_a_candidate():
    # With the way to a goal behind the robot clear, the straight plan is the cheapest candidate
    # of CFM (which executes its cheapest candidate unrefined) at times.
    goal = STATE[:2] + np.array([-3.0, 2.0], np.float32)
    wins = _candidate_wins("cfm", "refine.goal_plan_speed=1.2", goal, "last_step_goal_plan")
    assert all(wins.values()), wins


def test_robot_model():
    r = flowmppi.Robot("unicycle")
    s = r.step(STATE, [1.0, 0.0])
    assert s.dtype == np.float32 and s.shape == (5,)
    assert s[0] == pytest.approx(0.1)
    states = r.rollout(STATE, np.ones((3, 2)))
    assert states.shape == (3, 5)
    assert np.array_equal(r.brake(s), [0.0, 0.0])
    di = flowmppi.Robot("double_integrator")
    assert di.dynamics == "double-integrator"
    with pytest.raises(ValueError):
        r.step(STATE, [1.0])


def test_threads_share_a_planner_without_deadlock():
    # plan() runs without the GIL; several Python threads on one planner take turns.
    import threading

    p = flowmppi.Planner("mppi", overrides=["mppi.samples=32"])
    errors = []

    def work():
        try:
            for _ in range(20):
                p.plan(STATE, GOAL, HUMANS)
                p.reset(0)
                p.last_cost
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert not any(t.is_alive() for t in threads), "deadlock"
    assert errors == []


def test_the_goal_hold_stands_at_the_goal_and_steps_aside_for_a_human():
    # With `goal_hold.radius_m`, a robot at its goal brakes and stands; someone walking at it
    # makes the planner take over; off, the planner's control passes.
    at_goal = np.array([6.0, 6.0], np.float32) + np.float32(0.01)
    walker = np.array([[7.0, 6.0, -1.0, 0.0]], np.float32)
    for dynamics in ("unicycle", "double-integrator"):
        on = flowmppi.Planner("mppi", dynamics=dynamics, seed=3, overrides=["mppi.samples=16", "goal_hold.radius_m=0.05"])
        off = flowmppi.Planner("mppi", dynamics=dynamics, seed=3, overrides=["mppi.samples=16"])
        u, seq = on.plan(STATE.copy() + np.array([6.0, 6.0, 0, 0, 0], np.float32), at_goal, np.zeros((0, 4), np.float32))
        assert on.last_step_held_goal and np.array_equal(u, np.zeros(2, np.float32)), dynamics
        assert np.all(seq == 0.0)
        u, _ = on.plan(STATE.copy() + np.array([6.0, 6.0, 0, 0, 0], np.float32), at_goal, walker)
        assert not on.last_step_held_goal, dynamics
        off.plan(STATE, GOAL, HUMANS)
        assert not off.last_step_held_goal
