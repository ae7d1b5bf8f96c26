"""Fig. 8: the tanks through a 1 s force pulse at the tool tip, limits on."""

from __future__ import annotations

from typing import Optional

import numpy as np

from ..harness import ExperimentResult
from .common import RunConfig, run_arm, run_config


def run_tanks(
    config: Optional[RunConfig] = None,
    force_start: float = 15.0,
    force_length: float = 1.0,
    init_phase: float = 5.0,
    **fields,
) -> ExperimentResult:
    """Fig. 8 (default 30 s): limits on after an initialisation phase; F = −10 N along base y at the tip for 1 s
    from 15 s. ``fields`` override RunConfig's."""
    cfg = run_config(config, fields)
    cfg.duration = 30.0 if cfg.duration is None else cfg.duration
    duration = cfg.duration
    init_phase = min(init_phase, duration)
    force_start = min(force_start, duration)
    force_end = min(force_start + force_length, duration)
    parts = [
        ("initialisation (limits off)", 0.0, init_phase),
        ("limits on", init_phase, force_start),
        ("force pulse", force_start, force_end),
        ("after the pulse", force_end, duration),
    ]
    parts = [p for p in parts if p[2] > p[1]]

    def schedule(t):
        on = t >= init_phase
        pulse = force_start <= t < force_end
        part = 0 if not on else (2 if pulse else (1 if t < force_start else 3))
        return {
            "part": part,
            "energy_limit": on,
            "power_limit": on,
            "tip_force": np.array([0.0, -10.0, 0.0]) if pulse else np.zeros(3),
        }

    result = run_arm("tanks", cfg, schedule, parts, (force_start, force_end))
    cols = result.columns
    t = cols["time"]
    before = int(np.searchsorted(t, force_start)) - 1
    after = min(int(np.searchsorted(t, force_end)), len(t) - 1)
    if before >= 0 and after > before:
        result.summary["tank_change_during_pulse_J"] = (
            cols["tank_energy"][after] - cols["tank_energy"][before]
        ).tolist()
    result.summary["tank_used_J"] = (cols["tank_energy"][0] - cols["tank_energy"][-1]).tolist()
    result.summary["paper_note"] = (
        "Fig. 8 (simulated in the paper): tanks start at 12 J; joints 1 and 3 slowly use "
        "energy, joint 2 (near-zero velocity) does not; the tank levels rise with the force."
    )
    return result
