"""The safety invariants, one definition (C++: ``seaic/safety/invariants.hpp``) used by the independent monitor,
the C++ episode runner, both test suites and the experiments' summaries.

- ``check_energy(T, V_b, E_tot, P, E_max)``: while T + V_b < E_max, E_tot ≤ E_max (1 + tol); from T + V_b ≥ E_max
  on, no power delivered (τ_oᵀq̇ ≤ tol W).
- ``check_power(P, P_max)``: τ_oᵀq̇ ≤ P_max (1 + tol).
- ``tank_balance_error(stored, initial, delivered, discarded, deficit, refilled)``:
  ``|Σ H − (Σ H(0) − Σ τ_o·Δq − discarded + deficit + refilled)|``, J.
- ``tank_ledger_error(policy, capped, tanks, ledger, refilled, stored_total, initial_total, delivered,
  discarded_total)``: the tanks against ``EnergyMonitor.tank_ledger``, as the policy defines it.

- ``rate_limit_had_priority(params, status)``: the step's output was bounded by the torque-rate limit, which has
  priority over the power limits (docs/controller.md, step 8): the steps a power check does not hold to P_max.

``TOLERANCE`` (1e-9) is the suites', the runner's and the experiments' tolerance.
"""

from __future__ import annotations

from ._core import EnergyVerdict, PowerVerdict
from ._core import invariants_check_energy as check_energy
from ._core import invariants_check_power as check_power
from ._core import invariants_exceeds as exceeds
from ._core import invariants_tank_balance_error as tank_balance_error
from ._core import invariants_tank_ledger_error as tank_ledger_error
from ._core import invariants_tolerance as _tolerance

#: The tolerance of the suites, the runner and the experiments: relative for energy and power, J for the tanks.
TOLERANCE: float = float(_tolerance)


def rate_limit_had_priority(params, status) -> bool:
    """True if the torque-rate limit bounded this step's output: it clipped a joint (``torque_rate_limit_active``),
    or it bounded the box in which the delivered-power guard lowered the joints (``delivered_power_limited``), with
    ``params.torque_rate_limit`` set. The power limits do not hold on such a step, by design; the C++ episode runner
    disarms its monitor there by the same rule (cpp/src/sim/campaign.cpp, ``Episode::rate_held``)."""
    return params.torque_rate_limit is not None and bool(
        status.torque_rate_limit_active or status.delivered_power_limited
    )


__all__ = [
    "TOLERANCE",
    "rate_limit_had_priority",
    "EnergyVerdict",
    "PowerVerdict",
    "check_energy",
    "check_power",
    "exceeds",
    "tank_balance_error",
    "tank_ledger_error",
]
