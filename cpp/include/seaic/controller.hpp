// seaic: the Safety- and Energy-Aware Impedance Controller for an n-joint arm (paper §III-B, §IV-B).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "seaic/controller_params.hpp"
#include "seaic/energy_tanks.hpp"
#include "seaic/robot_data.hpp"
#include "seaic/robot_model.hpp"
#include "seaic/spatial_spring.hpp"
#include "seaic/telemetry.hpp"
#include "seaic/triple_buffer.hpp"

namespace seaic {

/// The Safety- and Energy-Aware Impedance Controller of Raiola et al. (RA-L 2018), as corrected in
/// docs/controller.md.
///
/// Frames: 0 = the model's base link, t = its tip link, v = the virtual (reference) frame.
/// H_v^0 is given by set_reference(); H_t^v = (H_v^0)⁻¹ H_t^0.
///
/// Each step, with the measured q, q̇ (rad, rad/s):
///   1. tanks:  H_n ← H_n − τ_o,n(k−1)·(q_n(k) − q_n(k−1))          (exact port energy of the last period)
///   2. spring: W_i^t, V_pi from the initial stiffnesses (SpatialSpring);  T_k = ½ q̇ᵀ M(q) q̇
///   3. energy: λ = 1 if T_k + V_pi ≤ E_max, else clamp((E_max − T_k)/V_pi, 0, 1)  (λ = 1 with the limit off)
///   4. torque: τ_s = λ Jᵀ [R_t^0 f_i; R_t^0 m_i]  (J: base frame, tip origin, rows [v; ω])
///   5. power:  P_s = τ_sᵀ q̇, D = q̇ᵀ B̄_i q̇;  β = 1 if P_s − D ≤ P_max, else (P_s − P_max)/D  (β = 1 with the limit off)
///   6. τ_c = τ_s − β B̄_i q̇;  P_c = P_s − β D  (= P_max exactly when the limit acts)
///   7. τ_o = tank gate of τ_c (EnergyTanks, law (28), guard);  τ = τ_o + Ĝ(q) (if gravity compensation is on)
///   8. optional torque-rate limit, then torque limit, on τ; the tanks are charged with what was sent.
///
/// Preconditions: set_reference() before the first step; reset(q) before the first step of a run (a
/// step without reset starts the run at its own q). The step is noexcept, allocates nothing and takes
/// no lock; on non-finite or wrong-size input it enters a latched fault state (Telemetry::status):
/// the torque is then Ĝ(q) when that is finite (and gravity compensation is on), else zero, and the
/// tanks are frozen until reset(). It never returns NaN.
///
/// Threads: one thread steps it (and may call every function). Other threads may only call
/// publish_params() and publish_reference(): the step takes the latest published value whole at its start,
/// through a lock-free triple buffer, without blocking.
class Controller {
 public:
  /// @throws InvalidParameter if `params.validate(model->dof())` fails.
  Controller(std::shared_ptr<const RobotModel> model, const ControllerParams& params);
  Controller(const RobotModel& model, const ControllerParams& params);

  /// Sets the reference H_v^0 (4×4, base frame). noexcept and allocation-free, for use every cycle.
  /// @return false if H is not finite or not a rigid transform; the next step then faults (latched).
  bool set_reference(const Eigen::Matrix4d& H_v0) noexcept;
  const Eigen::Matrix4d& reference() const noexcept { return reference_; }

  /// Starts a run at q: tanks to their initial energy, fault cleared, the held torque forgotten.
  /// noexcept and allocation-free; a q of the wrong size or non-finite latches a fault.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

  /// One control step; returns the torque to send (n), also in telemetry().torque.
  const Eigen::VectorXd& step(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;
  /// One control step writing into a caller-owned record made with Telemetry(dof()).
  /// If `out` has the wrong size the step faults (wrong_size) without writing vectors.
  void step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
            Telemetry& out) noexcept;

  /// The record of the last step(q, qd).
  const Telemetry& telemetry() const noexcept { return telemetry_; }

  /// Replaces every parameter (gains, limits, tank settings) from the next step on. Tank energies are
  /// kept (a new tank_initial_energy applies at the next reset); a lower tank_max_energy applies at once.
  /// The stepping thread only. @throws InvalidParameter (the old parameters are kept).
  void set_params(const ControllerParams& params);
  /// From any other thread: validates `params` (in the caller's thread) and hands them to the step,
  /// which applies them whole at its next start. Never blocks the step.
  /// @throws InvalidParameter (nothing is published; the step keeps its values).
  void publish_params(const ControllerParams& params);
  /// From any other thread: hands a new reference H_v^0 to the step (taken at its next start, then as
  /// set_reference()). Never blocks the step.
  void publish_reference(const Eigen::Matrix4d& H_v0);
  const ControllerParams& params() const noexcept { return params_box_.front(); }
  /// Switches the energy limit (λ) on or off from the next step on. noexcept.
  void set_energy_limit(bool on) noexcept { params_box_.front().energy_limit = on; }
  /// Switches the power limit (β) on or off from the next step on. noexcept.
  void set_power_limit(bool on) noexcept { params_box_.front().power_limit = on; }

  const RobotModel& model() const noexcept { return *model_; }
  int dof() const noexcept { return n_; }
  /// Tank energies now, J.
  const EnergyTanks& tanks() const noexcept { return tanks_; }

 private:
  void fault_step(const Eigen::Ref<const Eigen::VectorXd>& q, Fault why, Telemetry& out) noexcept;
  void apply_params() noexcept;  // derived state from params_box_.front()
  bool limit_output(Telemetry& out) noexcept;

  std::shared_ptr<const RobotModel> model_;
  int n_;
  TripleBuffer<ControllerParams> params_box_;
  TripleBuffer<Eigen::Matrix4d> reference_box_;
  SpatialSpring spring_;
  RobotData data_;
  EnergyTanks tanks_;
  Telemetry telemetry_;

  Eigen::Matrix4d reference_ = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d reference_inverse_ = Eigen::Matrix4d::Identity();
  bool has_reference_ = false;
  Fault reference_fault_ = Fault::none;
  Fault latched_ = Fault::none;

  bool has_previous_ = false;
  bool has_sent_ = false;
  Eigen::VectorXd initial_tank_energy_, sent_previous_;
  Eigen::VectorXd q_previous_, tank_torque_previous_, dq_, damping_torque_, gate_out_, momentum_;
};

}  // namespace seaic
