// The per-step invariants of the suites, checked from the plant's state, not from the controller's numbers:
// the kinetic energy and the gravity torque come from the EnergyMonitor's own code path (KDL's solvers), the
// tank ledger from the torques actually sent times the plant's joint increments, and the tank deficit must be
// exactly zero. check() returns what broke ("" if nothing).
#pragma once

#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include "seaic/control/controller.hpp"
#include "seaic/control/monitor_config.hpp"
#include "seaic/safety/energy_monitor.hpp"
#include "seaic/safety/invariants.hpp"

namespace seaic_test {

struct InvariantChecker {
  static constexpr double tol = 1e-9;

  InvariantChecker(std::shared_ptr<const seaic::RobotModel> model, const seaic::ControllerParams& p,
                   const Eigen::VectorXd& q0)
      : monitor(model, seaic::monitor_config(p)) {
    monitor.reset(q0);
    Eigen::VectorXd H0(model->dof());
    p.initial_tank_energies(H0);
    initial_total = H0.sum();
  }

  /// One step: the plant's q, q̇ (what the controller was given), the torque sent, the telemetry, the controller.
  std::string check(const seaic::Controller& c, double time, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                    const Eigen::VectorXd& tau, const seaic::Telemetry& t) {
    const seaic::ControllerParams& p = c.params();
    monitor.arm(p.energy_limit, p.power_limit);
    monitor.update(time, q, qd, tau, t.potential_energy);
    std::ostringstream fail;
    if (!tau.allFinite()) fail << "non-finite torque; ";
    if (t.status.fault) fail << "fault " << seaic::to_string(t.status.fault_code) << "; ";
    if (!(t.energy_scale >= 0.0 && t.energy_scale <= 1.0)) fail << "lambda " << t.energy_scale << "; ";
    if (!(t.damping_scale >= 1.0 && std::isfinite(t.damping_scale))) fail << "beta " << t.damping_scale << "; ";
    // The controller's kinetic energy is the arm's (the monitor's own M(q)).
    const double T = monitor.kinetic_energy();
    if (!(std::abs(t.kinetic_energy - T) <= 1e-9 * std::max(1.0, T)))
      fail << "kinetic energy " << t.kinetic_energy << " J, the arm's " << T << " J; ";
    const double P = monitor.delivered_power();
    if (p.energy_limit) {
      const seaic::invariants::EnergyVerdict energy =
          seaic::invariants::check_energy(T, 0.0, monitor.total_energy(), P, p.E_max, tol);
      energy_over = std::max(energy_over, energy.energy_excess);
      injected_above = std::max(injected_above, energy.injected_power);
      if (!energy.ok && energy.below_limit) fail << "E_tot " << monitor.total_energy() << " J > E_max; ";
      if (!energy.ok && !energy.below_limit) fail << "power " << P << " W injected with T_k = " << T << " J >= E_max; ";
    }
    if (p.power_limit) {
      const seaic::invariants::PowerVerdict power = seaic::invariants::check_power(P, p.P_max, tol);
      power_over = std::max(power_over, power.power_excess);
      if (!power.ok) fail << "delivered power " << P << " W > P_max; ";
      if (!seaic::invariants::check_power(t.controller_power, p.P_max, tol).ok)
        fail << "P_c " << t.controller_power << " W > P_max; ";
    }
    // Tanks: the monitor's ledger (initial energy less Σ τ_o·Δq of what was sent, capped like a tank) is each
    // tank's energy; no tank below zero; no deficit at all.
    if (p.tanks) {
      const double err = tank_balance_error(c, t);
      balance_error = std::max(balance_error, err);
      if (!(err < tol)) fail << "tank balance off by " << err << " J; ";
      if (!(t.tank_energy.minCoeff() >= 0.0)) fail << "tank below zero; ";
      lowest_tank = std::min(lowest_tank, t.tank_energy.minCoeff());
    }
    if (budget_fail)
      fail << "budget: spent " << c.budget_spent() << " J of " << p.tank_budget << " J, refill power " << t.refill_power
           << " W (at most " << p.tank_refill_power << " W); ";
    if (t.total_tank_deficit != 0.0 || c.tanks().total_deficit() != 0.0)
      fail << "tank deficit " << t.total_tank_deficit << " J; ";
    // (The monitor's own energy count also sees energy that external forces put into the arm; the controller's
    // part is the two energy checks above.)
    if (monitor.report().power.count || monitor.report().tank.count)
      fail << "monitor: " << monitor.report().power.count << " power, " << monitor.report().tank.count
           << " tank violations; ";
    energy_active += t.status.energy_limit_active;
    power_active += t.status.power_limit_active;
    capped += t.status.damping_capped;
    depleted += t.status.tank_depleted.any();
    contacts += t.status.contact;
    return fail.str();
  }

  // The tanks against the monitor's ledger. per_joint and shared: entry by entry (under shared both show the
  // reservoir in every entry). budgeted: the ledger does not count the refills, the controller's record of them
  // does: entry by entry H_n = L_n + refilled_n while no tank is capped; with a cap, the totals
  // Σ H = Σ H(0) − Σ τ·Δq − discarded + refilled. Then the budget: spent ≤ tank_budget, refill ≤ its power.
  double tank_balance_error(const seaic::Controller& c, const seaic::Telemetry& t) {
    const seaic::ControllerParams& p = c.params();
    const double error = seaic::invariants::tank_ledger_error(
        p.tank_policy, p.tank_max_energy.has_value(), t.tank_energy, monitor.tank_ledger(), c.tanks().refilled(),
        t.total_tank_energy, initial_total, monitor.report().delivered_energy, c.tanks().discarded().sum());
    if (p.tank_policy != seaic::TankPolicy::budgeted) return error;
    refill_seen = std::max(refill_seen, c.tanks().refilled().sum());
    if (c.budget_spent() > p.tank_budget * (1 + 1e-12) + 1e-12) budget_fail = true;
    if (t.refill_power > p.tank_refill_power * (1 + 1e-12)) budget_fail = true;
    if (std::abs(c.budget_spent() - c.tanks().refilled().sum()) > tol) budget_fail = true;
    return error;
  }

  seaic::EnergyMonitor monitor;
  double initial_total = 0;  // Σ H_n(0) of the run, J (set by the episode)
  double refill_seen = 0;    // the most the budget has refilled in a run, J
  bool budget_fail = false;
  double energy_over = -INFINITY, power_over = -INFINITY, injected_above = -INFINITY;
  double lowest_tank = INFINITY, balance_error = 0;
  long energy_active = 0, power_active = 0, capped = 0, depleted = 0, contacts = 0;
};

}  // namespace seaic_test
