#include "seaic/control/contact.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "seaic/checks.hpp"
#include "seaic/errors.hpp"

namespace seaic {

const char* to_string(ContactReaction reaction) noexcept {
  switch (reaction) {
    case ContactReaction::none: return "none";
    case ContactReaction::lower_limits: return "lower_limits";
    case ContactReaction::retract: return "retract";
    case ContactReaction::stop: return "stop";
  }
  return "unknown";
}

void ContactParams::validate(int dof, double E_max, double P_max, double period) const {
  checks::non_negative(observer_gain, "contact.observer_gain", "1/s");
  if (observer_gain * period > 1.0) {
    std::ostringstream os;
    os << "times the period must be <= 1 (got " << observer_gain << " 1/s x " << period
       << " s): a faster observer overshoots in discrete time";
    throw InvalidParameter("contact.observer_gain", os.str());
  }
  checks::positive(wrench_damping, "contact.wrench_damping");
  if (torque_threshold.size() != 0) {
    if (torque_threshold.size() != dof) {
      std::ostringstream os;
      os << "expected size " << dof << " (or empty for none), got size " << torque_threshold.size();
      throw InvalidParameter("contact.torque_threshold", os.str());
    }
    if (!torque_threshold.allFinite() || !(torque_threshold.array() > 0.0).all())
      throw InvalidParameter("contact.torque_threshold", "every entry must be finite and > 0 N m");
  }
  if (force_threshold) checks::positive(*force_threshold, "contact.force_threshold", "N");
  if (payload_threshold) {
    checks::positive(*payload_threshold, "contact.payload_threshold", "N");
    if (!(observer_gain > 0.0))
      throw InvalidParameter("contact.observer_gain",
                             "must be > 0 when payload_threshold is set (the check uses the observer's estimate)");
  }
  checks::positive(rest_speed, "contact.rest_speed", "m/s");
  checks::non_negative(payload_settle_time, "contact.payload_settle_time", "s");
  if (detects() && !(observer_gain > 0.0))
    throw InvalidParameter("contact.observer_gain",
                           "must be > 0 when a detection threshold is set (detection uses the observer's estimate)");
  if (!(release_ratio > 0.0 && release_ratio < 1.0)) {
    std::ostringstream os;
    os << "must be in (0, 1) (got " << release_ratio << ")";
    throw InvalidParameter("contact.release_ratio", os.str());
  }
  switch (reaction) {
    case ContactReaction::none:
    case ContactReaction::lower_limits:
    case ContactReaction::retract:
    case ContactReaction::stop: break;
    default: throw InvalidParameter("contact.reaction", "is not one of none, lower_limits, retract, stop");
  }
  if (reaction != ContactReaction::none && !detects())
    throw InvalidParameter(
        "contact.reaction",
        std::string("'") + to_string(reaction) + "' needs a detection threshold (torque_threshold or force_threshold)");
  checks::positive(contact_E_max, "contact.contact_E_max", "J");
  checks::positive(contact_P_max, "contact.contact_P_max", "W");
  if (reaction == ContactReaction::lower_limits) {  // the contact limits are lower ones
    if (contact_E_max > E_max) throw InvalidParameter("contact.contact_E_max", "must be <= E_max under lower_limits");
    if (contact_P_max > P_max) throw InvalidParameter("contact.contact_P_max", "must be <= P_max under lower_limits");
  }
  checks::positive(retract_distance, "contact.retract_distance", "m");
}

MomentumObserver::MomentumObserver(const RobotModel& model)
    : p0_(Eigen::VectorXd::Zero(model.dof())),
      integral_(Eigen::VectorXd::Zero(model.dof())),
      residual_(Eigen::VectorXd::Zero(model.dof())),
      bias_previous_(Eigen::VectorXd::Zero(model.dof())),
      bias_(Eigen::VectorXd::Zero(model.dof())),
      momentum_(Eigen::VectorXd::Zero(model.dof())),
      coriolis_transpose_(Eigen::VectorXd::Zero(model.dof())) {}

void MomentumObserver::reset() noexcept {
  started_ = false;
  residual_.setZero();
  integral_.setZero();
}

bool MomentumObserver::update(RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd,
                              const Eigen::Ref<const Eigen::VectorXd>& torque_held, bool gravity, double period,
                              double gain) noexcept {
  const Eigen::Index n = residual_.size();
  if (q.size() != n || qd.size() != n || torque_held.size() != n) return reset(), false;
  // Cᵀq̇ = Ṁq̇ − Cq̇, exactly (RobotData::compute_coriolis_transpose_torques).
  if (!data.compute_coriolis_transpose_torques(q, qd)) return reset(), false;
  coriolis_transpose_ = data.coriolis_transpose_torques;
  bias_ = -coriolis_transpose_;
  if (gravity) bias_ += data.gravity_torques;
  momentum_.noalias() = data.mass_matrix * qd;
  if (!started_) {
    p0_ = momentum_;
    integral_.setZero();
    residual_.setZero();
    bias_previous_ = bias_;
    started_ = true;
    return true;
  }
  integral_ += period * (torque_held - 0.5 * (bias_previous_ + bias_) + residual_);
  residual_ = gain * (momentum_ - p0_ - integral_);
  bias_previous_ = bias_;
  if (!residual_.allFinite()) return reset(), false;
  return true;
}

Vector6d tip_wrench_from_torque(const Matrix6Xd& jacobian, const Eigen::Matrix4d& tip_pose,
                                const Eigen::Ref<const Eigen::VectorXd>& external_torque, double damping) noexcept {
  // A = J Jᵀ + μ² I and b = J τ, coefficient by coefficient (fixed size: no temporary is allocated).
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Identity() * damping * damping;
  Vector6d b = Vector6d::Zero();
  for (Eigen::Index j = 0; j < jacobian.cols(); ++j) {
    const Vector6d c = jacobian.col(j);
    A += c * c.transpose();
    b += c * external_torque(j);
  }
  const Vector6d W = A.ldlt().solve(b);  // [f; m] in base coordinates (J's rows [v; ω])
  const Eigen::Matrix3d Rt = tip_pose.topLeftCorner<3, 3>().transpose();
  Vector6d out;
  out.head<3>() = Rt * W.tail<3>();
  out.tail<3>() = Rt * W.head<3>();
  return out;
}

void ContactReactionState::reset() noexcept {
  contact_ = latched_ = false;
  armed_ = true;
  time_ = std::numeric_limits<double>::quiet_NaN();
}

void ContactReactionState::detect(const ContactParams& c, const Eigen::Ref<const Eigen::VectorXd>& external_torque,
                                  const Vector6d& external_wrench, double time) noexcept {
  if (!c.detects()) {
    contact_ = false;
    return;
  }
  const double ratio = contact_ ? c.release_ratio : 1.0;
  bool over = false;
  if (c.torque_threshold.size() == external_torque.size())
    over = (external_torque.array().abs() > ratio * c.torque_threshold.array()).any();
  if (c.force_threshold) over |= external_wrench.tail<3>().norm() > ratio * *c.force_threshold;
  if (over && !contact_) time_ = time;
  contact_ = over;
}

bool ContactReactionState::react(const ContactParams& c, const Eigen::Matrix4d& tip_pose,
                                 const Eigen::Ref<const Matrix3Xd>& J_v, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const Vector6d& external_wrench, double& E_max, double& P_max) noexcept {
  const bool latching = c.reaction == ContactReaction::retract || c.reaction == ContactReaction::stop;
  if (!contact_) armed_ = true;  // the contact ended: the next one may latch again
  if (latching && contact_ && !latched_ && armed_) {
    Eigen::Matrix4d H = tip_pose;
    if (c.reaction == ContactReaction::retract) {  // back off along the force the contact exerts on the robot
      const Eigen::Vector3d f = tip_pose.topLeftCorner<3, 3>() * external_wrench.tail<3>();
      const Eigen::Vector3d v = J_v * qd;
      Eigen::Vector3d away = Eigen::Vector3d::Zero();
      if (f.norm() > 1e-9)
        away = f.normalized();
      else if (v.norm() > 1e-9)
        away = -v.normalized();
      H.topRightCorner<3, 1>() += c.retract_distance * away;
    }
    reference_inverse_ = rigid_inverse(H);
    latched_ = true;
  }
  if (c.reaction == ContactReaction::lower_limits && contact_) {
    E_max = std::min(E_max, c.contact_E_max);
    P_max = std::min(P_max, c.contact_P_max);
  }
  return latched_ && c.reaction == ContactReaction::stop;
}

void ContactReactionState::release() noexcept {
  latched_ = false;
  armed_ = !contact_;  // a contact still detected does not latch again until the hysteresis releases it
}

}  // namespace seaic
