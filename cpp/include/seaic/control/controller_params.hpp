// seaic: the parameters of the safety- and energy-aware impedance controller.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "seaic/control/contact.hpp"
#include "seaic/control/energy_tanks.hpp"
#include "seaic/control/safety_functions.hpp"
#include "seaic/errors.hpp"
#include "seaic/model/robot_model.hpp"
#include "seaic/safety/iso15066.hpp"

namespace seaic {

/// Gains, limits and energy-tank settings of `Controller`. Plain data; `validate()` checks it.
/// Defaults are the paper's Section V values, except B, which has the robot's size and must be set
/// (see `paper()`).
struct ControllerParams {
  /// Translational stiffness K_t at the set point, N/m (3×3, symmetric positive definite).
  Eigen::Matrix3d K_t = 1000.0 * Eigen::Matrix3d::Identity();
  /// Rotational stiffness K_o, N·m/rad (3×3, symmetric positive definite; its co-stiffness
  /// G_o = ½ tr(K_o) I − K_o must be positive semidefinite, i.e. its eigenvalues obey the triangle inequality).
  Eigen::Matrix3d K_o = 100.0 * Eigen::Matrix3d::Identity();
  /// Coupling stiffness K_c, N/rad (3×3, symmetric; the 6×6 [[K_o, K_c], [K_cᵀ, K_t]] must be positive definite).
  Eigen::Matrix3d K_c = Eigen::Matrix3d::Zero();
  /// Initial joint damping B̄_i, N·m·s/rad (n×n, symmetric positive definite). β scales it up (eq. 23).
  Eigen::MatrixXd B;
  /// Energy limit E_max, J (> 0): kinetic plus spring energy is capped here by λ (eq. 19).
  double E_max = 1.0;
  /// Power limit P_max, W (> 0): the power of spring plus damping is capped here by β (eq. 22).
  double P_max = 2.0;
  bool energy_limit = true;          ///< scale the spring with λ
  bool power_limit = true;           ///< scale the damping with β
  bool tanks = true;                 ///< pass the torque through the energy tanks (eqs. 27-29)
  bool gravity_compensation = true;  ///< add G(q) to the output (not paid from the tanks)
  /// Initial energy of each tank, J: one value for every joint (size 1) or one per joint (size n).
  Eigen::VectorXd tank_initial_energy = Eigen::VectorXd::Constant(1, 12.0);
  /// Threshold ε, J: below it a tank is depleted and its output fades as H/ε (eq. 28). 0 < ε < initial (under
  /// TankPolicy::shared: the reservoir's threshold, below the sum of the initial energies).
  double tank_epsilon = 0.5;
  /// Upper bound of every tank, J (≥ initial energy), or none. Energy offered above it is discarded. Under
  /// TankPolicy::shared the reservoir's bound is n·tank_max_energy.
  std::optional<double> tank_max_energy;
  /// How the tanks are organised: per_joint (the paper's law 28), shared (one reservoir for the arm) or
  /// budgeted (per-joint tanks topped up from tank_budget at tank_refill_power). A change while running keeps
  /// the stored energy (to shared: the sum; from shared: split in proportion to the initial energies).
  TankPolicy tank_policy = TankPolicy::per_joint;
  /// The energy budget of a run under TankPolicy::budgeted, J (≥ 0, finite): what the tanks may be topped up
  /// with in all since reset(). A new value applies at once: the remaining budget is tank_budget less what
  /// the run has spent (never below 0). Ignored by the other policies (their telemetry shows 0 remaining).
  double tank_budget = 0.0;
  /// The largest refill power under TankPolicy::budgeted, W (0 < power ≤ P_max when budgeted; ≥ 0 otherwise):
  /// each step the tanks below their initial energy receive together at most tank_refill_power·period.
  double tank_refill_power = 0.0;
  /// The window over which Telemetry::task_energy_rate averages the energy the task draws, s (> 0). For a
  /// periodic reference, one period (or a whole number of them) gives the task's mean rate without ripple.
  double task_energy_window = 10.0;
  /// Nominal control period, s (> 0). Used only to foresee a tank's draw over the next period, so that
  /// no tank is driven below zero (the guard of docs/controller.md); the energy balance itself uses
  /// measured joint increments, not this value.
  double period = 1e-3;
  /// Per-joint limit on the torque sent, N·m (n values, > 0), or empty for none. The output (gravity
  /// compensation included) is clamped to ±torque_limit and `status.torque_limit_active` is set.
  Eigen::VectorXd torque_limit;
  /// Limit on the rate of change of the controller's torque τ_o (gravity compensation excluded), N·m/s (> 0),
  /// or none (libfranka uses 1000). Each joint's τ_o moves at most torque_rate_limit·period from the last one
  /// sent, on every step, after reset and across non-latched faults (not on a latched fault, which drops to
  /// its safe output at once); `status.torque_rate_limit_active`. It has priority over the tanks: holding a
  /// torque the tanks refused is billed to them (and an overdraft beyond overdraft_tolerance is a fault).
  std::optional<double> torque_rate_limit;
  /// The sampled-data damping bound (dimensionless, 0 < bound ≤ 2): the damping applied never exceeds a modal
  /// rate of bound/period on the model's M(q) (SampledDamping). 1 (the default) holds a mode at most at
  /// deadbeat, so the held damping torque never reverses a motion; 2 is the edge of energy removal.
  double damping_bound = 1.0;
  /// How much of the model's armature (the drives' reflected inertia, RobotModel::armature) the step may count on,
  /// 0 ≤ c ≤ 1: the sampled-data damping bound and the tank guard work on M_lo(q) = M(q) + c·diag(armature), the
  /// lightest plant the parameters declare (the links, the declared payload, c times the drives). 1 (the default):
  /// trust the model. A drive's reflected inertia is identified to tens of percent, and a joint torque loop hides
  /// part of it: a plant lighter than M_lo lets the held damping reverse and pump (docs/safety.md, "Model error").
  /// T_k, λ and the collision estimate keep the whole model's M. The fault stop never counts on the armature.
  double armature_certainty = 1.0;
  /// The largest work, J (≥ 0), the held τ_o may do in one period beyond the most it could do on the declared
  /// plant M_lo (max(0, τᵀq̇ h + ½ h² τᵀM_lo⁻¹τ) + 2δ Σ|τ|, h = tank_guard_horizon·period), besides half that
  /// foresight's own size (Controller::mismatch_scale_factor), before the step takes
  /// the plant for lighter than declared: from the next step on it counts on the links only (armature_certainty
  /// 0) until reset(), with `status.inertia_fallback`. Unmodelled forces (a hard impact, a velocity that is not
  /// the positions' derivative) also do such work: a false alarm costs only a more cautious damping bound. The
  /// default, a micro-joule, catches a pumping mode in its first periods (its energy grows by (bΔt/m − 1)² a period);
  /// a host whose velocities are noisy (σ_v, rad/s) needs about B·σ_v²·period more.
  double inertia_mismatch_tolerance = 1e-6;
  /// Largest total tank deficit tolerated, J (≥ 0): a tank overdrawn by more (the energy one period actually
  /// drew exceeded what it held) latches the `energy_overdraft` fault.
  double overdraft_tolerance = 1e-9;
  /// The largest error of a measured joint position, rad (0 ≤ δ ≤ 1): the tank guard's margin for measurement noise.
  /// The tanks are billed τ_o·Δq on measured positions, and a Δq that is mostly noise overdraws an emptied tank that
  /// the noise-free guard would let pass a torque (a 10⁴-episode campaign found it at σ ≈ 1 mrad). With δ > 0 the
  /// guard foresees |τ_o|·2δ more per joint (gate_tank), so an empty tank passes no torque whatever the noise
  /// within δ. 0 (the default): the paper's guard. For Gaussian noise of SD σ, 5σ leaves about 1e-12 per step.
  double position_noise = 0.0;
  /// The largest error of a measured joint velocity, rad/s (0 ≤ σ ≤ 1000): the inertia check's margin for it. The
  /// foresight of stage 8 takes the measured q̇ for the period's mean velocity; with σ > 0 it adds h Σ|τ_n|·σ, so
  /// that velocity noise alone does not start the inertia fallback. 0 (the default): exact velocities. For Gaussian
  /// noise of SD σ_v, 5σ_v.
  double velocity_noise = 0.0;
  /// Posture (joint-space) stiffness K_q, N·m/rad (n×n, symmetric positive semidefinite), or empty for none: a
  /// spring V_q = ½ (q − q_rest)ᵀ K_q (q − q_rest) that is part of V_pi and scaled by λ with the spatial spring,
  /// so that E_tot ≤ E_max stays exact; its torque −λ K_q (q − q_rest) is part of τ_c and paid from the tanks.
  /// On a redundant arm it holds the null space (the elbow) that the spatial spring leaves free.
  Eigen::MatrixXd K_q;
  /// The posture's rest configuration, rad (n values), or empty: the q given to Controller::reset().
  Eigen::VectorXd q_rest;
  /// A payload at the tip beyond the model's (mass, CoM and inertia in the tip frame): in M(q), G(q) and T_k from
  /// the step that takes these parameters (set_params/publish_params: the same lock-free path).
  Payload payload;
  /// Whether T_k includes the model's armature: ½ q̇ᵀ (M + diag(armature)) q̇ (true) or the links only,
  /// ½ q̇ᵀ M q̇, as in the paper (false). The damping bound always uses M + diag(armature).
  bool kinetic_energy_includes_armature = true;
  /// The body region a collision would meet (ISO/TS 15066; iso15066::region("chest")), or empty: what the
  /// step's collision telemetry is computed for (reduced mass μ with m_H, contact force with k). Empty: the
  /// robot alone (μ = m_R, an upper bound of any region's) and no contact force.
  iso15066::BodyRegion body_region;
  /// Contact awareness: the external-torque observer, detection thresholds and the reaction (ContactParams).
  ContactParams contact;
  /// A wrench feedforward W_ff = [m; f] at the tip origin in tip coordinates (N·m, N), added to the spring's:
  /// τ_ff = Jᵀ [R_t^0 f; R_t^0 m]. It is not a potential: its power is paid from the tanks, counts in P_c and is
  /// limited with the rest (β, α, the delivered-power guard); λ's energy bound holds for the spring part.
  Vector6d wrench_feedforward = Vector6d::Zero();

