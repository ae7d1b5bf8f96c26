// seaic: an independent energy monitor, the second layer that industrial cobots have.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>

#include "seaic/model/kdl_dynamics.hpp"
#include "seaic/model/robot_model.hpp"
#include "seaic/tank_policy.hpp"

namespace seaic {

/// What the monitor is told: the limits a safety PLC would be configured with. SI units. The monitor knows no
/// controller type: monitor_config(ControllerParams) (control/monitor_config.hpp) builds the one that matches a
/// controller.
struct MonitorConfig {
  double E_max = 1.0;                ///< J (> 0)
  double P_max = 2.0;                ///< W (> 0)
  bool energy_limit = true;          ///< check the energy (the controller's energy limit is on)
  bool power_limit = true;           ///< check the delivered power (the controller's power limit is on)
  bool tanks = true;                 ///< check the tank ledger
  bool gravity_compensation = true;  ///< the torque sent includes Ĝ(q): the monitor subtracts its own Ĝ
  /// N·m per joint (size n), or empty: the drives' limits. The gravity compensation the monitor subtracts is then its
  /// own Ĝ within ±torque_limit (what a drive can send; as ControllerParams::torque_limit).
  Eigen::VectorXd torque_limit;
  bool kinetic_energy_includes_armature = true;  ///< as ControllerParams::kinetic_energy_includes_armature
  Eigen::VectorXd tank_initial_energy = Eigen::VectorXd::Constant(1, 12.0);  ///< J, one value or n
  std::optional<double> tank_max_energy;                                     ///< J, or none
  TankPolicy tank_policy = TankPolicy::per_joint;  ///< as ControllerParams::tank_policy: what the ledger is
  double tank_budget = 0.0;                        ///< J (≥ 0): the budget a budgeted controller may refill from
  double energy_tolerance = 1e-6;                  ///< relative: an energy above E_max (1 + this) is a violation
  double power_tolerance = 1e-6;                   ///< relative: a power above P_max (1 + this) is a violation
  double tank_tolerance = 1e-9;                    ///< J: a ledger below −this is a violation
  /// A payload at the tip beyond the model's (as ControllerParams::payload; update with set_payload()).
  Payload payload;

  /// @throws InvalidParameter naming the field.
  void validate(int dof) const;
};

/// One kind of violation over a run.
struct ViolationRecord {
  std::int64_t count = 0;        ///< samples in violation
  std::int64_t first_step = -1;  ///< sample index of the first (−1: none)
  double first_time = 0;         ///< its time, s
  double worst_excess = 0;       ///< largest amount over the limit (J, W or J)
  double worst_time = 0;         ///< when, s
};

/// What the monitor saw since reset().
struct MonitorReport {
  std::int64_t steps = 0;
  ViolationRecord energy;  ///< T_arm + V_reported > E_max (energy limit armed)
  ViolationRecord power;   ///< (τ − Ĝ)ᵀ q̇ > P_max (power limit armed)
  ViolationRecord tank;    ///< a joint (shared: the arm) delivered more than its tank's initial energy plus what was
                           ///< returned to it (budgeted: plus the whole budget, over all joints)
  double max_kinetic_energy = 0;   ///< J
  double max_total_energy = 0;     ///< T_arm + V_reported, J
  double max_delivered_power = 0;  ///< W
  double min_tank_ledger = 0;      ///< lowest ledger entry, J
  double delivered_energy = 0;     ///< Σ τ_o·Δq over all joints, J
  bool ok() const noexcept { return energy.count == 0 && power.count == 0 && tank.count == 0; }
};

/// An independent energy monitor: it sees only what a safety PLC would see — the measured q, q̇, the torque
/// actually sent, the model, E_max, P_max and the tanks' initial energy — and none of the controller's
/// internals except the spring energy it reports (the monitor cannot know the reference). It computes with
/// its own code path (KDL's segment poses, twists and inertias through KdlDynamics::compute_energy_terms, not
/// RobotData's one pass) and counts each violation with its time:
///   - energy: T_arm + V ≥ E_max (1 + energy_tolerance), T_arm = ½ q̇ᵀ M q̇ summed link by link;
///   - power: τ_oᵀ q̇ > P_max (1 + power_tolerance), τ_o = τ − Ĝ(q) with the monitor's own Ĝ;
///   - tank: per joint, the ledger L_n = H_n(0) − Σ τ_o,n(k−1)·Δq_n (capped at tank_max_energy like a tank)
///     below −tank_tolerance: energy delivered beyond the initial energy plus what was returned. Under
///     TankPolicy::shared one ledger for the arm, L = Σ H_n(0) − Σ τ_o(k−1)ᵀΔq (capped at n·tank_max_energy;
///     tank_ledger() shows it in every entry); under budgeted, Σ_n L_n + tank_budget below −tank_tolerance (the
///     refills are the controller's, which the monitor does not see: the per-joint ledgers may go negative by
///     what the budget paid, never the sum by more than the budget).
/// update() is noexcept and allocation-free.
class EnergyMonitor {
 public:
  /// @throws InvalidParameter if the configuration is invalid or `model` is null.
  EnergyMonitor(std::shared_ptr<const RobotModel> model, const MonitorConfig& config);
  EnergyMonitor(const RobotModel& model, const MonitorConfig& config);

