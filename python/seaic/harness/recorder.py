"""Recording a closed loop: preallocated columns, a progress bar, per-part statistics of the recorded series."""

from __future__ import annotations

import sys

import numpy as np


class Recorder:
    """Preallocated columns for a fixed number of steps: ``put(name, value)`` per column, ``next()`` per step;
    a column is made at its first ``put`` with that value's shape (bool stays bool, anything else is float)."""

    def __init__(self, steps: int):
        self.steps = steps
        self.k = 0
        self.data: dict[str, np.ndarray] = {}

    def put(self, name: str, value) -> None:
        arr = self.data.get(name)
        if arr is None:
            value = np.asarray(value)
            arr = np.zeros((self.steps,) + value.shape, dtype=value.dtype if value.dtype == bool else float)
            self.data[name] = arr
        arr[self.k] = value

    def next(self) -> None:
        self.k += 1

    def columns(self) -> dict[str, np.ndarray]:
        return {k: v[: self.k] for k, v in self.data.items()}


def progress_bar(label: str, steps: int, enabled: bool):
    """A tqdm progress bar on stderr, shown only when asked for and stderr is a terminal."""
    from tqdm import tqdm

    return tqdm(
        total=steps,
        desc=label,
        unit="step",
        unit_scale=True,
        leave=True,
        mininterval=0.5,
        disable=not enabled or not sys.stderr.isatty(),
    )


def part_stats(cols: dict[str, np.ndarray], parts, settle: float = 0.0) -> dict[str, dict]:
    """Per part: mean and SD of the errors (the arm's ‖e_t‖ and ‖e_o‖, or the 1-DOF |x_d − x|), the largest
    total energy and controller power, the lowest tank."""
    t = cols["time"]
    errors = [("position_error", "m"), ("orientation_error", "rad")]
    out = {}
    for label, start, end in parts:
        m = (t >= start + settle) & (t < end)
        if not np.any(m):
            continue
        stats: dict = {"start_s": start, "end_s": end}
        for name, unit in errors:
            if name in cols:
                stats[f"{name}_mean_{unit}"] = float(np.mean(cols[name][m]))
                stats[f"{name}_sd_{unit}"] = float(np.std(cols[name][m]))
        stats["max_total_energy_J"] = float(np.max(cols["total_energy"][m]))
        stats["max_controller_power_W"] = float(np.max(cols["controller_power"][m]))
        stats["min_tank_energy_J"] = float(np.min(cols["tank_energy"][m]))
        out[label] = stats
    return out
