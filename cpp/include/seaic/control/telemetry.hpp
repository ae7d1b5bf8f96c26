// seaic: what one control step reports (status flags and the quantities of the safety layer).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "seaic/types.hpp"

namespace seaic {

/// Why a step is in its fault state. Faults marked "latched" hold until Controller::reset().
enum class Fault : std::uint8_t {
  none = 0,
  nonfinite_state,      ///< NaN or Inf in q or q̇ (latched)
  nonfinite_reference,  ///< NaN or Inf in the reference H_v^0 (latched)
  invalid_reference,    ///< the reference is not a rigid transform within reach of double precision (latched)
  wrong_size,           ///< q or q̇ does not have n entries (latched)
  model_failure,        ///< the model's computation failed (M(q) not positive definite) (latched)
  nonfinite_output,     ///< a computed quantity was not finite (latched)
  no_reference,         ///< step() before the first set_reference() (not latched)
  energy_overdraft,     ///< the tanks were overdrawn by more than overdraft_tolerance (latched)
};

/// Name of a fault, e.g. "nonfinite_state".
const char* to_string(Fault fault) noexcept;

/// Status flags of one step.
struct StepStatus {
  /// λ < 1: the spring was scaled down to respect E_max (or P_max, see spring_power_limited)
  bool energy_limit_active = false;
  bool power_limit_active = false;    ///< β > 1: the damping was scaled up to respect P_max
  bool damping_capped = false;        ///< the sampled-data bound held some damping mode below β B̄ (SampledDamping)
  bool spring_power_limited = false;  ///< even the bounded damping could not hold P_max: the spring was scaled too
  bool delivered_power_limited = false;   ///< after the tanks and output limits, joints delivering power were lowered
  bool tank_guard_active = false;         ///< a tank's foreseen draw was capped (see gate_tank)
  bool torque_limit_active = false;       ///< the output was clamped to ±torque_limit
  bool torque_rate_limit_active = false;  ///< τ_o's change was limited to torque_rate_limit·period
  bool gravity_limited = false;    ///< the torque limit is below |Ĝ(q)| on some joint: gravity compensation was cut
  bool fault = false;              ///< the step is in its fault state (see Controller)
  Fault fault_code = Fault::none;  ///< why, when fault is set
  bool contact = false;            ///< a contact is detected (ContactParams thresholds, with hysteresis)
  bool contact_reaction_active = false;  ///< the configured reaction acts (lower limits, retracted or stopped)
  /// the tip is π from the reference in rotation about an eigen-axis of G_o: the spring has no moment to turn it
  /// back (the geometric spring's far equilibrium, unstable; SpatialSpring::at_rotational_saddle). Not a fault:
  /// the step's output is what the law gives; a host that commands such a reference should route it in two moves.
  bool rotational_saddle = false;
  /// the step counts on the links only (armature_certainty 0): a period's work proved the plant lighter than the
  /// declared M_lo (ControllerParams::inertia_mismatch_tolerance). Held until reset().
  bool inertia_fallback = false;
  /// at rest for contact.payload_settle_time, |payload_error_N| > contact.payload_threshold: the payload carried is
  /// not the one declared (or something leans on the arm)
  bool payload_mismatch = false;
  bool joint_limit_active =
      false;                 ///< a joint is inside ControllerParams::joint_limit_margin of a limit: its barrier acts
  bool zone_active = false;  ///< the TCP or a listed point is inside a zone's margin: its barrier acts
  bool speed_limit_active = false;  ///< the spring was scaled (speed_scale < 1) to keep the TCP within tcp_speed_limit
  /// a protective stop is braking the arm (Controller::protective_stop), until it is at rest
  bool stopping = false;
  /// a protective stop is in force (braking, then holding: category 2 a spring at the stopped pose, category 1
  /// gravity compensation, damping and the barriers only) until Controller::resume()
  bool protective_stop = false;
  VectorXb tank_depleted;  ///< per joint: H_n ≤ ε (output fading, eq. 28)
};

/// Everything one step computed. Vectors have n entries; allocated once (Telemetry(n)), written in place.
/// Energies in J, powers in W, torques in N·m (N for prismatic joints), lengths in m, angles in rad.
/// On a fault step every field is current: what cannot be computed from the inputs is NaN.
struct Telemetry {
  Telemetry() = default;
  /// @throws std::bad_alloc only.
  explicit Telemetry(int dof);
  /// True if every vector has n entries.
  bool fits(int dof) const noexcept;

