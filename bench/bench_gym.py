"""seaic/Reach-v0's throughput: env steps per second on one core, for the agent at 100 Hz (frame_skip 10, the
registration's) and at the control rate (frame_skip 1), random actions drawn beforehand (a policy's own cost is not
the environment's), resets included.

    python bench/bench_gym.py [--steps 20000]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import seaic.gym


def measure(frame_skip: int, steps: int) -> float:
    env = seaic.gym.ReachEnv(frame_skip=frame_skip)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, size=(steps, 3))  # the policy's cost is not the env's
    env.reset(seed=0)
    began = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - began
    env.close()
    return steps / elapsed


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=20000)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    for frame_skip in (10, 1):
        rate = measure(frame_skip, args.steps)
        print(f"frame_skip {frame_skip:2d}: {rate:8.0f} env steps/s, {rate * frame_skip:8.0f} control periods/s")
