"""Fig. 7: the paper's co-manipulation task, three parts (limits off; on; on with a simulated hand pushing)."""

from __future__ import annotations

from typing import Callable, Optional

import numpy as np

from .. import robots
from ..harness import ExperimentResult
from ..sim import Hand
from .common import PAPER_FIG7, RunConfig, run_arm, run_config


def run_comanipulation(config: Optional[RunConfig] = None, **fields) -> ExperimentResult:
    """Fig. 7: three parts of duration/3 each (default 60 s): limits off; limits on; limits on with the hand
    pushing. ``fields`` override RunConfig's."""
    cfg = run_config(config, fields)
    cfg.duration = 60.0 if cfg.duration is None else cfg.duration
    duration = cfg.duration
    third = duration / 3.0
    parts = [("limits off", 0.0, third), ("limits on", third, 2 * third), ("limits on + hand", 2 * third, duration)]

    def schedule(t):
        part = 0 if t < third else (1 if t < 2 * third else 2)
        return {"part": part, "energy_limit": part > 0, "power_limit": part > 0, "hand": part == 2}

    def hand_factory(reference):
        return Hand(grasp=_pushing_hand(2 * third, reference), stiffness=300.0, damping=20.0, max_force=40.0)

    result = run_arm("comanipulation", cfg, schedule, parts, None, hand_factory=hand_factory)
    on_the_papers_arm = robots.get(cfg.robot).paper_arm if isinstance(cfg.robot, str) else cfg.robot.paper_arm
    for label, stats in result.summary["parts"].items():
        paper = PAPER_FIG7.get(label) if on_the_papers_arm else None
        if paper:
            stats["paper_position_error_mean_m"], stats["paper_position_error_sd_m"] = paper["position_error"]
            stats["paper_orientation_error_mean_rad"], stats["paper_orientation_error_sd_rad"] = paper[
                "orientation_error"
            ]
    result.summary["paper_note"] = "Fig. 7 ran on the real LWR 4+; the paper gives (mean, SD) of the errors per part."
    result.summary["hand"] = {
        "stiffness_N_per_m": 300.0,
        "damping_Ns_per_m": 20.0,
        "max_force_N": 40.0,
        "push_amplitude_m": PUSH_AMPLITUDE,
        "push_directions_base": [list(map(float, d)) for d in PUSH_DIRECTIONS],
        "push_interval_s": PUSH_INTERVAL,
    }
    return result


#: The simulated person of part 3: the grasp point follows the reference and is pushed, in turn, along
#: each of these base-frame directions for PUSH_INTERVAL seconds (smooth raised-cosine profiles).
PUSH_DIRECTIONS = np.array(
    [[1, 0, 0], [0, 0, -1], [0, 1, 0], [-1, 0, 0], [0, 0, 1], [0, -1, 0], [1, 0, 1], [-1, 1, 0]], dtype=float
)
PUSH_DIRECTIONS /= np.linalg.norm(PUSH_DIRECTIONS, axis=1, keepdims=True)
PUSH_AMPLITUDE = 0.10  # m
PUSH_INTERVAL = 2.0  # s


def _pushing_hand(t_grasp: float, reference: Callable[[float], np.ndarray]) -> Callable[[float], np.ndarray]:
    def grasp(t: float) -> np.ndarray:
        s = max(0.0, t - t_grasp)
        i = int(s // PUSH_INTERVAL)
        phase = (s % PUSH_INTERVAL) / PUSH_INTERVAL
        amplitude = PUSH_AMPLITUDE * 0.5 * (1 - np.cos(2 * np.pi * phase))  # 0 → A → 0 within each push
        return reference(t)[:3, 3] + amplitude * PUSH_DIRECTIONS[i % len(PUSH_DIRECTIONS)]

    return grasp
