#include "seaic/control/one_dof_controller.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "seaic/checks.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/errors.hpp"

namespace seaic {
void OneDofParams::validate() const {
  checks::positive(mass, "mass");
  checks::positive(stiffness, "stiffness");
  checks::positive(damping, "damping");
  checks::positive(E_max, "E_max");
  checks::positive(P_max, "P_max");
  checks::positive(period, "period");
  checks::positive(tank_initial_energy, "tank_initial_energy");
  checks::positive(tank_epsilon, "tank_epsilon");
  if (!(tank_epsilon < tank_initial_energy))
    throw InvalidParameter("tank_epsilon", "must be below tank_initial_energy");
  if (tank_max_energy && !(std::isfinite(*tank_max_energy) && *tank_max_energy >= tank_initial_energy))
    throw InvalidParameter("tank_max_energy", "must be finite and >= tank_initial_energy (or None)");
  if (!(damping_bound > 0.0 && damping_bound <= 2.0)) throw InvalidParameter("damping_bound", "must be in (0, 2]");
  checks::non_negative(overdraft_tolerance, "overdraft_tolerance", "J");
}

OneDofController::OneDofController(const OneDofParams& params)
    : params_(params),
      damping_(1),
      mass_(Eigen::MatrixXd::Zero(1, 1)),
      damping_gain_(Eigen::MatrixXd::Zero(1, 1)),
      velocity_(Eigen::VectorXd::Zero(1)),
      force_(Eigen::VectorXd::Zero(1)),
      tank_(1),
      held_force_(Eigen::VectorXd::Zero(1)),
      dx_(Eigen::VectorXd::Zero(1)),
      port_energy_(Eigen::VectorXd::Zero(1)) {
  params_.validate();
  reset(0.0);
  has_previous_ = false;
}

double OneDofController::max_energy() const noexcept {
  return params_.tank_max_energy ? *params_.tank_max_energy : std::numeric_limits<double>::infinity();
}

void OneDofController::set_params(const OneDofParams& params) {
  params.validate();
  params_ = params;
  tank_.cap(max_energy());  // a lowered bound applies at once
}

void OneDofController::reset(double x) noexcept {
  tank_.reset(Eigen::Matrix<double, 1, 1>::Constant(params_.tank_initial_energy));
  delivered_ = 0.0;
  latched_ = !std::isfinite(x);
  telemetry_.fault = latched_;
  telemetry_.fault_code = latched_ ? Fault::nonfinite_state : Fault::none;
  x_previous_ = x;
  has_previous_ = !latched_;
  bill_previous_ = false;
  telemetry_.tank_energy = tank_.total_energy();
}

double OneDofController::fault_step(Fault why) noexcept {
  latched_ = why != Fault::no_reference;
  OneDofTelemetry& t = telemetry_;
  t = OneDofTelemetry{};
  t.fault = true;
  t.fault_code = why;
  t.tank_energy = tank_.total_energy();
  t.tank_deficit = tank_.total_deficit();
  t.delivered_energy = delivered_;
  t.tank_depleted = !(tank_.total_energy() > params_.tank_epsilon);
  force_previous_ = 0.0;
  has_previous_ = bill_previous_ = false;
  return 0.0;
}

void OneDofController::record(double T_k, double V_i, double x_e, double xd, double k, double b, double beta,
                              double F_c, double F, const TankGate& gate) noexcept {
  OneDofTelemetry& t = telemetry_;
  const double k0 = params_.stiffness;
  t.kinetic_energy = T_k;
  t.initial_potential_energy = V_i;
  t.potential_energy = 0.5 * k * x_e * x_e;
  t.total_energy = T_k + t.potential_energy;
  t.stiffness = k;
  t.energy_scale = k / k0;
  t.damping = b;
  t.damping_scale = beta;
  t.controller_power = F_c * xd;
  t.tank_energy = tank_.total_energy();
  t.tank_deficit = tank_.total_deficit();
  t.delivered_energy = delivered_;
  t.force_before_tank = F_c;
  t.force = F;
  t.energy_limit_active = k < k0;
  t.power_limit_active = beta > 1.0;
  t.damping_capped = damping_.capped(beta);
  t.tank_depleted = gate.depleted;
  t.tank_guard_active = gate.guarded;
  t.fault = false;
  t.fault_code = Fault::none;
}

double OneDofController::step(double x, double xd) noexcept {
  const OneDofParams& p = params_;
  if (latched_) return fault_step(telemetry_.fault_code);
  if (!has_reference_) return fault_step(Fault::no_reference);
  if (!std::isfinite(x) || !std::isfinite(xd)) return fault_step(Fault::nonfinite_state);
  if (!std::isfinite(reference_)) return fault_step(Fault::nonfinite_reference);
  if (!(std::abs(reference_) <= Controller::max_reference_distance)) return fault_step(Fault::invalid_reference);

  // 1. tank: the exact port energy of the last period
  if (has_previous_) {
    held_force_(0) = force_previous_;
    dx_(0) = x - x_previous_;
    delivered_ += tank_.bill(held_force_, dx_, bill_previous_, max_energy(), port_energy_);
    if (bill_previous_ && tank_.total_deficit() > p.overdraft_tolerance) return fault_step(Fault::energy_overdraft);
  }

  // 2-3. energies and the energy limit (2)
  const double m = p.mass, k0 = p.stiffness;
  const double x_e = reference_ - x;
  const double T_k = 0.5 * m * xd * xd;
  const double V_i = 0.5 * k0 * x_e * x_e;
  const double lambda = energy_scale(T_k, V_i, p.E_max, p.energy_limit);

  // 4. damping the sampled loop can absorb, scaled for the power limit (4)
  mass_(0, 0) = m;
  damping_gain_(0, 0) = p.damping;
  velocity_(0) = xd;
  damping_.prepare(mass_, damping_gain_, velocity_, p.period, p.damping_bound);  // m > 0: cannot fail
  const double spring_power = lambda * k0 * x_e * xd;
  const PowerScaling scaling = limit_power(spring_power, damping_, p.P_max, p.power_limit);
  damping_.torque(scaling.damping_scale, force_);
  const double k = lambda * scaling.spring_scale * k0;
  const double b =
      xd != 0.0 ? force_(0) / xd : std::min(scaling.damping_scale * p.damping, p.damping_bound * m / p.period);

  // 5. F_c and the tank (26)
  const double F_c = k * x_e - force_(0);
  double F = F_c;
  TankGate gate;
  if (p.tank) {
    gate = gate_tank(tank_.total_energy(), F_c, xd, m, p.tank_epsilon, p.period, DepletedLaw::decouple);
    F = gate.torque;
  } else {
    gate.depleted = !(tank_.total_energy() > p.tank_epsilon);
  }

  // A state so large that an energy or the force overflowed (ẋ = 1e200: T_k = inf) has no safe force.
  if (!std::isfinite(T_k) || !std::isfinite(V_i) || !std::isfinite(F_c) || !std::isfinite(F))
    return fault_step(Fault::nonfinite_output);
  record(T_k, V_i, x_e, xd, k, b, scaling.damping_scale, F_c, F, gate);
  x_previous_ = x;
  force_previous_ = F;
  has_previous_ = true;
  bill_previous_ = p.tank;
  return F;
}

}  // namespace seaic
