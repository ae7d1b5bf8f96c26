// seaic: a simulated arm on the model's own dynamics, for hosts, tests and the closed-loop runner.
#pragma once

#include <Eigen/Core>

#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"

namespace seaic {

/// The arm of a RobotModel as a plant: M(q) q̈ + C(q, q̇) q̇ + G(q) = τ + τ_ext − τ_f, with M including the model's
/// armature, G only when `gravity` is set, and an optional joint friction τ_f = f_c tanh(q̇ / 0.01 rad/s) + f_v q̇.
/// The torques are held over each call of advance() (a zero-order hold, as a drive holds the controller's command)
/// and integrated with `substeps` semi-implicit Euler steps, the friction linearly implicit ((M + h τ_f'(q̇)) q̈ =
/// the rest: the tanh's slope at rest, 100 f_c, is stiff for a light joint). Its energy error per period is of order
/// (Δt/substeps)·|q̈|·|q̇|·M; the work of friction and of τ_ext is accumulated exactly as held torque × increment.
/// advance() is noexcept and allocates nothing.
class ExactPlant {
 public:
  /// @throws std::bad_alloc only.
  explicit ExactPlant(const RobotModel& model, bool gravity = true);

  /// Coulomb (N·m) and viscous (N·m·s/rad) friction per joint: size n, or size 1 for every joint.
  /// @throws InvalidParameter("friction") on a wrong size, a negative or a non-finite value.
  void set_friction(const Eigen::VectorXd& coulomb, const Eigen::VectorXd& viscous);

  /// Carries `payload` at the tip (as RobotData::set_payload). Precondition: payload.validate() passed.
  void set_payload(const Payload& payload) noexcept { data_.set_payload(payload); }

  /// Advances by dt with τ and τ_ext held, in `substeps` steps. @return false on a wrong size (of τ, τ_ext, or of
  /// q or q̇ after a direct assignment), a singular M or a non-finite state (the state is then left as it was).
  bool advance(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt, int substeps,
               const Eigen::Ref<const Eigen::VectorXd>& tau_ext) noexcept {
    return advance(tau, dt, substeps, tau_ext, Eigen::Vector3d::Zero());
  }
  /// The same with a force at the tip as well: `tip_force` (N, base coordinates) acts at the tip frame's origin,
  /// held over the call, and enters each substep as J_v(q)ᵀ f at that substep's q (J_v from the substep's own
  /// pass: no extra kinematics).
  bool advance(const Eigen::Ref<const Eigen::VectorXd>& tau, double dt, int substeps,
               const Eigen::Ref<const Eigen::VectorXd>& tau_ext, const Eigen::Vector3d& tip_force) noexcept;
  /// ½ q̇ᵀ M(q) q̇ (M with armature), J; NaN if q or q̇ does not have the model's size.
  double kinetic_energy() noexcept;
  /// Energy the friction took out since construction, J (≥ 0).
  double friction_work() const noexcept { return friction_work_; }

  Eigen::VectorXd q, qd;  ///< the state, rad and rad/s (set them directly)

 private:
  bool solve_mass_matrix() noexcept;  // q̈ = M⁻¹ rhs into qdd_; false unless M is positive definite

  RobotData data_;
  bool gravity_;
  Eigen::MatrixXd factor_;            // M = L Lᵀ of the substep
  Eigen::VectorXd inverse_diagonal_;  // 1/L_ii
  Eigen::VectorXd coulomb_, viscous_, rhs_, qdd_, q_saved_, qd_saved_, friction_, slope_;
  double friction_work_ = 0.0;
};

}  // namespace seaic
