#include "seaic/control/controller_params.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <string>

#include "seaic/checks.hpp"
#include "seaic/control/spatial_spring.hpp"
#include "seaic/errors.hpp"

namespace seaic {
namespace {

void validate_damping(const ControllerParams& p, int dof) {
  if (p.B.rows() != dof || p.B.cols() != dof) {
    std::ostringstream os;
    os << "expected shape (" << dof << ", " << dof << "), got shape (" << p.B.rows() << ", " << p.B.cols() << ")";
    throw InvalidParameter("B", os.str());
  }
  checks::positive_definite(p.B, "B");
  if (!(p.damping_bound > 0.0 && p.damping_bound <= 2.0)) {
    std::ostringstream os;
    os << "must be in (0, 2] (got " << p.damping_bound << "): above 2 the held damping pumps energy into the arm";
    throw InvalidParameter("damping_bound", os.str());
  }
  if (!(p.armature_certainty >= 0.0 && p.armature_certainty <= 1.0)) {
    std::ostringstream os;
    os << "must be in [0, 1] (got " << p.armature_certainty
       << "): the share of the model's armature the damping bound counts on";
    throw InvalidParameter("armature_certainty", os.str());
  }
}

void validate_posture(const ControllerParams& p, int dof) {
  if (p.K_q.size() != 0) {
    if (p.K_q.rows() != dof || p.K_q.cols() != dof) {
      std::ostringstream os;
      os << "expected shape (" << dof << ", " << dof << ") or empty, got shape (" << p.K_q.rows() << ", "
         << p.K_q.cols() << ")";
      throw InvalidParameter("K_q", os.str());
    }
    checks::finite(p.K_q, "K_q");
    checks::symmetric(p.K_q, "K_q");
    const double lmin = checks::min_eigenvalue(p.K_q);
    if (lmin < -1e-12 * std::max(1.0, p.K_q.cwiseAbs().maxCoeff())) {
      std::ostringstream os;
      os << "must be positive semidefinite (smallest eigenvalue " << lmin << ")";
      throw InvalidParameter("K_q", os.str());
    }
  }
  if (p.q_rest.size() != 0) {
    if (p.q_rest.size() != dof) {
      std::ostringstream os;
      os << "expected size " << dof << " or empty, got size " << p.q_rest.size();
      throw InvalidParameter("q_rest", os.str());
    }
    checks::finite(p.q_rest, "q_rest");
  }
  p.payload.validate();
  p.body_region.validate();
}

void validate_limits(const ControllerParams& p, int dof) {
  checks::positive(p.E_max, "E_max", "J");
  checks::positive(p.P_max, "P_max", "W");
  checks::positive(p.period, "period", "s");
  if (p.torque_limit.size() != 0) {
    if (p.torque_limit.size() != dof) {
      std::ostringstream os;
      os << "expected size " << dof << " (or empty for none), got size " << p.torque_limit.size();
      throw InvalidParameter("torque_limit", os.str());
    }
    if (!p.torque_limit.allFinite() || !(p.torque_limit.array() > 0.0).all())
      throw InvalidParameter("torque_limit", "every entry must be finite and > 0 N m");
  }
  if (p.torque_rate_limit) checks::positive(*p.torque_rate_limit, "torque_rate_limit", "N m/s");
}

void validate_budget(const ControllerParams& p) {
  switch (p.tank_policy) {
    case TankPolicy::per_joint:
    case TankPolicy::shared:
    case TankPolicy::budgeted: break;
    default: throw InvalidParameter("tank_policy", "is not one of per_joint, shared, budgeted");
  }
  checks::non_negative(p.tank_budget, "tank_budget", "J");
  checks::non_negative(p.tank_refill_power, "tank_refill_power", "W");
  if (p.tank_policy == TankPolicy::budgeted) {
    std::ostringstream os;
    if (!(p.tank_refill_power > 0.0)) {
      os << "must be > 0 W under the budgeted policy (got " << p.tank_refill_power << " W: the budget could never "
         << "be drawn)";
      throw InvalidParameter("tank_refill_power", os.str());
    }
    if (p.tank_refill_power > p.P_max) {
      os << "must be <= P_max under the budgeted policy (" << p.tank_refill_power << " W > " << p.P_max << " W)";
      throw InvalidParameter("tank_refill_power", os.str());
    }
  }
  checks::positive(p.task_energy_window, "task_energy_window", "s");
}

void validate_tanks(const ControllerParams& p, int dof) {
  const Eigen::VectorXd& H0 = p.tank_initial_energy;
  if (H0.size() != 1 && H0.size() != dof) {
    std::ostringstream os;
    os << "expected size 1 or " << dof << ", got size " << H0.size();
    throw InvalidParameter("tank_initial_energy", os.str());
  }
  checks::finite(H0, "tank_initial_energy");
  checks::positive(p.tank_epsilon, "tank_epsilon", "J");
  // ε is each tank's threshold, or the one reservoir's: below its initial energy (the sum of the initial ones).
  const bool shared = p.tank_policy == TankPolicy::shared;
  const double lowest = shared ? (H0.size() == 1 ? dof * H0(0) : H0.sum()) : H0.minCoeff();
  if (!(p.tank_epsilon < lowest)) {
    std::ostringstream os;
    os << "must be below the initial " << (shared ? "reservoir energy (epsilon " : "tank energy (epsilon ")
       << p.tank_epsilon << " J, " << (shared ? "initial reservoir " : "lowest initial energy ") << lowest << " J)";
    throw InvalidParameter("tank_epsilon", os.str());
  }
  if (p.tank_max_energy) {
    if (!std::isfinite(*p.tank_max_energy))
      throw InvalidParameter("tank_max_energy", "must be finite (or None for no bound)");
    if (*p.tank_max_energy < H0.maxCoeff()) {
      std::ostringstream os;
      os << "must be >= the initial tank energy (" << *p.tank_max_energy << " J < " << H0.maxCoeff() << " J)";
      throw InvalidParameter("tank_max_energy", os.str());
    }
  }
  checks::non_negative(p.overdraft_tolerance, "overdraft_tolerance", "J");
  checks::non_negative(p.inertia_mismatch_tolerance, "inertia_mismatch_tolerance", "J");
  checks::non_negative(p.position_noise, "position_noise", "rad");
  checks::non_negative(p.velocity_noise, "velocity_noise", "rad/s");
  if (p.velocity_noise > 1e3)
    throw InvalidParameter("velocity_noise",
                           "must be at most 1000 rad/s (got " + std::to_string(p.velocity_noise) + ")");
  // A margin this large would only stop the arm (and |τ|·2δ could overflow): a measurement error is far smaller.
  if (p.position_noise > 1.0)
    throw InvalidParameter("position_noise", "must be at most 1 rad (got " + std::to_string(p.position_noise) + ")");
  validate_budget(p);
}

void validate_safety_functions(const ControllerParams& p) {
  if (!(p.joint_limit_margin >= 0.0) || !std::isfinite(p.joint_limit_margin))
    throw InvalidParameter("joint_limit_margin",
                           "must be finite and >= 0 (0: off), got " + std::to_string(p.joint_limit_margin));
  for (std::size_t i = 0; i < p.zones.size(); ++i) p.zones[i].validate(("zones[" + std::to_string(i) + "]").c_str());
  if (p.tcp_speed_limit && (!(*p.tcp_speed_limit > 0.0) || !std::isfinite(*p.tcp_speed_limit)))
    throw InvalidParameter("tcp_speed_limit", "must be finite and > 0 m/s, or none");
  if (!(p.stop_rest_speed > 0.0) || !std::isfinite(p.stop_rest_speed))
    throw InvalidParameter("stop_rest_speed", "must be finite and > 0 m/s");
}

}  // namespace

ControllerParams ControllerParams::paper(int dof) {
  if (dof < 1) throw InvalidParameter("dof", "a controller needs at least one joint (got " + std::to_string(dof) + ")");
  ControllerParams p;
  p.B = 50.0 * Eigen::MatrixXd::Identity(dof, dof);
  return p;
}

void ControllerParams::validate(int dof) const {
  if (dof < 1) throw InvalidParameter("dof", "a controller needs at least one joint (got " + std::to_string(dof) + ")");
  SpatialSpring::validate(K_o, K_t, K_c);
  validate_damping(*this, dof);
  validate_limits(*this, dof);
  validate_tanks(*this, dof);
  validate_posture(*this, dof);
  contact.validate(dof, E_max, P_max, period);
  if (!wrench_feedforward.allFinite()) throw InvalidParameter("wrench_feedforward", "every entry must be finite");
  validate_safety_functions(*this);
}

void ControllerParams::validate(const RobotModel& model) const {
  validate(model.dof());
  for (std::size_t i = 0; i < zones.size(); ++i)
    for (const std::string& link : zones[i].frames) try {
        (void)model.link_frame(link);
      } catch (const InvalidParameter& e) {
        const std::string what = e.what();  // "link: ...": the reason, under this field's name
        throw InvalidParameter("zones[" + std::to_string(i) + "].frames", what.substr(e.parameter().size() + 2));
      }
  const double d = joint_limit_margin;
  if (!(d > 0.0)) return;
  const double peak = barrier_peak_effort(E_max, d);
  for (int n = 0; n < model.dof(); ++n) {
    const double lo = model.lower_limits()(n), hi = model.upper_limits()(n);
    if (std::isfinite(lo) && std::isfinite(hi) && !(hi - lo > 2.0 * d))
      throw InvalidParameter("joint_limit_margin", "joint " + std::to_string(n) + " has a range of " +
                                                       std::to_string(hi - lo) + ", not wider than twice the margin " +
                                                       std::to_string(d));
    if (torque_limit.size() == model.dof() && peak > torque_limit(n))
      throw InvalidParameter("joint_limit_margin",
                             "joint " + std::to_string(n) + ": a barrier that stops E_max = " + std::to_string(E_max) +
                                 " J within " + std::to_string(d) + " needs up to " + std::to_string(peak) +
                                 ", above its torque limit " + std::to_string(torque_limit(n)) +
                                 "; use a margin of at least " +
                                 std::to_string(barrier_peak_effort(E_max, 1.0) / torque_limit(n)));
  }
}

void ControllerParams::initial_tank_energies(Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  if (tank_initial_energy.size() == 1)
    out.setConstant(tank_initial_energy(0));
  else
    out = tank_initial_energy;
}

}  // namespace seaic