  /// Joint ranges (docs/safety.md, "Safety functions"): the width of a barrier inside each finite limit of the model
  /// (RobotModel::lower_limits/upper_limits), rad or m; 0 (the default): off. Inside it the potential ½ k p² (p: how
  /// far into the margin; k = joint_barrier_stiffness: at least barrier_capacity·E_max at the margin's inner edge,
  /// and half the joint's torque limit there against a push) pushes the joint back, damped while it moves toward the
  /// limit (joint_limit_barrier). Its energy is part of what E_max bounds (λ scales the spring, never the barrier), so
  /// with T_k + V ≤ E_max a joint enters at most margin/√2; it is billed to the tanks like every torque but is not
  /// faded by a depleted tank (the guard still keeps an empty tank from paying its push out of the margin); it never
  /// pushes a joint outward. Requires a range wider than 2·margin on every joint with finite limits and, with torque
  /// limits, the barrier's peak torque 2√2·E_max/margin within each joint's limit (Controller checks both against the
  /// model).
  double joint_limit_margin = 0.0;
  /// Zones the TCP (or the tip-frame points each lists) and the link frames each lists must stay in (Zone::half_space,
  /// Zone::box; base coordinates), each with a barrier of its own margin, the same energy rules as the joint ranges'
  /// (zone_barrier, zone_point_barrier). Empty: none.
  std::vector<Zone> zones;
  /// TCP speed limit, m/s (> 0), or none (ISO 10218-1's reduced speed for collaboration is 0.25 m/s): each step the
  /// spring, the posture spring and the feedforward are scaled by the largest σ ∈ [0, 1] that keeps the TCP speed
  /// foreseen a period ahead (the damping, the barriers and σ·τ_s on M_lo) within it (speed_scale); damping is never
  /// reduced for it. `status.speed_limit_active`, Telemetry::speed_scale.
  std::optional<double> tcp_speed_limit;
  /// The TCP speed below which a protective stop counts the arm at rest, m/s (> 0): Controller::protective_stop
  /// ends its braking once ½ q̇ᵀMq̇ guarantees a TCP speed below it on any plant from M_lo to M.
  double stop_rest_speed = 1e-3;

