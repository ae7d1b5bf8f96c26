"""Per-step invariants shared by the PyBullet suites, checked from the plant's state (each check names what
failed).

Independent of the controller's own numbers: the arm's kinetic energy and the gravity torque come from
seaic.EnergyMonitor's own code path (KDL's solvers), and, where the simulated plant is the controller's model
(no drive rotors attached), from PyBullet's mass matrix too; the tank ledger is the initial energy less the
work of the torques actually sent (less the monitor's gravity compensation) over the measured joint increments;
the tank deficit must be exactly zero.
"""

from __future__ import annotations

import numpy as np

import seaic
from seaic import invariants

TOL = invariants.TOLERANCE


class InvariantTracker:
    """Checks every step of one run and keeps the maxima for the report.

    At every step: λ ∈ [0, 1]; β ≥ 1 and finite; the controller's kinetic energy equals the arm's (monitor, and
    the plant's own when ``plant_mass_matrix`` is given); with the energy limit on, E_tot ≤ E_max(1 + 1e-9)
    while the arm's T < E_max, and no power delivered while T ≥ E_max; with the power limit on, the power of
    what was sent (less gravity compensation) ≤ P_max(1 + 1e-9); tanks ≥ 0, equal to the monitor's ledger, and
    no deficit at all; torques finite.
    """

    def __init__(self, ctrl, model, label: str, plant_mass_matrix=None):
        self.ctrl = ctrl
        self.label = label
        self.monitor = seaic.EnergyMonitor(model, seaic.MonitorConfig.from_params(ctrl.params))
        self.plant_mass_matrix = plant_mass_matrix
        self.started = False
        self.time = 0.0
        self.energy_over = -np.inf
        self.power_over = -np.inf
        self.injected_above = -np.inf
        self.lowest_tank = np.inf
        self.refill_seen = 0.0
        H0 = np.broadcast_to(np.asarray(ctrl.params.tank_initial_energy, dtype=float), (ctrl.dof,))
        self.initial_total = float(np.sum(H0))
        self.balance_error = 0.0
        self.plant_energy_error = 0.0
        self.max_plant_kinetic_energy = 0.0
        self.counts = {"energy": 0, "power": 0, "depleted": 0, "fault": 0, "capped": 0, "contact": 0}

    def check(self, step: int, q, qd, tau, allow_fault: bool = False, dt: float = 1e-3):
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        if not self.started:
            self.monitor.reset(q)
            self.started = True
        t = self.ctrl.telemetry_dict()
        p = self.ctrl.params
        where = f"{self.label}, step {step}"
        self.monitor.arm(p.energy_limit, p.power_limit)
        self.monitor.update(self.time, q, qd, tau, t["potential_energy"])
        self.time += dt
        assert np.all(np.isfinite(tau)), f"{where}: non-finite torque {tau}"
        if t["fault"]:
            assert allow_fault, f"{where}: unexpected fault {t['fault_code']}"
            self.counts["fault"] += 1
        else:
            self._check_step(where, p, t, q, qd)
        self._check_tanks(where, p, t)
        self.counts["energy"] += bool(t["energy_limit_active"])
        self.counts["power"] += bool(t["power_limit_active"])
        self.counts["capped"] += bool(t["damping_capped"])
        self.counts["depleted"] += bool(np.any(t["tank_depleted"]))
        self.counts["contact"] += bool(t["contact"])
        return t

    def _check_step(self, where, p, t, q, qd):
        assert 0.0 <= t["energy_scale"] <= 1.0, f"{where}: lambda = {t['energy_scale']}"
        assert t["damping_scale"] >= 1.0 and np.isfinite(t["damping_scale"]), f"{where}: beta = {t['damping_scale']}"
        T = self.monitor.kinetic_energy
        assert abs(t["kinetic_energy"] - T) <= 1e-9 * max(1.0, T), f"{where}: T_k {t['kinetic_energy']} J, arm {T} J"
        if self.plant_mass_matrix is not None:  # the simulated arm is the controller's model: its own energy
            T_plant = self.plant_kinetic_energy(q, qd)
            self.max_plant_kinetic_energy = max(self.max_plant_kinetic_energy, T_plant)
            self.plant_energy_error = max(self.plant_energy_error, abs(T_plant - T))
            assert abs(T_plant - T) <= 1e-9 * max(1.0, T), f"{where}: plant kinetic energy {T_plant} J, monitor {T} J"
        P = self.monitor.delivered_power
        if p.energy_limit:
            E = self.monitor.total_energy
            energy = invariants.check_energy(T, 0.0, E, P, p.E_max, TOL)
            if energy.below_limit:
                assert energy.ok, f"{where}: E_tot = {E} J > E_max"
            else:
                assert energy.ok, f"{where}: {P} W delivered while T = {T} J >= E_max"
            self.energy_over = max(self.energy_over, energy.energy_excess)
            self.injected_above = max(self.injected_above, energy.injected_power)
        if p.power_limit:
            power = invariants.check_power(P, p.P_max, TOL)
            assert power.ok, f"{where}: delivered power {P} W > P_max"
            assert invariants.check_power(t["controller_power"], p.P_max, TOL).ok, (
                f"{where}: P_c = {t['controller_power']} W > P_max"
            )
            self.power_over = max(self.power_over, power.power_excess)

    def tank_balance_error(self, p, t) -> float:
        """The tanks against the monitor's ledger: entry by entry (under a shared reservoir both show it in
        every entry); budgeted, the ledger plus the controller's record of the refills (H_n = L_n + refilled_n
        while no tank is capped; with a cap, the totals Σ H = Σ H(0) − Σ τ·Δq − discarded + refilled), with
        the budget spent ≤ tank_budget and the refill power ≤ tank_refill_power."""
        refilled = np.asarray(self.ctrl.tank_refilled)
        error = invariants.tank_ledger_error(
            p.tank_policy,
            p.tank_max_energy is not None,
            t["tank_energy"],
            self.monitor.tank_ledger,
            refilled,
            t["total_tank_energy"],
            self.initial_total,
            self.monitor.report.delivered_energy,
            float(np.sum(self.ctrl.tank_discarded)),
        )
        if p.tank_policy != seaic.TankPolicy.budgeted:
            return error
        self.refill_seen = max(self.refill_seen, float(refilled.sum()))
        spent = self.ctrl.budget_spent
        assert spent <= p.tank_budget * (1 + 1e-12) + 1e-12, f"budget: spent {spent} J of {p.tank_budget} J"
        assert abs(spent - refilled.sum()) <= TOL, f"budget: spent {spent} J, refilled {refilled.sum()} J"
        assert t["refill_power"] <= p.tank_refill_power * (1 + 1e-12), f"refill power {t['refill_power']} W"
        return error

    def _check_tanks(self, where, p, t):
        if p.tanks:
            err = self.tank_balance_error(p, t)
            assert err < TOL, f"{where}: tank balance off by {err} J"
            assert np.min(t["tank_energy"]) >= 0.0, f"{where}: tank below zero"
            self.balance_error = max(self.balance_error, err)
            self.lowest_tank = min(self.lowest_tank, float(np.min(t["tank_energy"])))
        assert t["total_tank_deficit"] == 0.0 and np.all(self.ctrl.tank_deficit == 0.0), (
            f"{where}: tank deficit {t['total_tank_deficit']} J"
        )
        report = self.monitor.report
        assert report.power.count == 0 and report.tank.count == 0, (
            f"{where}: the monitor saw {report.power.count} power and {report.tank.count} tank violations"
        )

    def plant_kinetic_energy(self, q, qd) -> float:
        """The plant's own kinetic energy (its mass matrix, e.g. PyBullet's), J."""
        return float(0.5 * qd @ self.plant_mass_matrix(q) @ qd)

    def restart_balance(self, q):
        """After a controller reset the tanks start again from their initial energy: so does the ledger."""
        self.monitor.reset(np.asarray(q, dtype=float))
