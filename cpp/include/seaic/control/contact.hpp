// seaic: contact awareness: external torque and wrench estimation, collision detection and the reactions.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>

#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"
#include "seaic/types.hpp"

namespace seaic {

/// What the controller does when it detects a contact (ContactParams::reaction).
enum class ContactReaction : std::uint8_t {
  none = 0,      ///< report only (status.contact, contact_time)
  lower_limits,  ///< E_max, P_max switch to contact_E_max, contact_P_max while the contact lasts (hysteresis)
  retract,       ///< the reference is backed off from the contact by retract_distance along the estimated
                 ///< external force, until release_contact() or reset()
  stop,          ///< the reference is frozen at the pose of detection and the spring (and W_ff) released:
                 ///< damping only, until release_contact() or reset()
};

/// Name of a reaction, e.g. "retract".
const char* to_string(ContactReaction reaction) noexcept;

/// Contact estimation, detection and reaction (ControllerParams::contact). SI units.
struct ContactParams {
  /// Gain K_O of the momentum observer, 1/s (≥ 0; 0: no estimation, external_torque stays 0). The estimate
  /// follows the true external torque as a first-order lag of time constant 1/K_O: r(k) = r(k−1) +
  /// K_O·period·(τ_ext − r(k−1)). K_O·period ≤ 1 (no overshoot in discrete time). Costs two extra mass-matrix
  /// passes and one Newton-Euler pass per step.
  double observer_gain = 0.0;
  /// Damping μ of the TCP wrench's pseudo-inverse, W = (J Jᵀ + μ² I)⁻¹ J τ_ext (> 0): bounds the estimate near
  /// singular configurations, where part of a wrench cannot be seen in the joints at all.
  double wrench_damping = 0.01;
  /// Detection on the estimated joint torque: per joint |τ_ext,n| > threshold_n, N·m (n values, > 0), or empty.
  Eigen::VectorXd torque_threshold;
  /// Detection on the estimated TCP force ‖f_ext‖ > threshold, N (> 0), or none.
  std::optional<double> force_threshold;
  /// Hysteresis: a detected contact is released when every detector is below release_ratio × its threshold
  /// (0 < ratio < 1).
  double release_ratio = 0.5;
  ContactReaction reaction = ContactReaction::none;
  double contact_E_max = 0.1;      ///< lower_limits: E_max while in contact, J (> 0; ≤ E_max under lower_limits)
  double contact_P_max = 0.5;      ///< lower_limits: P_max while in contact, W (> 0; ≤ P_max under lower_limits)
  double retract_distance = 0.05;  ///< retract: how far the reference backs off, m (> 0)
  /// Payload check: at rest, the observer's steady external force along gravity is the weight the plant carries
  /// beyond the declared payload (Telemetry::payload_error_N; link mass errors show in it too). When
  /// |payload_error_N| exceeds this, N (> 0; needs observer_gain > 0), after `payload_settle_time` at rest,
  /// status.payload_mismatch is set (a report: the step's law is unchanged). None: no check.
  std::optional<double> payload_threshold;
  double rest_speed = 0.01;          ///< the tip counts as at rest below this speed, m/s (> 0)
  double payload_settle_time = 0.2;  ///< how long at rest before the payload check reports, s (≥ 0)

  /// True if a threshold is set (detection is on).
  bool detects() const noexcept { return torque_threshold.size() != 0 || force_threshold.has_value(); }
  /// @throws InvalidParameter naming the field ("contact.observer_gain", …) and what is wrong.
  void validate(int dof, double E_max, double P_max, double period) const;
};

/// The generalized-momentum observer of De Luca et al. (Haddadin, De Luca, Albu-Schäffer, IEEE T-RO 2017, §V) on
/// the controller's model, in discrete time. With p = M(q) q̇ and the model M q̈ + C q̇ + G = τ + τ_ext,
/// ṗ = τ + τ_ext − β with β = G − Cᵀq̇. Each step k:
///   I(k) = I(k−1) + period · (τ(k−1) − ½ (β(k−1) + β(k)) + r(k−1))     (τ held over the period: exact)
///   r(k) = K_O · (p(k) − p(0) − I(k))
/// so r follows τ_ext as ṙ = K_O (τ_ext − r). Cᵀq̇ = Ṁq̇ − Cq̇ exactly, in O(n)
/// (RobotData::compute_coriolis_transpose_torques on the controller's workspace, which reuses the link poses of its
/// compute_all). G enters only when the controller adds
/// gravity compensation (otherwise the host compensates gravity, and the torque it sends is the net one).
/// update() is noexcept and allocation-free.
class MomentumObserver {
 public:
  /// @throws std::bad_alloc only.
  explicit MomentumObserver(const RobotModel& model);
  /// The next update() starts the observer (p(0) there, r = 0).
  void reset() noexcept;
  /// One step. `data` is the controller's workspace after compute_all(q) (its M, G; its Cᵀq̇ is computed here, so
  /// it carries the controller's payload); `torque_held` the whole
  /// torque sent over the period just ended (gravity compensation included), `gravity` whether G counts.
  /// @return false on a wrong size or a failed model pass (the estimate is then reset to zero).
  bool update(RobotData& data, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
              const Eigen::Ref<const Eigen::VectorXd>& torque_held, bool gravity, double period, double gain) noexcept;
  /// r ≈ τ_ext, N·m (n).
  const Eigen::VectorXd& external_torque() const noexcept { return residual_; }
  /// Cᵀ(q, q̇)q̇ of the last update, N·m (n).
  const Eigen::VectorXd& coriolis_transpose_torques() const noexcept { return coriolis_transpose_; }