  /// The paper's Section V parameters for an n-joint arm: K_t = 1000 I, K_o = 100 I, K_c = 0,
  /// B = 50 I, E_max = 1 J, P_max = 2 W, tanks at 12 J.
  /// @throws InvalidParameter("dof") if dof < 1.
  static ControllerParams paper(int dof);

  /// Checks every field for a robot with `dof` joints.
  /// @throws InvalidParameter naming the field (K_t, K_o, K_c, B, E_max, P_max, tank_initial_energy,
  ///         tank_epsilon, tank_max_energy, tank_budget,
  ///         tank_refill_power, task_energy_window, period, torque_limit, torque_rate_limit, damping_bound,
  ///         overdraft_tolerance, position_noise, K_q, q_rest, payload, joint_limit_margin, zones[i].*,
  ///         tcp_speed_limit, stop_rest_speed, and the body region's field) and what is wrong; "dof" if dof < 1.
  void validate(int dof) const;
  /// validate(model.dof()) and what needs the model: joint_limit_margin against its joint ranges and torque limits,
  /// the zones' frames against its links.
  /// @throws InvalidParameter("joint_limit_margin") naming the joint and the least margin that would do;
  ///         ("zones[i].frames") naming a link the model does not have (or its base) and listing those it has.
  void validate(const RobotModel& model) const;

