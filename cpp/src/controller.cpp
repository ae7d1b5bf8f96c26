#include "seaic/controller.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace seaic {

const char* to_string(Fault fault) noexcept {
  switch (fault) {
    case Fault::none: return "none";
    case Fault::nonfinite_state: return "nonfinite_state";
    case Fault::nonfinite_reference: return "nonfinite_reference";
    case Fault::invalid_reference: return "invalid_reference";
    case Fault::wrong_size: return "wrong_size";
    case Fault::model_failure: return "model_failure";
    case Fault::nonfinite_output: return "nonfinite_output";
    case Fault::no_reference: return "no_reference";
  }
  return "unknown";
}

Telemetry::Telemetry(int dof)
    : tank_energy(Eigen::VectorXd::Zero(dof)),
      torque_before_tanks(Eigen::VectorXd::Zero(dof)),
      gravity_torque(Eigen::VectorXd::Zero(dof)),
      torque(Eigen::VectorXd::Zero(dof)) {
  status.tank_depleted = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(dof, false);
}

namespace {
const ControllerParams& validated(const ControllerParams& p, int dof) {
  p.validate(dof);
  return p;
}
double max_energy_of(const ControllerParams& p) {
  return p.tank_max_energy ? *p.tank_max_energy : std::numeric_limits<double>::infinity();
}
// True if a caller's record has room for n joints.
bool fits(const Telemetry& out, int n) noexcept {
  return out.torque.size() == n && out.gravity_torque.size() == n && out.torque_before_tanks.size() == n &&
         out.tank_energy.size() == n && out.status.tank_depleted.size() == n;
}
// Clamps the output to ±limit (empty: no limit); sets status.torque_limit_active.
void clamp_to_torque_limit(const Eigen::VectorXd& limit, Telemetry& out) noexcept {
  out.status.torque_limit_active = false;
  if (limit.size() != out.torque.size()) return;
  for (Eigen::Index i = 0; i < limit.size(); ++i) {
    if (std::abs(out.torque(i)) > limit(i)) {
      out.torque(i) = std::clamp(out.torque(i), -limit(i), limit(i));
      out.status.torque_limit_active = true;
    }
  }
}
// Rotation angle of R ∈ SO(3), robust near 0 and π.
double rotation_angle(const Eigen::Matrix3d& R) noexcept {
  const double s = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)).norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(s, c);
}
}  // namespace

Controller::Controller(const RobotModel& model, const ControllerParams& params)
    : Controller(std::make_shared<const RobotModel>(model), params) {}

Controller::Controller(std::shared_ptr<const RobotModel> model, const ControllerParams& params)
    : model_(std::move(model)),
      n_(model_->dof()),
      params_box_(validated(params, n_)),
      reference_box_(Eigen::Matrix4d::Identity()),
      spring_(params.K_o, params.K_t, params.K_c),
      data_(*model_),
      tanks_(n_),
      telemetry_(n_),
      q_previous_(Eigen::VectorXd::Zero(n_)),
      tank_torque_previous_(Eigen::VectorXd::Zero(n_)),
      dq_(Eigen::VectorXd::Zero(n_)),
      damping_torque_(Eigen::VectorXd::Zero(n_)),
      gate_out_(Eigen::VectorXd::Zero(n_)),
      momentum_(Eigen::VectorXd::Zero(n_)) {
  initial_tank_energy_ = Eigen::VectorXd::Zero(n_);
  sent_previous_ = Eigen::VectorXd::Zero(n_);
  apply_params();
  tanks_.reset(initial_tank_energy_);
  telemetry_.tank_energy = tanks_.energy();
}

void Controller::apply_params() noexcept {
  const ControllerParams& p = params_box_.front();
  spring_ = SpatialSpring(p.K_o, p.K_t, p.K_c);
  p.initial_tank_energies(initial_tank_energy_);
  tanks_.cap(max_energy_of(p));  // a lowered upper bound applies at once
}

void Controller::publish_params(const ControllerParams& params) {
  params.validate(n_);
  params_box_.publish(params);
}

void Controller::publish_reference(const Eigen::Matrix4d& H_v0) { reference_box_.publish(H_v0); }

void Controller::set_params(const ControllerParams& params) {
  params.validate(n_);
  params_box_.front() = params;
  apply_params();
}

