#include "seaic/safety/energy_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "seaic/checks.hpp"
#include "seaic/errors.hpp"
#include "seaic/safety/invariants.hpp"

namespace seaic {
namespace {
std::shared_ptr<const RobotModel> checked(std::shared_ptr<const RobotModel> model) {
  if (!model) throw InvalidParameter("model", "is null");
  return model;
}
const MonitorConfig& validated(const MonitorConfig& c, int dof) {
  c.validate(dof);
  return c;
}
}  // namespace

void MonitorConfig::validate(int dof) const {
  checks::positive(E_max, "E_max");
  checks::positive(P_max, "P_max");
  checks::non_negative(energy_tolerance, "energy_tolerance");
  checks::non_negative(power_tolerance, "power_tolerance");
  checks::non_negative(tank_tolerance, "tank_tolerance");
  if (tank_initial_energy.size() != 1 && tank_initial_energy.size() != dof)
    throw InvalidParameter("tank_initial_energy", "expected 1 or " + std::to_string(dof) + " values");
  if (!tank_initial_energy.allFinite() || (tank_initial_energy.array() < 0.0).any())
    throw InvalidParameter("tank_initial_energy", "every value must be finite and >= 0 J");
  if (tank_max_energy) checks::non_negative(*tank_max_energy, "tank_max_energy");
  checks::non_negative(tank_budget, "tank_budget", "J");
  if (torque_limit.size() != 0 && torque_limit.size() != dof)
    throw InvalidParameter("torque_limit", "expected none or " + std::to_string(dof) + " values");
  if (!torque_limit.allFinite() || (torque_limit.array() <= 0.0).any())
    throw InvalidParameter("torque_limit", "every value must be finite and > 0 N m");
  payload.validate();
}

EnergyMonitor::EnergyMonitor(const RobotModel& model, const MonitorConfig& config)
    : EnergyMonitor(std::make_shared<const RobotModel>(model), config) {}

EnergyMonitor::EnergyMonitor(std::shared_ptr<const RobotModel> model, const MonitorConfig& config)
    : model_(checked(std::move(model))),
      config_(validated(config, model_->dof())),
      kdl_(*model_),
      ledger_(Eigen::VectorXd::Zero(model_->dof())),
      q_previous_(Eigen::VectorXd::Zero(model_->dof())),
      output_previous_(Eigen::VectorXd::Zero(model_->dof())),
      output_(Eigen::VectorXd::Zero(model_->dof())),
      initial_(Eigen::VectorXd::Zero(model_->dof())) {
  if (config_.tank_initial_energy.size() == 1)
    initial_.setConstant(config_.tank_initial_energy(0));
  else
    initial_ = config_.tank_initial_energy;
  reset_ledger();
  kdl_.set_payload(config_.payload);
}

void EnergyMonitor::set_payload(const Payload& payload) {
  payload.validate();
  config_.payload = payload;
  kdl_.set_payload(payload);
}

void EnergyMonitor::reset_ledger() noexcept {
  if (config_.tank_policy == TankPolicy::shared)
    ledger_.setConstant(initial_.sum());
  else
    ledger_ = initial_;
}

void EnergyMonitor::reset(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  report_ = MonitorReport{};
  reset_ledger();
  report_.min_tank_ledger = ledger_.minCoeff();
  output_previous_.setZero();
  held_ = false;
  has_previous_ = q.size() == ledger_.size() && q.allFinite();
  if (has_previous_) q_previous_ = q;
}

void EnergyMonitor::arm(bool energy_limit, bool power_limit) noexcept {
  config_.energy_limit = energy_limit;
  config_.power_limit = power_limit;
}

void EnergyMonitor::count(ViolationRecord& r, double t, double excess) noexcept {
  if (r.count == 0) {
    r.first_step = report_.steps;
    r.first_time = t;
  }
  ++r.count;
  if (!(excess <= r.worst_excess)) {  // NaN counts as worst
    r.worst_excess = excess;
    r.worst_time = t;
  }
}

bool EnergyMonitor::update(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& torque,
                           double spring_energy) noexcept {
  const std::int64_t before = report_.energy.count + report_.power.count + report_.tank.count;
  if (!accept(t, q, qd, torque, spring_energy)) return false;
  if (has_previous_) bill_ledger(t, q);  // 1. the tank ledger: the period just ended
  check_energy(t, qd, spring_energy);    // 2. the arm's energy
  check_power(t, qd, torque);            // 3. the power delivered
  q_previous_ = q;
  has_previous_ = true;
  ++report_.steps;
  return report_.energy.count + report_.power.count + report_.tank.count == before;
}

bool EnergyMonitor::accept(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& torque,
                           double spring_energy) noexcept {
  const int n = model_->dof();
  const bool sizes = q.size() == n && qd.size() == n && torque.size() == n;
  if (sizes && q.allFinite() && qd.allFinite() && torque.allFinite() && std::isfinite(spring_energy) &&
      kdl_.compute_energy_terms(q, qd))
    return true;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  if (config_.energy_limit) count(report_.energy, t, nan);
  if (config_.power_limit) count(report_.power, t, nan);
  if (config_.tanks) count(report_.tank, t, nan);
  has_previous_ = false;
  held_ = false;
  ++report_.steps;
  return false;
}

void EnergyMonitor::bill_ledger(double t, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  // The port energy of the period just ended, with the torque held over it.
  const MonitorConfig& c = config_;
  const int n = model_->dof();
  const double max_energy = c.tank_max_energy ? *c.tank_max_energy : std::numeric_limits<double>::infinity();
  if (c.tank_policy == TankPolicy::shared) {  // one reservoir: the arm's work against the sum
    double work = 0.0;
    for (int i = 0; i < n; ++i) work += output_previous_(i) * (q(i) - q_previous_(i));
    report_.delivered_energy += work;
    ledger_.setConstant(std::min(ledger_(0) - work, max_energy * n));
  } else {
    for (int i = 0; i < n; ++i) {
      const double work = output_previous_(i) * (q(i) - q_previous_(i));
      report_.delivered_energy += work;
      ledger_(i) = std::min(ledger_(i) - work, max_energy);
    }
  }
  const double lowest = ledger_.minCoeff();
  report_.min_tank_ledger = std::min(report_.min_tank_ledger, lowest);
  // Budgeted: no tank's ledger counts the refills, which the monitor does not see; what the controller
  // delivered beyond the initial energies and what was returned must fit in the whole budget.
  const double shortfall = c.tank_policy == TankPolicy::budgeted ? -(ledger_.sum() + c.tank_budget) : -lowest;
  if (c.tanks && shortfall > c.tank_tolerance) count(report_.tank, t, shortfall);
}

void EnergyMonitor::check_energy(double t, const Eigen::Ref<const Eigen::VectorXd>& qd, double spring_energy) noexcept {
  // The arm's energy, link by link (KdlDynamics::compute_energy_terms: ½ q̇ᵀ M q̇ without forming M).
  const MonitorConfig& c = config_;
  kinetic_energy_ = kdl_.kinetic_energy;
  if (!c.kinetic_energy_includes_armature) kinetic_energy_ -= 0.5 * qd.cwiseAbs2().dot(model_->armature());
  total_energy_ = kinetic_energy_ + spring_energy;
  report_.max_kinetic_energy = std::max(report_.max_kinetic_energy, kinetic_energy_);
  report_.max_total_energy = std::max(report_.max_total_energy, total_energy_);
  if (c.energy_limit && invariants::exceeds(total_energy_, c.E_max, c.energy_tolerance))
    count(report_.energy, t, total_energy_ - c.E_max);
}

void EnergyMonitor::check_power(double t, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept {
  // The power delivered by what was sent less the monitor's own gravity compensation.
  const MonitorConfig& c = config_;
  if (held_ && has_previous_) {
    output_ = output_previous_;  // the held command: its τ_o as computed when it was sent
  } else {
    output_ = torque;
    if (c.gravity_compensation) {  // the part of the monitor's Ĝ a drive can send
      if (c.torque_limit.size() == output_.size())
        output_ -= kdl_.gravity_torques.cwiseMax(-c.torque_limit).cwiseMin(c.torque_limit);
      else
        output_ -= kdl_.gravity_torques;
    }
  }
  held_ = false;
  delivered_power_ = output_.dot(qd);
  report_.max_delivered_power =
      report_.steps == 0 ? delivered_power_ : std::max(report_.max_delivered_power, delivered_power_);
  if (c.power_limit && invariants::exceeds(delivered_power_, c.P_max, c.power_tolerance))
    count(report_.power, t, delivered_power_ - c.P_max);
  output_previous_ = output_;
}

}  // namespace seaic
