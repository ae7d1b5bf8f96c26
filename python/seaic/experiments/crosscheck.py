"""Fig. 7's parts and Fig. 8's pulse on both simulators, side by side."""

from __future__ import annotations

import numpy as np

from ..harness import ExperimentResult
from .comanipulation import run_comanipulation
from .common import RunConfig
from .tanks import run_tanks


def run_crosscheck(duration_scale: float = 1.0, progress: bool = False) -> dict:
    """Fig. 7's three parts and Fig. 8's pulse on both simulators (PyBullet: drives as link tensors; MuJoCo:
    drives as armature, exact), the arm's own kinetic energy (drives included) recorded.
    Returns ``{"comanipulation": {backend: result}, "tanks": {backend: result}}``."""
    out: dict[str, dict[str, ExperimentResult]] = {"comanipulation": {}, "tanks": {}}
    for backend in ("pybullet", "mujoco"):
        cfg = RunConfig(backend=backend, record_plant_energy=True, progress=progress)
        out["comanipulation"][backend] = run_comanipulation(cfg, duration=60.0 * duration_scale)
        out["tanks"][backend] = run_tanks(cfg, duration=30.0 * duration_scale, force_start=15.0 * duration_scale)
    return out


def crosscheck_table(results: dict) -> tuple[str, dict]:
    """The side-by-side table (text) and its numbers (for summary.json)."""
    rows: list[tuple[str, dict[str, dict[str, float]]]] = []
    for experiment, by_backend in results.items():
        for label in by_backend["pybullet"].summary["parts"]:
            values = {}
            for backend, r in by_backend.items():
                part = r.summary["parts"][label]
                mask = (r.columns["time"] >= part["start_s"]) & (r.columns["time"] < part["end_s"])
                values[backend] = {
                    "position_error_mean_m": part["position_error_mean_m"],
                    "max_controller_power_W": part["max_controller_power_W"],
                    "max_plant_kinetic_energy_J": float(np.max(r.columns["plant_kinetic_energy"][mask])),
                    "min_tank_energy_J": part["min_tank_energy_J"],
                }
            rows.append((f"{experiment} / {label}", values))
    keys = [
        ("position_error_mean_m", "|e_t| mean m", "{:.4f}"),
        ("max_controller_power_W", "max P_c W", "{:.2f}"),
        ("max_plant_kinetic_energy_J", "max arm T J", "{:.3f}"),
        ("min_tank_energy_J", "min tank J", "{:.3f}"),
    ]
    head = f"{'experiment / part':<42}" + "".join(f" {title + ' PB / MJ':>26}" for _, title, _ in keys)
    lines = [head, "-" * len(head)]
    for label, values in rows:
        cells = "".join(
            f" {fmt.format(values['pybullet'][k]) + ' / ' + fmt.format(values['mujoco'][k]):>26}" for k, _, fmt in keys
        )
        lines.append(f"{label:<42}{cells}")
    return "\n".join(lines), {label: values for label, values in rows}