bool Controller::set_reference(const Eigen::Matrix4d& H) noexcept {
  reference_ = H;
  has_reference_ = true;
  if (!H.allFinite()) {
    reference_fault_ = Fault::nonfinite_reference;
    return false;
  }
  const Eigen::Matrix3d R = H.topLeftCorner<3, 3>();
  const bool rigid = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
                     std::abs(R.determinant() - 1.0) < 1e-6 && H(3, 0) == 0.0 && H(3, 1) == 0.0 && H(3, 2) == 0.0 &&
                     H(3, 3) == 1.0;
  if (!rigid) {
    reference_fault_ = Fault::invalid_reference;
    return false;
  }
  reference_fault_ = Fault::none;
  reference_inverse_.setIdentity();
  reference_inverse_.topLeftCorner<3, 3>() = R.transpose();
  reference_inverse_.topRightCorner<3, 1>() = -R.transpose() * H.topRightCorner<3, 1>();
  return true;
}

void Controller::reset(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  tanks_.reset(initial_tank_energy_);
  tank_torque_previous_.setZero();
  latched_ = Fault::none;
  has_previous_ = false;
  has_sent_ = false;
  if (q.size() != n_) {
    latched_ = Fault::wrong_size;
    return;
  }
  if (!q.allFinite()) {
    latched_ = Fault::nonfinite_state;
    return;
  }
  q_previous_ = q;
  has_previous_ = true;
}

const Eigen::VectorXd& Controller::step(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  step(q, qd, telemetry_);
  return telemetry_.torque;
}

void Controller::fault_step(const Eigen::Ref<const Eigen::VectorXd>& q, Fault why, Telemetry& out) noexcept {
  const ControllerParams& p = params_box_.front();
  if (why != Fault::no_reference) latched_ = why;
  out.status.fault = true;
  out.status.fault_code = why;
  out.status.energy_limit_active = out.status.power_limit_active = out.status.tank_guard_active = false;
  if (!fits(out, n_)) return;  // a caller's record of the wrong size: nothing can be written safely
  out.torque_before_tanks.setZero();
  out.gravity_torque.setZero();
  out.torque.setZero();
  if (p.gravity_compensation && q.size() == n_ && q.allFinite() && data_.compute_gravity_torques(q) &&
      data_.gravity_torques.allFinite()) {
    out.gravity_torque = data_.gravity_torques;
    out.torque = data_.gravity_torques;
  }
  out.status.torque_rate_limit_active = false;
  clamp_to_torque_limit(p.torque_limit, out);
  has_sent_ = false;  // the fault path is not rate-limited, and neither is the step after it
  out.tank_energy = tanks_.energy();
  out.status.tank_depleted = (tanks_.energy().array() <= p.tank_epsilon);
  out.kinetic_energy = out.initial_potential_energy = out.potential_energy = out.total_energy = 0.0;
  out.controller_power = out.delivered_power = 0.0;
  out.energy_scale = 0.0;
  out.damping_scale = 1.0;
  out.spring_wrench.setZero();
  // Nothing was sent from the tanks this step: the next charge must not bill this period.
  tank_torque_previous_.setZero();
  has_previous_ = false;
}

bool Controller::limit_output(Telemetry& out) noexcept {
  const ControllerParams& p = params_box_.front();
  out.status.torque_rate_limit_active = false;
  if (p.torque_rate_limit && has_sent_) {
    const double step_max = *p.torque_rate_limit * p.period;
    for (int i = 0; i < n_; ++i) {
      const double lo = sent_previous_(i) - step_max, hi = sent_previous_(i) + step_max;
      if (out.torque(i) < lo || out.torque(i) > hi) {
        out.torque(i) = std::clamp(out.torque(i), lo, hi);
        out.status.torque_rate_limit_active = true;
      }
    }
  }
  clamp_to_torque_limit(p.torque_limit, out);
  return out.status.torque_rate_limit_active || out.status.torque_limit_active;
}

