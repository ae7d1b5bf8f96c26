"""seaic.invariants from Python: the same closed forms as the C++ unit's tests, and bad arrays refused by name."""

from __future__ import annotations

import math

import numpy as np
import pytest

import seaic
from seaic import invariants


def test_energy_regimes_and_power():
    below = invariants.check_energy(0.4, 0.2, 1.01, 50.0, 1.0)
    assert below.below_limit and not below.ok and below.energy_excess == pytest.approx(0.01)
    assert below.injected_power == -math.inf
    at = invariants.check_energy(0.8, 0.2, 5.0, -3.0, 1.0)
    assert not at.below_limit and at.ok and at.injected_power == -3.0
    assert not invariants.check_energy(0.8, 0.2, 1.0, 2e-9, 1.0).ok
    power = invariants.check_power(3.0, 2.0)
    assert power.power_excess == 0.5 and not power.ok
    assert invariants.check_power(2.0 * (1 + 0.5e-9), 2.0).ok
    assert invariants.exceeds(float("nan"), 1.0, 1e-9)
    assert invariants.TOLERANCE == 1e-9


def test_balance_and_ledger():
    assert invariants.tank_balance_error(9.5, 12.0, 3.0, 0.5, 0.25, 1.0) == 0.25
    tanks, ledger, refilled = np.array([5.0, 7.0]), np.array([4.5, 7.0]), np.array([0.5, 0.0])
    per_joint = invariants.tank_ledger_error(seaic.TankPolicy.per_joint, False, tanks, ledger, refilled, 0, 0, 0, 0)
    budgeted = invariants.tank_ledger_error(seaic.TankPolicy.budgeted, False, tanks, ledger, refilled, 0, 0, 0, 0)
    capped = invariants.tank_ledger_error(seaic.TankPolicy.budgeted, True, tanks, ledger, refilled, 12, 13, 2, 0.5)
    assert (per_joint, budgeted, capped) == (0.5, 0.0, 1.0)


def test_arrays_of_the_wrong_shape_are_refused_by_name():
    with pytest.raises(seaic.InvalidParameterError, match="ledger"):
        invariants.tank_ledger_error(seaic.TankPolicy.shared, False, np.ones(2), np.ones(3), np.zeros(2), 0, 0, 0, 0)
    with pytest.raises(seaic.InvalidParameterError, match="tank_energy"):
        invariants.tank_ledger_error(
            seaic.TankPolicy.shared, False, np.ones((2, 2)), np.ones(2), np.zeros(2), 0, 0, 0, 0
        )
