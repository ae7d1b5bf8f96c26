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
            faults += info["fault"]
    finally:
        env.close()
    assert violations == 0 and faults == 0
    assert energy <= base.params.E_max * (1 + 1e-9) and power <= base.params.P_max * (1 + 1e-9)
    assert energy > 0.9 * base.params.E_max  # the agent asked for more than the limits give
    assert steps >= 100 * 150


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
