"""Per-step invariants shared by the PyBullet suites (each check names what failed)."""
from __future__ import annotations

import numpy as np

TOL = 1e-9


class InvariantTracker:
    """Checks every step of one run and keeps the maxima for the report.

    At every step: λ ∈ [0, 1]; β ≥ 1 and finite; P_c ≤ P_max(1 + 1e-9) with the power limit on;
    E_tot ≤ E_max(1 + 1e-9) while T_k < E_max and there is no external force, with the energy limit on;
    no power injected (P_c ≤ 1e-9) while E_tot > E_max; tanks ≥ 0 and equal to their exact balance
    (H0 − Σ τ_o·Δq − discarded + deficit, with τ_o = τ − Ĝ the torque the tanks paid for); torques finite.
    """

    def __init__(self, ctrl, label: str):
        self.ctrl = ctrl
        self.label = label
        self.h0 = ctrl.tank_energy.copy()
        self.paid = np.zeros_like(self.h0)
        self.q_prev = None
        self.tau_o_prev = None
        self.energy_over = -np.inf
        self.power_over = -np.inf
        self.injected_above = -np.inf
        self.lowest_tank = np.inf
        self.balance_error = 0.0
        self.counts = {"energy": 0, "power": 0, "depleted": 0, "fault": 0}

    def check(self, step: int, q, tau, external_force_norm: float = 0.0, allow_fault: bool = False):
        t = self.ctrl.telemetry_dict()
        p = self.ctrl.params
        where = f"{self.label}, step {step}"
        assert np.all(np.isfinite(tau)), f"{where}: non-finite torque {tau}"
        if t["fault"]:
            assert allow_fault, f"{where}: unexpected fault {t['fault_code']}"
            self.counts["fault"] += 1
        else:
            assert 0.0 <= t["energy_scale"] <= 1.0, f"{where}: lambda = {t['energy_scale']}"
            assert t["damping_scale"] >= 1.0 and np.isfinite(t["damping_scale"]), f"{where}: beta = {t['damping_scale']}"
            if p.power_limit:
                assert t["controller_power"] <= p.P_max * (1 + TOL), f"{where}: P_c = {t['controller_power']} > P_max"
                self.power_over = max(self.power_over, (t["controller_power"] - p.P_max) / p.P_max)
            if p.energy_limit:
                if t["kinetic_energy"] < p.E_max and external_force_norm == 0.0:
                    assert t["total_energy"] <= p.E_max * (1 + TOL), f"{where}: E_tot = {t['total_energy']} > E_max"
                if t["kinetic_energy"] < p.E_max:
                    self.energy_over = max(self.energy_over, (t["total_energy"] - p.E_max) / p.E_max)
                if t["total_energy"] > p.E_max * (1 + TOL):
                    assert t["controller_power"] <= TOL, f"{where}: P_c = {t['controller_power']} while E_tot > E_max"
                    self.injected_above = max(self.injected_above, t["controller_power"])
        if self.q_prev is not None:
            self.paid += self.tau_o_prev * (q - self.q_prev)
        expected = self.h0 - self.paid - self.ctrl.tank_discarded + self.ctrl.tank_deficit
        err = float(np.max(np.abs(t["tank_energy"] - expected)))
        assert err < 1e-9, f"{where}: tank balance off by {err} J"
        assert np.min(t["tank_energy"]) >= 0.0, f"{where}: tank below zero"
        self.balance_error = max(self.balance_error, err)
        self.lowest_tank = min(self.lowest_tank, float(np.min(t["tank_energy"])))
        self.counts["energy"] += bool(t["energy_limit_active"])
        self.counts["power"] += bool(t["power_limit_active"])
        self.counts["depleted"] += bool(np.any(t["tank_depleted"]))
        self.tau_o_prev = tau - t["gravity_torque"]
        self.q_prev = np.array(q, dtype=float)
        return t

    def restart_balance(self):
        """After a reset the tanks start again from their initial energy."""
        self.h0 = self.ctrl.tank_energy.copy()
        self.paid[:] = 0.0
        self.q_prev = None
