// seaic: what one control step reports (status flags and the quantities of the safety layer).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "seaic/spatial_spring.hpp"

namespace seaic {

/// Why a step is in its fault state. Faults marked "latched" hold until Controller::reset().
enum class Fault : std::uint8_t {
  none = 0,
  nonfinite_state,      ///< NaN or Inf in q or q̇ (latched)
  nonfinite_reference,  ///< NaN or Inf in the reference H_v^0 (latched)
  invalid_reference,    ///< the reference is not a rigid transform (rotation part not orthonormal, det ≠ 1, last row ≠ [0 0 0 1]) (latched)
  wrong_size,           ///< q or q̇ does not have n entries (latched)
  model_failure,        ///< KDL reported an error (latched)
  nonfinite_output,     ///< a computed quantity was not finite (latched)
  no_reference,         ///< step() before the first set_reference() (not latched)
};

/// Name of a fault, e.g. "nonfinite_state".
const char* to_string(Fault fault) noexcept;

/// Status flags of one step.
struct StepStatus {
  bool energy_limit_active = false;  ///< λ < 1: the spring was scaled down to respect E_max
  bool power_limit_active = false;   ///< β > 1: the damping was scaled up to respect P_max
  bool tank_guard_active = false;    ///< a tank's foreseen draw was capped (see EnergyTanks)
  bool torque_limit_active = false;       ///< the output was clamped to ±torque_limit
  bool torque_rate_limit_active = false;  ///< the output's change was limited to torque_rate_limit·period
  bool fault = false;                ///< the step is in its fault state: the torque is G(q) if finite, else 0
  Fault fault_code = Fault::none;    ///< why, when fault is set
  Eigen::Array<bool, Eigen::Dynamic, 1> tank_depleted;  ///< per joint: H_n ≤ ε (output fading, eq. 28)
};

/// Everything one step computed. Vectors have n entries; allocated once (Telemetry(n)), written in place.
/// Energies in J, powers in W, torques in N·m (N for prismatic joints), lengths in m, angles in rad.
struct Telemetry {
  Telemetry() = default;
  /// @throws std::bad_alloc only.
  explicit Telemetry(int dof);

  double kinetic_energy = 0;            ///< T_k = ½ q̇ᵀ M(q) q̇ (15)
  double initial_potential_energy = 0;  ///< V_pi: spring energy with the initial co-stiffnesses (17)
  double potential_energy = 0;          ///< λ V_pi: energy in the scaled spring
  double total_energy = 0;              ///< T_k + λ V_pi (20)
  double energy_scale = 1;              ///< λ ∈ [0, 1] (19, corrected)
  double controller_power = 0;          ///< P_c = (Jᵀ W^0)ᵀ q̇ − β q̇ᵀ B̄_i q̇ after scaling (21); gravity excluded
  double damping_scale = 1;             ///< β ≥ 1 (22)
  double delivered_power = 0;           ///< τ_oᵀ q̇: power of what the tanks let through (gravity excluded)
  double position_error = 0;            ///< ‖p_t^v‖, m
  double orientation_error = 0;         ///< angle of R_t^v (axis-angle), rad ∈ [0, π]
  Vector6d spring_wrench = Vector6d::Zero();          ///< scaled W^t = [m; f] on the tip, tip coordinates
  Eigen::Matrix4d tip_pose = Eigen::Matrix4d::Identity();  ///< H_t^0
  Eigen::VectorXd tank_energy;          ///< H_n of every tank after this step's charge, J
  Eigen::VectorXd torque_before_tanks;  ///< τ_c = Jᵀ W^0 − β B̄_i q̇: spring plus damping, before the tanks (14 without Ĝ)
  Eigen::VectorXd gravity_torque;       ///< Ĝ(q) added to the output (zero when gravity compensation is off)
  Eigen::VectorXd torque;               ///< what is sent: τ_o + Ĝ(q)
  StepStatus status;
};

}  // namespace seaic
