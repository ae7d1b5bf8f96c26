"""Tanks that last: the paper's task with joint friction under each tank policy (the paper's future work).

The task is Fig. 8's (reference (30), limits on after a 5 s initialisation, no force pulse) with Coulomb
friction ``joint_friction`` in every simulated joint, so that every motion costs the tanks energy. First a
calibration run (``per_joint``, ``calibration`` s) measures the task's energy rate (the largest
``Telemetry.task_energy_rate`` once a whole window has passed, window ``2 · REFERENCE_PERIOD``); the budget is
``seaic.tanks.budget_for(duration, rate, margin)`` and the refill power ``seaic.tanks.refill_power_for(rate,
P_max, headroom)``. Then the three policies run for ``duration`` s each:

- ``per_joint``: the paper's tanks; the first tank to reach ε decouples its joint (law 28 fades its torque);
- ``shared``: one reservoir with the same total energy; the arm decouples when it reaches ε;
- ``budgeted``: per-joint tanks topped up from the budget.

Reported per policy: when a tank first reached ε, the tracking error before and after it, the energy the
controller delivered against the tanks' initial energy and the budget spent, the lowest stored energy, the
balance error of the tanks' ledger and the monitor's verdict.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Optional, Union

import numpy as np

from . import invariants, robots, tanks
from .experiments import REFERENCE_PERIOD, ExperimentResult, RunConfig, run_tanks

POLICIES = ("per_joint", "shared", "budgeted")


@dataclass
class AutonomyConfig:
    """The comparison's setup (SI units)."""

    duration: float = 600.0  #: s per policy
    joint_friction: float = 1.0  #: Coulomb friction in every simulated joint, N m
    calibration: float = 60.0  #: s of the per_joint calibration run that measures the task's energy rate
    margin: float = 0.25  #: budget_for's margin
    headroom: float = 2.0  #: refill_power_for's headroom
    robot: Union[str, robots.Robot] = "lwr4"
    backend: str = "pybullet"
    record_every: int = 10  #: record every k-th step (600 s at 1 kHz); the monitor sees every step
    progress: bool = False
    init_phase: float = 5.0  #: s with the limits off at the start, as in Fig. 8


def _run(cfg: AutonomyConfig, duration: float, **tank_fields) -> ExperimentResult:
    run = RunConfig(
        duration=duration,
        robot=cfg.robot,
        backend=cfg.backend,
        joint_friction=cfg.joint_friction,
        progress=cfg.progress,
        record_every=cfg.record_every,
        task_energy_window=2.0 * REFERENCE_PERIOD,
        **tank_fields,
    )
    return run_tanks(run, force_start=duration, init_phase=cfg.init_phase)


def measure_task_rate(cfg: AutonomyConfig) -> tuple[float, ExperimentResult]:
    """The task's energy rate, W: the largest task_energy_rate of a per_joint run once a whole window (after
    the initialisation) has passed."""
    result = _run(cfg, cfg.calibration, tank_policy="per_joint")
    c = result.columns
    settled = c["time"] >= cfg.init_phase + 2.0 * REFERENCE_PERIOD
    if not np.any(settled):
        raise ValueError(
            f"calibration: {cfg.calibration} s is too short to measure the rate (needs more than "
            f"{cfg.init_phase + 2.0 * REFERENCE_PERIOD} s)"
        )
    return float(np.max(c["task_energy_rate"][settled])), result


def run_autonomy(config: Optional[AutonomyConfig] = None, **fields) -> dict:
    """Calibrates the budget and runs the three policies. Returns ``{"rate_W", "budget_J", "refill_power_W",
    "calibration": ExperimentResult, "policies": {name: ExperimentResult}}``."""
    cfg = dataclasses.replace(config) if config is not None else AutonomyConfig()
    for key, value in fields.items():
        if not hasattr(cfg, key):
            raise TypeError(f"unexpected keyword argument '{key}'")
        setattr(cfg, key, value)
    rate, calibration = measure_task_rate(cfg)
    P_max = calibration.summary["gains"]["P_max_W"]
    budget = tanks.budget_for(cfg.duration, rate, cfg.margin)
    refill = tanks.refill_power_for(rate, P_max, cfg.headroom)
    runs = {
        "per_joint": _run(cfg, cfg.duration, tank_policy="per_joint"),
        "shared": _run(cfg, cfg.duration, tank_policy="shared"),
        "budgeted": _run(cfg, cfg.duration, tank_policy="budgeted", tank_budget=budget, tank_refill_power=refill),
    }
    for name, r in runs.items():
        r.name = f"autonomy_{name}"
        r.summary["autonomy"] = policy_summary(r, cfg)
    return {"rate_W": rate, "budget_J": budget, "refill_power_W": refill, "calibration": calibration, "policies": runs}