  double kinetic_energy = 0;  ///< T_k = ½ q̇ᵀ M(q) q̇ (15) (M with or without armature, see ControllerParams)
  double initial_potential_energy = 0;  ///< V_pi: spring energy with the initial co-stiffnesses (17)
  double potential_energy = 0;          ///< λ V_pi: energy in the scaled springs (spatial and posture)
  double posture_energy = 0;            ///< λ V_q: the part of it in the posture spring
  double total_energy = 0;              ///< T_k + λ V_pi (20) + barrier_energy
  double energy_scale = 1;              ///< λ ∈ [0, 1] (19, corrected; times α when spring_power_limited)
  double controller_power = 0;          ///< P_c = τ_sᵀ q̇ − q̇ᵀ B_a q̇ after scaling (21); gravity excluded
  double damping_scale = 1;             ///< β ≥ 1 (22), on the damping actually applied
  double damping_power = 0;             ///< q̇ᵀ B_a q̇ ≥ 0: the power the applied damping removes
  double damping_cap_ratio = 1;   ///< damping_power / (β q̇ᵀ B̄ q̇) ∈ (0, 1]: 1 when the bound did not act
  double delivered_power = 0;     ///< τ_oᵀ q̇: power of what was sent less gravity compensation
  double delivered_energy = 0;    ///< Σ τ_o(k−1)·Δq since reset: energy the controller put into the robot
  double total_tank_deficit = 0;  ///< Σ tank_deficit
  /// The work τ_o(k−1)ᵀΔq of the period just ended less the most it could do on the declared plant M_lo
  /// (ControllerParams::inertia_mismatch_tolerance), J: ≤ 0 on a plant at least as heavy as declared; NaN when the
  /// last step made no such foresight (after reset or a fault)
  double unforeseen_work = std::numeric_limits<double>::quiet_NaN();
  /// The observer's external force at the tip along gravity, N: the weight the plant carries beyond the declared
  /// payload (> 0: heavier, < 0: lighter; meaningful at rest). NaN when the observer is off or gravity is zero
  double payload_error_N = std::numeric_limits<double>::quiet_NaN();
  /// The joint whose work exceeded its own foresight most when the inertia fallback began, or −1
  int inertia_mismatch_joint = -1;
  /// The joint whose tank was overdrawn most (per-joint tanks) or that drew most (shared) when energy_overdraft
  /// latched, or −1
  int overdraft_joint = -1;
  double total_tank_energy = 0;  ///< the energy stored in all tanks: Σ H_n, or the shared reservoir's, J
  /// The energy rate the task draws from the tanks, averaged over params.task_energy_window (TaskEnergyRate), W
  double task_energy_rate = 0;
  double budget_remaining = 0;   ///< what is left of params.tank_budget (TankPolicy::budgeted; 0 otherwise), J
  double refill_power = 0;       ///< this step's refill from the budget over the period, W (≤ tank_refill_power)
  double position_error = 0;     ///< ‖p_t^v‖, m
  double orientation_error = 0;  ///< angle of R_t^v (axis-angle), rad ∈ [0, π]
  /// Collision estimate (ISO/TS 15066 two-body model) along the tip's velocity, or, when it is below 1e-4 m/s,
  /// along the spring's force; 0 when neither gives a direction. The arm's M is the one T_k uses.
  double tip_speed = 0;  ///< ‖J_v q̇‖ at the tip origin, m/s
  /// The barriers' stored energy (joint ranges and zones), J: part of total_energy, which E_max bounds
  double barrier_energy = 0;
  /// σ ∈ [0, 1]: the share of the spring and feedforward the TCP speed limit let through (1: it did not act)
  double speed_scale = 1;
  /// What a protective stop started now would need at most until the TCP is below params.stop_rest_speed, s and m,
  /// on any plant from M_lo to M (stop_bound; +inf when the torque limits leave no torque to brake; NaN in a fault)
  double stop_time_bound = std::numeric_limits<double>::quiet_NaN();
  double stop_distance_bound = std::numeric_limits<double>::quiet_NaN();
  double reflected_mass = 0;    ///< m_u = 1 / (uᵀ J_v M⁻¹ J_vᵀ u) along that direction, kg
  double collision_energy = 0;  ///< ½ μ v², μ = (1/m_H + 1/m_u)⁻¹ for params.body_region (μ = m_u without one), J
  double collision_force = 0;  ///< √(2 k E): the transient contact force on the region's spring, N (0: no region)
  /// When the contact in force was detected, s since reset (NaN: none yet)
  double contact_time = std::numeric_limits<double>::quiet_NaN();
  /// The momentum observer's estimate of the external wrench, [m; f] at the tip origin in tip coordinates
  /// (N·m, N; zero when the observer is off)
  Vector6d external_wrench = Vector6d::Zero();
  Vector6d spring_wrench = Vector6d::Zero();               ///< scaled W^t = [m; f] on the tip, tip coordinates
  Eigen::Matrix4d tip_pose = Eigen::Matrix4d::Identity();  ///< H_t^0
  /// H_n of every tank after this step's charge and refill, J (under TankPolicy::shared: the reservoir's H in
  /// every entry)
  Eigen::VectorXd tank_energy;
  Eigen::VectorXd tank_deficit;    ///< energy each tank delivered beyond what it held since reset, J (0 normally)
  Eigen::VectorXd damping_torque;  ///< −B_a q̇: the applied damping
  Eigen::VectorXd torque_before_tanks;  ///< τ_c = α τ_s − B_a q̇: spring plus damping, before the tanks (14 without Ĝ)
  Eigen::VectorXd gravity_torque;   ///< Ĝ(q) added to the output, each joint's within ±torque_limit (0 when off)
  Eigen::VectorXd torque;           ///< what is sent: τ_o + Ĝ(q)
  Eigen::VectorXd external_torque;  ///< the momentum observer's τ_ext estimate, N·m (zero when it is off)
  StepStatus status;
};

/// Telemetry's fields (status apart) in the order of Telemetry.as_dict() and the experiments' CSV columns:
/// f(name, member pointer, doc) for each, the doc the one line Python shows (the law is in the field's comment
/// above). The one list of them: the bindings' properties and as_dict come from it.
template <typename F>
void for_each_telemetry_field(F&& f) {
  using T = Telemetry;
  f("kinetic_energy", &T::kinetic_energy, "J: T_k = 1/2 qd^T M(q) qd (15)");
  f("initial_potential_energy", &T::initial_potential_energy, "J: V_pi, the spring energy at the initial gains (17)");
  f("potential_energy", &T::potential_energy, "J: lambda V_pi, in the scaled springs (spatial and posture)");
  f("posture_energy", &T::posture_energy, "J: lambda V_q, the posture spring's part of potential_energy");
  f("total_energy", &T::total_energy, "J: T_k + lambda V_pi (20) + barrier_energy, held to E_max");
  f("energy_scale", &T::energy_scale, "lambda in [0, 1] (19, corrected)");
  f("controller_power", &T::controller_power, "W: P_c after scaling (21), gravity excluded, held to P_max");
  f("damping_scale", &T::damping_scale, "beta >= 1 (22), on the damping applied");
  f("damping_power", &T::damping_power, "W: qd^T B_a qd, what the applied damping removes");
  f("damping_cap_ratio", &T::damping_cap_ratio, "damping_power / (beta qd^T B qd) in (0, 1]: 1 when uncapped");
  f("delivered_power", &T::delivered_power, "W: tau_o^T qd, what was sent less gravity compensation");
  f("delivered_energy", &T::delivered_energy, "J: sum of tau_o(k-1) dq since reset");
  f("total_tank_deficit", &T::total_tank_deficit, "J: the sum of tank_deficit");
  f("unforeseen_work", &T::unforeseen_work,
    "J: the last period's work beyond the most it could do on the declared plant (<= 0; NaN: none)");
  f("payload_error_N", &T::payload_error_N,
    "N: the observer's tip force along gravity, the weight carried beyond the declared payload");
  f("inertia_mismatch_joint", &T::inertia_mismatch_joint, "the joint that set off the inertia fallback, or -1");
  f("overdraft_joint", &T::overdraft_joint, "the joint overdrawn when energy_overdraft latched, or -1");
  f("total_tank_energy", &T::total_tank_energy, "J: the sum of the tanks (shared: the reservoir)");
  f("task_energy_rate", &T::task_energy_rate, "W: the energy rate the task draws, over params.task_energy_window");
  f("budget_remaining", &T::budget_remaining, "J: what is left of params.tank_budget (budgeted)");
  f("refill_power", &T::refill_power, "W: this step's refill from the budget");
  f("position_error", &T::position_error, "m: the tip's distance from the reference");
  f("orientation_error", &T::orientation_error, "rad in [0, pi]: the tip's rotation from the reference");
  f("tip_speed", &T::tip_speed, "m/s: |J_v qd| at the tip origin");
  f("reflected_mass", &T::reflected_mass, "kg, along the tip's velocity (or the spring's force)");
  f("collision_energy", &T::collision_energy, "J: 1/2 mu v^2 for params.body_region");
  f("collision_force", &T::collision_force, "N: sqrt(2 k E), the predicted transient contact force");
  f("barrier_energy", &T::barrier_energy, "J: the joint-range and zone barriers' stored energy (in total_energy)");
  f("speed_scale", &T::speed_scale, "sigma in [0, 1]: the share of the spring the speed limit passed");
  f("stop_time_bound", &T::stop_time_bound,
    "s: the most a protective stop started now needs until the TCP is below params.stop_rest_speed");
  f("stop_distance_bound", &T::stop_distance_bound, "m: the most the TCP travels in a protective stop started now");
  f("tank_energy", &T::tank_energy, "J: each tank after this step (shared: the reservoir in every entry) (n,)");
  f("tank_deficit", &T::tank_deficit, "J: what each tank delivered beyond what it held since reset (n,)");
  f("damping_torque", &T::damping_torque, "N m: -B_a qd, the applied damping (n,)");
  f("torque_before_tanks", &T::torque_before_tanks, "N m: tau_c, spring plus damping before the tanks (n,)");
  f("gravity_torque", &T::gravity_torque, "N m: G(q) added to the output, within the torque limit (n,)");
  f("torque", &T::torque, "N m: what is sent, tau_o + G(q) (n,)");
  f("spring_wrench", &T::spring_wrench, "The scaled spring's wrench [m; f] on the tip, tip coordinates (6,)");
  f("tip_pose", &T::tip_pose, "H_t^0, the tip's pose in the base frame (4, 4)");
  f("external_torque", &T::external_torque, "N m: the momentum observer's tau_ext estimate (n,)");
  f("external_wrench", &T::external_wrench,
    "The estimated external wrench [m; f] at the tip, tip coordinates, N m and N (6,)");
  f("contact_time", &T::contact_time, "s since reset when the contact in force was detected (NaN: none)");
}

/// StepStatus's flags in the order of Telemetry.as_dict() (after the fields): f(name, member pointer, doc). The one
/// list of them: the bindings' StepStatus properties and as_dict come from it.
template <typename F>
void for_each_status_flag(F&& f) {
  using S = StepStatus;
  f("energy_limit_active", &S::energy_limit_active, "lambda < 1: the spring was scaled for E_max (or P_max)");
  f("power_limit_active", &S::power_limit_active, "beta > 1: the damping was scaled up for P_max");
  f("damping_capped", &S::damping_capped, "the sampled-data bound held some damping mode below beta B");
  f("spring_power_limited", &S::spring_power_limited, "even the bounded damping could not hold P_max: spring scaled");
  f("delivered_power_limited", &S::delivered_power_limited,
    "after the tanks and output limits, joints delivering power were lowered");
  f("tank_guard_active", &S::tank_guard_active, "a tank's foreseen draw was capped");
  f("torque_limit_active", &S::torque_limit_active, "the output was clamped to +-torque_limit");
  f("torque_rate_limit_active", &S::torque_rate_limit_active, "tau_o's change was limited to torque_rate_limit");
  f("gravity_limited", &S::gravity_limited, "the torque limit is below |G(q)| on some joint: gravity was cut");
  f("fault", &S::fault, "the step is in its fault state");
  f("fault_code", &S::fault_code, "why, when fault is set");
  f("tank_depleted", &S::tank_depleted, "per joint: H_n <= epsilon (eq. 28) (n,)");
  f("contact", &S::contact, "a contact is detected (with hysteresis)");
  f("contact_reaction_active", &S::contact_reaction_active, "the configured reaction acts");
  f("rotational_saddle", &S::rotational_saddle,
    "the rotation error is pi about an eigen-axis of G_o: the spring has no moment (unstable)");
  f("inertia_fallback", &S::inertia_fallback,
    "the step counts on the links only: a period proved the plant lighter than declared (to reset)");
  f("payload_mismatch", &S::payload_mismatch,
    "at rest, the observer's force along gravity exceeds contact.payload_threshold");
  f("joint_limit_active", &S::joint_limit_active, "a joint is inside params.joint_limit_margin of a limit");
  f("zone_active", &S::zone_active, "the TCP or a listed point is inside a zone's margin");
  f("speed_limit_active", &S::speed_limit_active, "the spring was scaled to keep the TCP within tcp_speed_limit");
  f("stopping", &S::stopping, "a protective stop is braking the arm, until it is at rest");
  f("protective_stop", &S::protective_stop, "a protective stop is in force (until resume())");
}

}  // namespace seaic