  /// Starts a run at q: the ledger to the tanks' initial energy, the report cleared. noexcept.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// A payload at the tip beyond the model's, from now on. @throws InvalidParameter("payload").
  void set_payload(const Payload& payload);
  /// Arms or disarms the energy and power checks (the controller's limits switched). noexcept.
  void arm(bool energy_limit, bool power_limit) noexcept;
  /// The next update()'s torque is the drive's held command (no new setpoint arrived: a dropped cycle). The drive
  /// holds what it was sent, gravity compensation included, so the monitor keeps billing the τ_o it computed
  /// when that torque was sent, instead of the torque less its Ĝ at the new q. noexcept.
  void mark_held() noexcept { held_ = true; }
  /// One sample at time t (s): the measured q, q̇, the torque sent at this sample (held until the next) and
  /// the spring energy the controller reports (Telemetry::potential_energy).
  /// @return true if this sample violates nothing. Non-finite or wrong-size input counts as a violation of
  /// every armed check.
  bool update(double t, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
              const Eigen::Ref<const Eigen::VectorXd>& torque, double spring_energy) noexcept;

  const MonitorReport& report() const noexcept { return report_; }
  const MonitorConfig& config() const noexcept { return config_; }
  /// The ledger per joint now, J.
  const Eigen::VectorXd& tank_ledger() const noexcept { return ledger_; }
  /// The last sample's kinetic energy, total energy and delivered power.
  double kinetic_energy() const noexcept { return kinetic_energy_; }
  double total_energy() const noexcept { return total_energy_; }
  double delivered_power() const noexcept { return delivered_power_; }

 private:
  // update()'s stages: the input checked (a bad sample counts against every armed check), the ledger billed for
  // the period just ended, the energy checked, the power checked.
  bool accept(double t, const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
              const Eigen::Ref<const Eigen::VectorXd>& torque, double spring_energy) noexcept;
  void bill_ledger(double t, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  void check_energy(double t, const Eigen::Ref<const Eigen::VectorXd>& qd, double spring_energy) noexcept;
  void check_power(double t, const Eigen::Ref<const Eigen::VectorXd>& qd,
                   const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept;
  void count(ViolationRecord& r, double t, double excess) noexcept;
  void reset_ledger() noexcept;

  std::shared_ptr<const RobotModel> model_;
  MonitorConfig config_;
  KdlDynamics kdl_;
  MonitorReport report_;
  Eigen::VectorXd ledger_, q_previous_, output_previous_, output_, initial_;
  bool has_previous_ = false;
  bool held_ = false;
  double kinetic_energy_ = 0, total_energy_ = 0, delivered_power_ = 0;
};

}  // namespace seaic
