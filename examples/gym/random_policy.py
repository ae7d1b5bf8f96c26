"""seaic/Reach-v0 under a random policy and under a scripted one: no episode breaks E_max or P_max whatever the agent
commands (the independent monitor counts), and the scripted policy, which commands the goal, reaches it.

    python examples/gym/random_policy.py [--episodes 1000] [--stiffness]
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np

import seaic.gym  # noqa: F401 - registers seaic/Reach-v0


def run(episodes: int, stiffness: bool, scripted: bool) -> dict:
    env = gymnasium.make("seaic/Reach-v0", stiffness_action=stiffness)
    base = env.unwrapped
    totals = {"episodes": episodes, "steps": 0, "violations": 0, "faults": 0, "reached": 0, "max_energy": 0.0,
              "max_power": 0.0}  # fmt: skip
    env.action_space.seed(0)
    began = time.perf_counter()
    for k in range(episodes):
        env.reset(seed=k)
        done = False
        while not done:
            if scripted:
                action = np.clip((base.goal - base.start[:3, 3]) / base.workspace, -1, 1)
                action = np.append(action, 1.0) if stiffness else action
            else:
                action = env.action_space.sample()
            _, _, terminated, truncated, info = env.step(action)
            totals["steps"] += 1
            totals["max_energy"] = max(totals["max_energy"], info["total_energy"])
            totals["max_power"] = max(totals["max_power"], info["controller_power"])
            done = terminated or truncated
        totals["violations"] += info["monitor_violations"]
        totals["faults"] += info["fault"]
        totals["reached"] += info["distance"] < base.goal_tolerance
    totals["seconds"] = time.perf_counter() - began
    totals["E_max"], totals["P_max"] = base.params.E_max, base.params.P_max
    env.close()
    return totals


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--stiffness", action="store_true", help="the agent sets the stiffness too")
    args = parser.parse_args()
    for scripted in (False, True):
        t = run(args.episodes, args.stiffness, scripted)
        print(f"{'scripted' if scripted else 'random'} policy: {t['episodes']} episodes, {t['steps']} steps in "
              f"{t['seconds']:.1f} s; monitor violations {t['violations']}, faults {t['faults']}, goal reached in "
              f"{t['reached']}; max E_tot {t['max_energy']:.6f} J (E_max {t['E_max']}), max P_c {t['max_power']:.6f} W "
              f"(P_max {t['P_max']})")  # fmt: skip