  /// Initial tank energies for `dof` joints (the single value repeated, or the vector as given), written
  /// into `out` (size dof; no allocation). Precondition: validate(dof) passed.
  void initial_tank_energies(Eigen::Ref<Eigen::VectorXd> out) const noexcept;
};

/// The fields of ControllerParams that are plain numbers, flags, vectors and matrices (and tank_policy), in
/// declaration order: f(name, member) for each, `Params` being ControllerParams or const ControllerParams. The one
/// list of them for a reader or writer by name (seaic-fri-host's --params FILE.json). Not in it, because they are
/// structures of their own: payload, body_region, contact, zones.
template <typename Params, typename F>
void for_each_plain_params_field(Params& p, F&& f) {
  f("K_t", p.K_t);
  f("K_o", p.K_o);
  f("K_c", p.K_c);
  f("B", p.B);
  f("E_max", p.E_max);
  f("P_max", p.P_max);
  f("energy_limit", p.energy_limit);
  f("power_limit", p.power_limit);
  f("tanks", p.tanks);
  f("gravity_compensation", p.gravity_compensation);
  f("tank_initial_energy", p.tank_initial_energy);
  f("tank_epsilon", p.tank_epsilon);
  f("tank_max_energy", p.tank_max_energy);
  f("tank_policy", p.tank_policy);
  f("tank_budget", p.tank_budget);
  f("tank_refill_power", p.tank_refill_power);
  f("task_energy_window", p.task_energy_window);
  f("period", p.period);
  f("torque_limit", p.torque_limit);
  f("torque_rate_limit", p.torque_rate_limit);
  f("damping_bound", p.damping_bound);
  f("armature_certainty", p.armature_certainty);
  f("inertia_mismatch_tolerance", p.inertia_mismatch_tolerance);
  f("overdraft_tolerance", p.overdraft_tolerance);
  f("position_noise", p.position_noise);
  f("velocity_noise", p.velocity_noise);
  f("K_q", p.K_q);
  f("q_rest", p.q_rest);
  f("kinetic_energy_includes_armature", p.kinetic_energy_includes_armature);
  f("wrench_feedforward", p.wrench_feedforward);
  f("joint_limit_margin", p.joint_limit_margin);
  f("tcp_speed_limit", p.tcp_speed_limit);
  f("stop_rest_speed", p.stop_rest_speed);
}

}  // namespace seaic