void Controller::step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                      Telemetry& out) noexcept {
  // ---- changes published by other threads, taken whole
  if (params_box_.take()) apply_params();
  if (reference_box_.take()) set_reference(reference_box_.front());

  const ControllerParams& p = params_box_.front();

  // ---- input checks (latched faults first: they hold until reset)
  if (!fits(out, n_)) return fault_step(q, Fault::wrong_size, out);
  if (latched_ != Fault::none) return fault_step(q, latched_, out);
  if (q.size() != n_ || qd.size() != n_) return fault_step(q, Fault::wrong_size, out);
  if (!q.allFinite() || !qd.allFinite()) return fault_step(q, Fault::nonfinite_state, out);
  if (!has_reference_) return fault_step(q, Fault::no_reference, out);
  if (reference_fault_ != Fault::none) return fault_step(q, reference_fault_, out);

  // ---- 1. tanks: charge with the exact port energy of the last period
  if (has_previous_ && p.tanks) {
    dq_ = q - q_previous_;
    tanks_.absorb(tank_torque_previous_, dq_, max_energy_of(p));
  }

  // ---- 2. kinematics, dynamics, spring
  // One pass over the chain: tip pose, Jacobian, M(q) and G(q) together.
  if (!data_.compute_all(q)) return fault_step(q, Fault::model_failure, out);
  if (p.gravity_compensation) {
    out.gravity_torque = data_.gravity_torques;
  } else {
    out.gravity_torque.setZero();
  }
  const Eigen::Matrix4d& H_t0 = data_.tip_pose;
  const Eigen::Matrix4d H_tv = reference_inverse_ * H_t0;
  Vector6d W_initial;
  double V_initial = 0.0;
  spring_.evaluate(H_tv, W_initial, V_initial);
  momentum_.noalias() = data_.mass_matrix * qd;  // into the workspace: a product temporary would allocate
  const double T_k = 0.5 * qd.dot(momentum_);

  // ---- 3. energy limit (19, corrected)
  double lambda = 1.0;
  if (p.energy_limit && T_k + V_initial > p.E_max) {
    // V_pi ≤ 0 here only for a large K_c far from the set point: nothing to scale, the spring is released.
    lambda = V_initial > 0.0 ? std::clamp((p.E_max - T_k) / V_initial, 0.0, 1.0) : 0.0;
  }

  // ---- 4. spring torque through the Jacobian: rotate [m; f] from tip into base coordinates
  const Eigen::Matrix3d R_t0 = H_t0.topLeftCorner<3, 3>();
  Vector6d W_base;  // [f; m] in base coordinates, KDL's row order
  W_base.head<3>() = lambda * (R_t0 * W_initial.tail<3>());
  W_base.tail<3>() = lambda * (R_t0 * W_initial.head<3>());
  out.torque_before_tanks.noalias() = data_.jacobian.transpose() * W_base;

  // ---- 5-6. power limit (21-23)
  damping_torque_.noalias() = p.B * qd;
  const double spring_power = out.torque_before_tanks.dot(qd);
  const double damping_power = qd.dot(damping_torque_);  // > 0 for q̇ ≠ 0 (B̄_i positive definite)
  double beta = 1.0;
  if (p.power_limit && spring_power - damping_power > p.P_max && damping_power > 0.0) {
    beta = (spring_power - p.P_max) / damping_power;
  }
  out.torque_before_tanks.noalias() -= beta * damping_torque_;

  // ---- 7. tanks gate the torque; gravity compensation is added outside them
  bool guarded = false;
  if (p.tanks) {
    guarded = tanks_.gate(out.torque_before_tanks, qd, p.tank_epsilon, p.period, DepletedLaw::fade,
                          gate_out_, out.status.tank_depleted);
  } else {
    gate_out_ = out.torque_before_tanks;
    out.status.tank_depleted = (tanks_.energy().array() <= p.tank_epsilon);
  }
  out.torque = gate_out_ + out.gravity_torque;

  if (!out.torque.allFinite() || !std::isfinite(T_k) || !std::isfinite(V_initial))
    return fault_step(q, Fault::nonfinite_output, out);
  const bool limited = limit_output(out);
  if (limited) gate_out_ = out.torque - out.gravity_torque;  // what the tanks actually pay for

  // ---- telemetry and the state for the next charge
  out.kinetic_energy = T_k;
  out.initial_potential_energy = V_initial;
  out.potential_energy = lambda * V_initial;
  out.total_energy = T_k + lambda * V_initial;
  out.energy_scale = lambda;
  out.damping_scale = beta;
  out.controller_power = spring_power - beta * damping_power;
  out.delivered_power = gate_out_.dot(qd);
  out.position_error = H_tv.topRightCorner<3, 1>().norm();
  out.orientation_error = rotation_angle(H_tv.topLeftCorner<3, 3>());
  out.spring_wrench = lambda * W_initial;
  out.tip_pose = H_t0;
  out.tank_energy = tanks_.energy();
  out.status.energy_limit_active = lambda < 1.0;
  out.status.power_limit_active = beta > 1.0;
  out.status.tank_guard_active = guarded;
  out.status.fault = false;
  out.status.fault_code = Fault::none;

  sent_previous_ = out.torque;
  has_sent_ = true;
  q_previous_ = q;
  if (p.tanks)
    tank_torque_previous_ = gate_out_;
  else
    tank_torque_previous_.setZero();
  has_previous_ = true;
}

}  // namespace seaic