def policy_summary(result: ExperimentResult, cfg: AutonomyConfig) -> dict:
    """One policy's numbers: first decoupling, errors before/after it, energies, invariants."""
    c, s = result.columns, result.summary
    t = c["time"]
    on = t >= cfg.init_phase
    first = s["tanks"]["first_depletion_s"]
    before = on & (t < first) if first is not None else on
    after = on & (t >= first) if first is not None else np.zeros_like(on)
    H0 = np.broadcast_to(np.asarray(s["gains"]["tank_initial_energy_J"], float), c["q"].shape[1:])
    monitor = s["monitor"]
    return {
        "first_decoupling_s": first,
        "position_error_before_m": float(np.mean(c["position_error"][before])) if np.any(before) else None,
        "position_error_after_m": float(np.mean(c["position_error"][after])) if np.any(after) else None,
        "delivered_energy_J": s["delivered_energy_J"],
        "initial_tank_energy_J": float(np.sum(H0)),
        "budget_J": s["tanks"]["budget_J"],
        "budget_spent_J": s["tanks"]["budget_spent_J"],
        "min_total_tank_energy_J": s["tanks"]["min_total_tank_energy_J"],
        "tank_balance_error_J": s["tank_balance_error_J"],
        "max_total_energy_J": float(np.max(c["total_energy"][on])),
        "max_controller_power_W": float(np.max(c["controller_power"][on])),
        "monitor_violations": monitor["energy"]["count"] + monitor["power"]["count"] + monitor["tank"]["count"],
    }


def table(out: dict) -> str:
    """The comparison as a text table."""
    lines = [
        f"task energy rate {out['rate_W']:.4f} W (calibration), budget {out['budget_J']:.1f} J, "
        f"refill power <= {out['refill_power_W']:.3f} W",
        f"{'policy':<10} {'decoupled at':>12} {'|e_t| before':>12} {'|e_t| after':>11} {'delivered':>10} "
        f"{'initial':>8} {'spent':>7} {'min tanks':>9} {'balance':>8} {'E_tot max':>9} {'P_c max':>8}",
    ]

    def fmt(v, f):
        return "-" if v is None else f.format(v)

    for name, r in out["policies"].items():
        a = r.summary["autonomy"]
        first, before, after = a["first_decoupling_s"], a["position_error_before_m"], a["position_error_after_m"]
        lines.append(
            f"{name:<10} {fmt(first, '{:.1f} s'):>12} {fmt(before, '{:.4f}'):>12} {fmt(after, '{:.4f}'):>11} "
            f"{a['delivered_energy_J']:>8.1f} J {a['initial_tank_energy_J']:>6.1f} J {a['budget_spent_J']:>5.1f} J "
            f"{a['min_total_tank_energy_J']:>7.2f} J {a['tank_balance_error_J']:>8.1e} "
            f"{a['max_total_energy_J']:>7.3f} J {a['max_controller_power_W']:>6.3f} W"
        )
    return "\n".join(lines)


def verdict(out: dict) -> list[str]:
    """What broke, one line each: a monitor violation, a balance error above 1e-9 J, E_tot or P_c over a limit."""
    problems = []
    for name, r in out["policies"].items():
        a, g = r.summary["autonomy"], r.summary["gains"]
        if a["monitor_violations"]:
            problems.append(f"{name}: {a['monitor_violations']} monitor violations")
        if not a["tank_balance_error_J"] <= invariants.TOLERANCE:
            problems.append(f"{name}: tank balance error {a['tank_balance_error_J']:.3g} J > 1e-9 J")
        if a["max_total_energy_J"] > g["E_max_J"] * (1 + 1e-9):
            problems.append(f"{name}: E_tot {a['max_total_energy_J']} J > E_max")
        if a["max_controller_power_W"] > g["P_max_W"] * (1 + 1e-9):
            problems.append(f"{name}: P_c {a['max_controller_power_W']} W > P_max")
    return problems


def figure(out: dict, path: str) -> str:
    """Tank levels per policy (the shared reservoir as one line; the budget left on the budgeted panel) and
    the tracking error."""
    from .plots import figure_grid, save_figure

    plt, fig, ax = figure_grid(4)
    for i, name in enumerate(POLICIES):
        c = out["policies"][name].columns
        if name == "shared":
            ax[i].plot(c["time"], c["total_tank_energy"], lw=1.0, color="#0072b2", label="reservoir")
        else:
            for j in range(c["tank_energy"].shape[1]):
                ax[i].plot(c["time"], c["tank_energy"][:, j], lw=0.8, label=f"tank {j + 1}")
        first = out["policies"][name].summary["autonomy"]["first_decoupling_s"]
        if first is not None:
            ax[i].axvline(first, color="#c0392b", ls="--", lw=1, label=f"first at eps: {first:.0f} s")
        if name == "budgeted":
            ax[i].plot(c["time"], c["budget_remaining"] / 10.0, color="k", ls=":", lw=1, label="budget left / 10")
        ax[i].set_ylabel("J")
        ax[i].set_title(f"{name}", fontsize=9)
        ax[i].legend(fontsize=6, loc="upper right", ncol=3)
        ax[3].plot(c["time"], c["position_error"], lw=0.5, label=name)
    ax[3].set_ylabel("|e_t| (m)")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(fontsize=7, loc="upper right")
    fig.suptitle("tank autonomy with joint friction: per_joint, shared, budgeted", y=0.995)
    return save_figure(plt, fig, ax, path)


def summary(out: dict) -> dict:
    """summary.json's "autonomy" entry."""
    return {
        "rate_W": out["rate_W"],
        "budget_J": out["budget_J"],
        "refill_power_W": out["refill_power_W"],
        "policies": {name: r.summary["autonomy"] for name, r in out["policies"].items()},
    }


__all__ = ["AutonomyConfig", "POLICIES", "measure_task_rate", "run_autonomy", "policy_summary", "table", "figure"]