 private:
  Eigen::VectorXd p0_, integral_, residual_, bias_previous_, bias_, momentum_, coriolis_transpose_;
  bool started_ = false;
};

/// The TCP wrench seen in an external joint torque: W = (J Jᵀ + μ² I)⁻¹ J τ_ext with J the base-frame geometric
/// Jacobian at the tip origin (rows [v; ω]), returned as [m; f] at the tip origin in tip coordinates (like
/// Telemetry::spring_wrench). noexcept, allocation-free.
Vector6d tip_wrench_from_torque(const Matrix6Xd& jacobian, const Eigen::Matrix4d& tip_pose,
                                const Eigen::Ref<const Eigen::VectorXd>& external_torque, double damping) noexcept;

/// Contact detection with hysteresis and the reaction it latches (ControllerParams::contact), the state they keep
/// from step to step. Detection: any joint's |τ_ext| or the TCP force above its threshold starts a contact; it ends
/// when every one is below release_ratio × its threshold. Reaction: lower_limits lowers E_max and P_max to
/// contact_E_max and contact_P_max while the contact lasts; retract and stop latch at detection a reference of their
/// own (the tip pose then; retract moves it retract_distance along the force the contact exerts on the robot, or
/// against the TCP velocity if the force is 0), held until release() or reset(); stop also releases the spring.
/// Allocation-free; every function noexcept.
class ContactReactionState {
 public:
  /// No contact, nothing latched, armed.
  void reset() noexcept;
  /// One step's detection from the estimated τ_ext (n) and TCP wrench [m; f] (tip frame) at `time` (s since reset).
  void detect(const ContactParams& c, const Eigen::Ref<const Eigen::VectorXd>& external_torque,
              const Vector6d& external_wrench, double time) noexcept;
  /// One step's reaction at the tip pose H_t^0 and its linear Jacobian rows J_v (3×n) at q̇: `E_max`, `P_max` lowered
  /// (lower_limits), the reference latched (retract, stop); @return true if the spring is released (stop).
  bool react(const ContactParams& c, const Eigen::Matrix4d& tip_pose, const Eigen::Ref<const Matrix3Xd>& J_v,
             const Eigen::Ref<const Eigen::VectorXd>& qd, const Vector6d& external_wrench, double& E_max,
             double& P_max) noexcept;
  /// Lets the latched reaction go; a contact still detected does not latch again until the hysteresis releases it.
  void release() noexcept;
  /// A reaction no longer configured lets go (the parameters changed).
  void unlatch() noexcept { latched_ = false; }

  bool contact() const noexcept { return contact_; }
  bool latched() const noexcept { return latched_; }
  /// s since reset at the detection in force (NaN: none since reset).
  double contact_time() const noexcept { return time_; }
  /// (H_v^0)⁻¹ of the latched reaction's reference.
  const Eigen::Matrix4d& reference_inverse() const noexcept { return reference_inverse_; }

 private:
  bool contact_ = false;  // a contact is detected (with hysteresis)
  bool latched_ = false;  // retract/stop hold their own reference until release() or reset()
  bool armed_ = true;     // false after release() until the contact in force has ended
  double time_ = std::numeric_limits<double>::quiet_NaN();
  Eigen::Matrix4d reference_inverse_ = Eigen::Matrix4d::Identity();
};

}  // namespace seaic
