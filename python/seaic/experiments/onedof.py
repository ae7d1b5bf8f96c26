"""The 1-DOF controller (eqs. 1-5, 24-26) on a mass with viscous friction: reference steps and a push."""

from __future__ import annotations

import time

import numpy as np

import seaic

from .. import invariants
from ..harness import ExperimentResult, Recorder, part_stats, progress_bar

ONEDOF = {
    "mass": 2.0,
    "stiffness": 200.0,
    "damping": 10.0,
    "E_max": 1.0,
    "P_max": 2.0,
    "tank_initial_energy": 1.5,
    "tank_epsilon": 0.3,
    "step": 0.2,
    "step_period": 4.0,
    "plant_friction": 4.0,
    "push_force": 15.0,
    "push_start": 12.0,
    "push_length": 1.0,
}


#: The 1-DOF telemetry recorded per step (OneDofTelemetry's fields).
_ONEDOF_COLUMNS = (
    "kinetic_energy",
    "initial_potential_energy",
    "potential_energy",
    "total_energy",
    "stiffness",
    "energy_scale",
    "damping",
    "damping_scale",
    "controller_power",
    "tank_energy",
    "force_before_tank",
    "force",
    "energy_limit_active",
    "power_limit_active",
    "tank_depleted",
    "fault",
)


def run_onedof(duration: float = 20.0, progress: bool = False, **overrides) -> ExperimentResult:
    """A mass on a line (exact zero-order-hold integration) driven by OneDofController.

    The reference steps between 0 and ``step`` every ``step_period/2`` (a step of 0.2 m at 200 N/m is 4 J in
    the spring: the energy limit acts); moving towards it the power limit acts. The plant has viscous
    friction (``plant_friction``, N s/m), so every move costs the tank energy (without it the tank would
    only exchange the mass's kinetic energy): its small initial energy runs out, the controller is
    decoupled (law 26), and a push of ``push_force`` away from the reference for ``push_length`` s puts
    energy back into the tank. The period is the params' (1 ms).
    """
    cfg = dict(ONEDOF, **overrides)
    params = _onedof_params(cfg)
    ctrl = seaic.OneDofController(params)
    dt = params.period
    steps = int(round(duration / dt))
    rec = Recorder(steps)
    x, v, paid = 0.0, 0.0, 0.0
    ctrl.reset(x)
    push_end = cfg["push_start"] + cfg["push_length"]
    wall0 = time.perf_counter()
    with progress_bar("onedof", steps, progress) as bar:
        for k in range(steps):
            t = k * dt
            x_d = cfg["step"] if (t % cfg["step_period"]) < cfg["step_period"] / 2 else 0.0
            ctrl.set_reference(x_d)
            F = ctrl.step(x, v)
            pushing = cfg["push_start"] <= t < push_end
            f_ext = -cfg["push_force"] * np.sign(x_d - x if x_d != x else 1.0) if pushing else 0.0
            _record_onedof(rec, t, x, v, x_d, ctrl.telemetry, paid, f_ext)
            x_new, v_new = _mass_with_friction(x, v, F + f_ext, cfg["mass"], cfg["plant_friction"], dt)
            paid += F * (x_new - x)
            x, v = x_new, v_new
            bar.update(1)
    wall = time.perf_counter() - wall0
    cols = rec.columns()
    cols["position_error"] = np.abs(cols["reference"] - cols["x"])
    parts = [
        ("reference steps", 0.0, cfg["push_start"]),
        ("push", cfg["push_start"], min(push_end, duration)),
        ("after the push", min(push_end, duration), duration),
    ]
    parts = [p for p in parts if p[2] > p[1]]
    result = ExperimentResult("onedof", cols, parts, (cfg["push_start"], min(push_end, duration)))
    result.summary = _onedof_summary(cfg, cols, parts, duration, wall, dt)
    return result


def _onedof_params(cfg: dict) -> seaic.OneDofParams:
    return seaic.OneDofParams(
        mass=cfg["mass"],
        stiffness=cfg["stiffness"],
        damping=cfg["damping"],
        E_max=cfg["E_max"],
        P_max=cfg["P_max"],
        tank_initial_energy=cfg["tank_initial_energy"],
        tank_epsilon=cfg["tank_epsilon"],
    )


def _mass_with_friction(x: float, v: float, u: float, m: float, c: float, dt: float) -> tuple[float, float]:
    """Exact integration of m ẍ = u − c ẋ over dt with u held (zero-order hold): (x, ẋ) at the end."""
    if c > 0:
        decay = np.exp(-c / m * dt)
        v_new = v * decay + u / c * (1 - decay)
        return x + (m / c) * (v - u / c) * (1 - decay) + u / c * dt, v_new
    return x + v * dt + 0.5 * u / m * dt * dt, v + u / m * dt


def _record_onedof(rec: Recorder, t, x, v, x_d, tel, paid, f_ext) -> None:
    rec.put("time", t)
    rec.put("x", x)
    rec.put("xd", v)
    rec.put("reference", x_d)
    for key in _ONEDOF_COLUMNS:
        rec.put(key, getattr(tel, key))
    rec.put("tank_paid", paid)
    rec.put("external_force", f_ext)
    rec.next()


def _onedof_summary(cfg: dict, cols, parts, duration: float, wall: float, dt: float) -> dict:
    return {
        "experiment": "onedof",
        "duration_s": duration,
        "wall_time_s": wall,
        "real_time_factor": duration / wall if wall > 0 else float("inf"),
        "time_step_s": dt,
        "setup": cfg,
        "parts": part_stats(cols, parts),
        "energy_limit_steps": int(np.sum(cols["energy_limit_active"])),
        "power_limit_steps": int(np.sum(cols["power_limit_active"])),
        "tank_depleted_steps": int(np.sum(cols["tank_depleted"])),
        # H = H(0) − Σ F·Δx: the work the force sent did on the mass, nothing discarded, refilled or owed
        "tank_balance_error_J": max(
            invariants.tank_balance_error(float(h), cfg["tank_initial_energy"], float(paid), 0.0, 0.0, 0.0)
            for h, paid in zip(cols["tank_energy"], cols["tank_paid"])
        ),
        "faults": int(np.sum(cols["fault"])),
    }
