"""Sizing the energy tanks for a task (docs/controller.md, "Tank policies").

The paper's tanks hold a fixed amount of energy: a task that keeps drawing (friction, a steady push) empties
them and the controller decouples. Under ``TankPolicy.budgeted`` the tanks are topped up from a declared
budget, and the energy the controller can deliver is bounded by the initial tank energy, the budget spent and
what the robot returned. These helpers size that budget from a measured rate (``Telemetry.task_energy_rate``
over a trial run) and make the parameters::

    rate = ...  # W, e.g. the largest task_energy_rate seen over a representative trial
    p = seaic.tanks.budgeted(p, duration=600.0, rate=rate)
"""

from __future__ import annotations

import math

from ._core import ControllerParams, ControllerParamsSnapshot, TankPolicy

__all__ = ["budget_for", "refill_power_for", "budgeted", "TankPolicy"]


def _positive(value: float, name: str, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        raise ValueError(f"{name}: must be finite and {'>=' if allow_zero else '>'} 0 (got {value})")
    return v


def budget_for(duration: float, rate: float, margin: float = 0.25) -> float:
    """The energy budget, J, for a task that draws ``rate`` W from the tanks for ``duration`` s, with a
    relative ``margin`` (0.25: 25 % more): ``duration · rate · (1 + margin)``.

    The tanks' own initial energy is not counted in it: it stays the reserve the tanks start with.

    Raises:
        ValueError: a non-finite or negative value, or a duration of 0.
        TypeError: a value that is not a number.
    """
    d = _positive(duration, "duration")
    r = _positive(rate, "rate", allow_zero=True)
    m = _positive(margin, "margin", allow_zero=True)
    return d * r * (1.0 + m)


def refill_power_for(rate: float, P_max: float, headroom: float = 2.0) -> float:
    """A refill power, W, for a task drawing ``rate`` W: ``headroom · rate`` (so a tank drained by a burst
    recovers), at most ``P_max`` (the validated bound) and at least 1 % of it (a budget that can be drawn).

    Raises:
        ValueError: a rate above P_max (no refill within the power limit can keep up), or a bad value.
    """
    r = _positive(rate, "rate", allow_zero=True)
    p = _positive(P_max, "P_max")
    h = _positive(headroom, "headroom")
    if r > p:
        raise ValueError(f"rate: {r} W is above P_max {p} W: no refill within the power limit keeps up")
    return min(p, max(h * r, 0.01 * p))


def budgeted(
    params: ControllerParams | ControllerParamsSnapshot,
    duration: float,
    rate: float,
    margin: float = 0.25,
    headroom: float = 2.0,
) -> ControllerParams:
    """A copy of ``params`` under ``TankPolicy.budgeted`` with ``tank_budget = budget_for(duration, rate,
    margin)`` and ``tank_refill_power = refill_power_for(rate, params.P_max, headroom)``."""
    p = params.copy()
    p.tank_policy = TankPolicy.budgeted
    p.tank_budget = budget_for(duration, rate, margin)
    p.tank_refill_power = refill_power_for(rate, p.P_max, headroom)
    return p
