"""seaic/Reach-v0 (seaic.gym): Gymnasium's own env checker passes; whatever a random agent commands (the reference
anywhere in the workspace, the stiffness a quarter to all of the preset's), the independent monitor finds no
violation of E_max, P_max or the tank ledger and the controller no fault; a policy that commands the goal gets
closer; bad arguments are refused by name."""

from __future__ import annotations

import importlib.util
import warnings

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("gymnasium") is None or importlib.util.find_spec("mujoco") is None,
    reason="gymnasium or mujoco is missing",
)


@pytest.fixture(scope="module")
def gym():
    import seaic.gym

    return seaic.gym


@pytest.mark.parametrize("stiffness", [False, True])
def test_gymnasiums_env_checker_passes(gym, stiffness):
    import gymnasium
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("seaic/Reach-v0", stiffness_action=stiffness)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env.unwrapped)
        # the only warnings: the observation's unbounded Box (q-dot, the energies have no hard bound)
        messages = [str(w.message) for w in caught if "gymnasium" in str(w.filename)]
        assert all("infinity" in m for m in messages), messages
        assert env.action_space.shape == (4 if stiffness else 3,)
    finally:
        env.close()


@pytest.mark.parametrize("stiffness", [False, True])
def test_no_random_episode_breaks_a_limit(gym, stiffness):
    """100 episodes of 200 steps (2 s each): the examples' script runs 1000 (docs/gym.md)."""
    import gymnasium

    env = gymnasium.make("seaic/Reach-v0", stiffness_action=stiffness)
    base = env.unwrapped
    env.action_space.seed(1)
    energy = power = 0.0
    violations = faults = steps = 0
    try:
        for k in range(100):
            env.reset(seed=k)
            done = False
            while not done:
                _, reward, terminated, truncated, info = env.step(env.action_space.sample())
                assert reward == -info["distance"] and np.isfinite(reward)
                energy, power = max(energy, info["total_energy"]), max(power, info["controller_power"])
                steps += 1
                done = terminated or truncated
            violations += info["monitor_violations"]
            assert info["rate_held_violations"] == 0  # the LWR 4+ preset has no torque-rate limit
            faults += info["fault"]
    finally:
        env.close()
    assert violations == 0 and faults == 0
    assert energy <= base.params.E_max * (1 + 1e-9) and power <= base.params.P_max * (1 + 1e-9)
    assert energy > 0.9 * base.params.E_max  # the agent asked for more than the limits give
    assert steps >= 100 * 150


def test_on_the_panda_only_the_rate_limits_priority_passes_p_max(gym):
    """The Panda preset carries libfranka's 1000 N m/s torque-rate limit, which has priority over P_max
    (docs/controller.md, step 8): a random agent's reference jumps make the monitor count power above P_max, and
    every such sample is one where the rate limit held the torque (seaic.invariants.rate_limit_had_priority).
    E_max holds throughout, and the LWR 4+ (no rate limit) has none at all (the test above)."""
    import gymnasium

    env = gymnasium.make("seaic/Reach-v0", robot="panda")
    base = env.unwrapped
    env.action_space.seed(0)
    violations = held = 0
    energy = 0.0
    try:
        for k in range(20):
            env.reset(seed=k)
            done = False
            while not done:
                _, _, terminated, truncated, info = env.step(env.action_space.sample())
                energy = max(energy, info["total_energy"])
                done = terminated or truncated
            violations += info["monitor_violations"]
            held += info["rate_held_violations"]
            assert base.monitor.report.energy.count == 0 and base.monitor.report.tank.count == 0
            assert not info["fault"]
    finally:
        env.close()
    assert violations > 0  # the exception occurs: a check that it is counted apart, not that it never happens
    assert held == violations
    assert energy <= base.params.E_max * (1 + 1e-9)


def test_actions_of_the_wrong_shape_or_not_finite_are_refused(gym):
    env = gym.ReachEnv()
    try:
        env.reset(seed=0)
        for bad, what in (([np.nan, 0.0, 0.0], "not finite"), ([1.0, 2.0], "shape"), ([[1.0, 2.0, 3.0]], "shape")):
            with pytest.raises(ValueError, match=what):
                env.step(bad)
        _, _, _, _, info = env.step([1e300, -1e300, 0.0])  # huge but finite: clipped to the workspace's edge
        assert not info["fault"] and np.allclose(env.reference[:3, 3] - env.start[:3, 3], [0.15, -0.15, 0.0])
    finally:
        env.close()


def test_commanding_the_goal_gets_closer_and_the_goal_is_drawn_from_the_seed(gym):
    env = gym.ReachEnv()
    try:
        _, first = env.reset(seed=5)
        goal = env.goal.copy()
        env.reset(seed=5)
        assert np.array_equal(env.goal, goal)  # the seed draws the goal
        action = np.clip((env.goal - env.start[:3, 3]) / env.workspace, -1, 1)
        for _ in range(200):
            _, _, terminated, _, info = env.step(action)
            if terminated:
                break
        assert info["distance"] < 0.5 * first["distance"]
        assert info["monitor_violations"] == 0
    finally:
        env.close()


def test_bad_arguments_are_refused_by_name(gym):
    for kwargs, name in (({"frame_skip": 0}, "frame_skip"), ({"workspace": (0.1, 0.1)}, "workspace"),
                         ({"goal_tolerance": 0.0}, "goal_tolerance")):  # fmt: skip
        with pytest.raises(ValueError, match=name):
            gym.ReachEnv(**kwargs)
