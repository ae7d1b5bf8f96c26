// seaic: the closed-loop episode runner for safety evidence at scale (seaic.campaign).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "seaic/control/controller_params.hpp"
#include "seaic/model/robot_model.hpp"

namespace seaic {

/// A force at the tip origin over a time window (base frame): an external push on the arm.
struct Push {
  double start = 0;                                 ///< s
  double end = 0;                                   ///< s (> start)
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< N, base frame
};

/// One closed-loop episode, as plain data. The plant is the model's own dynamics (ExactPlant: M(q) with the
/// armature, C(q, q̇)q̇, G(q), optional friction) integrated with `substeps` semi-implicit Euler steps per period;
/// the controller runs at params.period with the reference schedule; the independent EnergyMonitor watches
/// every period with what the controller measured (a safety PLC on the same encoders: measurement noise does
/// not break the controller's guarantees, which hold for the state it was given) and the torque the drive
/// sends. SI units.
struct EpisodeSpec {
  ControllerParams params;
  Eigen::VectorXd q0, qd0;  ///< start (n); qd0 empty: at rest
  double duration = 10.0;   ///< s
  int substeps = 4;         ///< plant steps per period (≥ 1)
  /// The reference: H_v^0 = reference_poses[i] from reference_times[i] on (times increasing, the first 0 or
  /// none: the start pose), plus a sinusoid of `sway_amplitude` (m, base frame vector) and `sway_period` (s).
  std::vector<double> reference_times;
  std::vector<Eigen::Matrix4d> reference_poses;
  Eigen::Vector3d sway_amplitude = Eigen::Vector3d::Zero();
  double sway_period = 4.0;
  std::vector<Push> pushes;
  double noise_q = 0, noise_qd = 0;  ///< SD of the measurement noise, rad and rad/s
  double drop_probability = 0;       ///< a period whose step is skipped (the drive holds the last torque)
  double jitter = 0;                 ///< the plant's period is period·(1 + U(−jitter, jitter)) (0 ≤ jitter < 1)
  Eigen::VectorXd coulomb, viscous;  ///< plant friction, N·m and N·m·s/rad (empty, 1 or n values)
  bool gravity = true;               ///< the plant has gravity (off: the host compensates it, as the controller)
  std::uint64_t noise_seed = 1;      ///< the episode's random stream (noise, drops, jitter)
  /// A protective stop (Controller::protective_stop) requested at `stop_time` (s; NaN: none) in `stop_category` (1
  /// or 2), resumed at `resume_time` (s, after stop_time; NaN: never).
  double stop_time = std::numeric_limits<double>::quiet_NaN();
  int stop_category = 2;
  double resume_time = std::numeric_limits<double>::quiet_NaN();
  /// Test only: a broken drive that adds a torque along q̇ delivering this much power, W (0 in every real spec),
  /// so that a campaign can be shown to find a violation.
  double fault_power = 0.0;
  /// Run the independent EnergyMonitor (its own KDL code path) on every period; off, the invariants are checked
  /// on the controller's own record (faster; the tank balance is checked either way).
  bool monitor = true;
  /// Model error: the payload the plant carries (none: the one params declare).
  std::optional<Payload> plant_payload;
  /// The plant's gravity equals the model's (its links' masses and its payload are the declared ones): the plant's
  /// energy after a fault is then checked against the stop's promise (see run_episode).
  bool plant_gravity_exact = true;
  /// The plant is at least as heavy as the controller declares (links ≥ the model's, drives ≥ armature_certainty
  /// × the model's, payload ≥ the declared): the inertia fallback and an overdraft are then not expected.
  bool plant_within_declared = true;
  /// M_plant(q) ≤ M_model(q) for every q (links, drives and payload each no heavier, by a factor ≤ 1): the plant's
  /// kinetic energy is then at most the model's T_k, which the energy limit holds (checked against 1.02·E_max).
  bool plant_not_heavier = true;

  /// @throws InvalidParameter naming the field.
  void validate(int dof) const;
};

/// EpisodeSpec's fields but `params` (given apart), by the names seaic.campaign's spec dict uses, in declaration
/// order: f(name, member) for each. The one list of them: the bindings' spec dict (every key checked against it)
/// and seaic.campaign's runner keys come from it.
template <typename Spec, typename F>
void for_each_spec_field(Spec& s, F&& f) {
  f("q0", s.q0);
  f("qd0", s.qd0);
  f("duration", s.duration);
  f("substeps", s.substeps);
  f("reference_times", s.reference_times);
  f("reference_poses", s.reference_poses);
  f("sway_amplitude", s.sway_amplitude);
  f("sway_period", s.sway_period);
  f("pushes", s.pushes);
  f("noise_q", s.noise_q);
  f("noise_qd", s.noise_qd);
  f("drop_probability", s.drop_probability);
  f("jitter", s.jitter);
  f("coulomb", s.coulomb);
  f("viscous", s.viscous);
  f("gravity", s.gravity);
  f("noise_seed", s.noise_seed);
  f("stop_time", s.stop_time);
  f("stop_category", s.stop_category);
  f("resume_time", s.resume_time);
  f("fault_power", s.fault_power);
  f("monitor", s.monitor);
  f("plant_payload", s.plant_payload);
  f("plant_gravity_exact", s.plant_gravity_exact);
  f("plant_within_declared", s.plant_within_declared);
  f("plant_not_heavier", s.plant_not_heavier);
}

/// What an episode measured. Maxima are over every period; "over" values are relative (≤ 0: within).
struct EpisodeResult {
  std::int64_t steps = 0;
  double energy_over = -1;    ///< max (E_tot − E_max)/E_max while T < E_max (energy limit on), monitor's
  double power_over = -1;     ///< max (τ_oᵀq̇ − P_max)/P_max (power limit on), monitor's
  double injected_above = 0;  ///< max τ_oᵀq̇ while T ≥ E_max, W (≤ 0: none)
  /// max power above what the limits allow (τ_oᵀq̇ − P_max, or τ_oᵀq̇ while T ≥ E_max), W, over the steps where the
  /// torque-rate limit held the output: the rate limit has priority, so P_max and the energy limit's no-power rule
  /// hold on every other step (the two maxima above), not on these (≤ 0: none exceeded)
  double rate_held_excess = 0;
  double lowest_tank = 0;          ///< J
  double balance_error = 0;        ///< max of invariants::tank_balance_error over the steps, J
  double deficit = 0;              ///< J: > 0 only when a period outlasts the tank guard's horizon (a dropped cycle)
  std::int64_t faults = 0;         ///< steps in a fault state
  std::int64_t contact_steps = 0;  ///< steps with status.contact
  std::int64_t monitor_violations = 0;  ///< the monitor's power + tank counts (its energy count includes pushes)
  double max_kinetic_energy = 0;        ///< the plant's, J
  double mean_position_error = 0, max_position_error = 0;  ///< m
  double max_plant_kinetic_energy = 0;  ///< ½ q̇ᵀ M_plant q̇ on the plant's own state and inertia, J
  /// The work the controller's torque τ_o did on the plant after its first latched fault (the stop), J: true
  /// increments, not the measured ones (≤ 0: the stop only removed energy)
  double stop_work = 0;
  /// max over the steps after the first latched fault of the plant's kinetic energy less its value at the fault, J
  /// (−1: no fault)
  double kinetic_rise_after_fault = -1;
  /// the plant's kinetic energy 2 s after the first latched fault, J (−1: no fault, or the episode ended sooner)
  double kinetic_2s_after_fault = -1;
  double inertia_fallback_time = -1;  ///< s: when the controller's inertia fallback began (−1: never)
  /// The safety functions on the plant's own state, until the first fault (NaN: the function is off):
  /// max over steps of how far a joint was past its URDF limit, rad (< 0: how close it came)
  double joint_limit_excess = std::numeric_limits<double>::quiet_NaN();
  /// max over steps, zones, points and faces of how far a point was beyond the boundary, m (< 0: inside)
  double zone_excess = std::numeric_limits<double>::quiet_NaN();
  /// max over steps of the TCP speed less tcp_speed_limit, m/s, from the first step within the limit on
  double speed_excess = std::numeric_limits<double>::quiet_NaN();
  /// The protective stop (NaN: none, or not reached): the bounds reported on the last step before it began (a stop
  /// started then: Telemetry::stop_time_bound, stop_distance_bound), s and m; the time from that step until the
  /// plant's TCP speed first fell below params.stop_rest_speed, s, and the TCP's path until then, m
  double stop_time_bound = std::numeric_limits<double>::quiet_NaN();
  double stop_distance_bound = std::numeric_limits<double>::quiet_NaN();
  double stop_time_to_rest = std::numeric_limits<double>::quiet_NaN();
  double stop_distance = std::numeric_limits<double>::quiet_NaN();
  /// The stop was held to its bounds: the plant within the declared range with exact gravity, exact measurements,
  /// nominal periods, and neither a push, a barrier, gravity cut by a torque limit nor a fault while it braked
  bool stop_judged = false;
  std::string first_fault;           ///< the first latched fault's name (to_string(Fault)), "" if none
  double first_fault_time = -1;      ///< s (−1: none)
  bool violated = false;             ///< any invariant broken (see what)
  double first_violation_time = -1;  ///< s
  std::string what;                  ///< the first broken invariant, "" if none
};

/// How a result field is reported in the result row.
enum class Reported : std::uint8_t {
  as_is,        ///< the value
  none_if_nan,  ///< NaN (the function was off, or not reached) is reported as no value (None, an empty cell)
};

/// EpisodeResult's fields as the result row names them (seaic.campaign.COLUMNS; the units are in the names), in the
/// row's order: f(name, value, reported) for each (value: std::int64_t, double, bool or std::string). The one list
/// of them: the bindings' result dict and the campaign's CSV columns come from it.
template <typename Result, typename F>
void for_each_result_field(Result& r, F&& f) {
  f("steps", r.steps, Reported::as_is);
  f("energy_over", r.energy_over, Reported::as_is);
  f("power_over", r.power_over, Reported::as_is);
  f("injected_above_W", r.injected_above, Reported::as_is);
  f("rate_held_excess_W", r.rate_held_excess, Reported::as_is);
  f("lowest_tank_J", r.lowest_tank, Reported::as_is);
  f("balance_error_J", r.balance_error, Reported::as_is);
  f("deficit_J", r.deficit, Reported::as_is);
  f("faults", r.faults, Reported::as_is);
  f("contact_steps", r.contact_steps, Reported::as_is);
  f("monitor_violations", r.monitor_violations, Reported::as_is);
  f("max_kinetic_energy_J", r.max_kinetic_energy, Reported::as_is);
  f("mean_position_error_m", r.mean_position_error, Reported::as_is);
  f("max_position_error_m", r.max_position_error, Reported::as_is);
  f("max_plant_kinetic_energy_J", r.max_plant_kinetic_energy, Reported::as_is);
  f("stop_work_J", r.stop_work, Reported::as_is);
  f("kinetic_rise_after_fault_J", r.kinetic_rise_after_fault, Reported::as_is);
  f("kinetic_2s_after_fault_J", r.kinetic_2s_after_fault, Reported::as_is);
  f("inertia_fallback_s", r.inertia_fallback_time, Reported::as_is);
  f("joint_limit_excess_rad", r.joint_limit_excess, Reported::none_if_nan);
  f("zone_excess_m", r.zone_excess, Reported::none_if_nan);
  f("speed_excess_m_per_s", r.speed_excess, Reported::none_if_nan);
  f("stop_time_bound_s", r.stop_time_bound, Reported::none_if_nan);
  f("stop_distance_bound_m", r.stop_distance_bound, Reported::none_if_nan);
  f("stop_time_to_rest_s", r.stop_time_to_rest, Reported::none_if_nan);
  f("stop_distance_m", r.stop_distance, Reported::none_if_nan);
  f("stop_judged", r.stop_judged, Reported::as_is);
  f("first_fault", r.first_fault, Reported::as_is);
  f("first_fault_s", r.first_fault_time, Reported::as_is);
  f("violated", r.violated, Reported::as_is);
  f("first_violation_s", r.first_violation_time, Reported::as_is);
  f("what", r.what, Reported::as_is);
}

/// Runs one episode on `model`. Checked at every controller step (the first broken one is EpisodeResult::what):
/// E_tot ≤ E_max while T < E_max and no power delivered while T ≥ E_max (energy limit on); τ_oᵀq̇ ≤ P_max (power
/// limit on), both on every step the torque-rate limit did not hold (rate_held_excess); λ at its closed form (E_tot =
/// E_max whenever the energy limit alone scales the spring); the tanks' balance from the telemetry's stored energy and
/// deficit to 1e-9 J; every tank ≥ 0; a deficit only within overdraft_tolerance, and the energy_overdraft stop beyond
/// it only after a dropped, stretched or rate-held period; |τ| ≤ torque_limit and |Δτ_o| ≤ torque_rate_limit·period
/// when set; the independent monitor's delivered-energy ledger equal to the controller's; its power and tank counts
/// zero; a finite torque. Model error (`plant`: another model of the same chain, e.g. other link masses and
/// armature): the controller's stop never does more than 0.05 J of work on the plant after its first latched
/// fault (stop_work); where the plant's gravity is exact and no push acts after the fault, the plant's kinetic
/// energy never rises more than 0.05 J above its value at the fault and is below 1e-3 J 2 s later; where the plant
/// is within the declared range and no push acts, its kinetic energy stays ≤ 1.02·E_max when it is not heavier
/// than the model. An energy_overdraft stop is also the documented response on a plant lighter than declared.
/// The safety functions, on the plant's true state until the first fault, on steps whose torque neither the tanks'
/// guard nor the torque limit cut (both have priority over the barriers): no joint past its URDF limit (pushes
/// included); where no push acts in the episode, no point more than 5 mm beyond a zone and, where the velocities are
/// exact and no torque rate limit holds the torque, the TCP speed within tcp_speed_limit + 5 mm/s once it has been
/// within it (each on a plant within the declared range whose gravity the model knows). A protective stop
/// (stop_time): no power delivered while it brakes (τ_oᵀq̇ ≤ 0, on steps the torque rate limit did not hold); where
/// judged (EpisodeResult::stop_judged), the plant's TCP below stop_rest_speed no later and no farther than the bounds
/// reported on the step before it began.
/// @throws InvalidParameter if the spec is invalid or `plant` has another number of joints (nothing is run).
EpisodeResult run_episode(const RobotModel& model, const EpisodeSpec& spec);
EpisodeResult run_episode(const RobotModel& model, const EpisodeSpec& spec, const RobotModel& plant);

/// An episode's steps, for a viewer (seaic campaign --replay ID --rerun FILE.rrd): one row per period, in time order.
/// Joint vectors and the reference pose are stored row after row (n values, 16 values column-major).
struct EpisodeTrace {
  int dof = 0;
  std::vector<double> time;       ///< s
  std::vector<double> q, qd;      ///< the plant's true state, rad, rad/s (n per row)
  std::vector<double> torque;     ///< N·m, what the drive applied (held on a dropped period) (n per row)
  std::vector<double> reference;  ///< H_v^0, column-major (16 per row)
  std::vector<double> tip_force;  ///< N, base frame: the spec's pushes at the tip (3 per row)
  std::vector<double> total_energy, kinetic_energy, potential_energy, controller_power, delivered_power, energy_scale,
      damping_scale, total_tank_energy, total_tank_deficit, position_error;
  std::vector<double> tank_energy;  ///< J (n per row)
  std::vector<std::uint8_t> fault, dropped, contact, protective_stop, energy_limit_active, power_limit_active;
};

/// run_episode, with every period written to `trace` (cleared first). Not for a campaign's throughput: the trace
/// grows with the episode. @throws InvalidParameter as run_episode.
EpisodeResult run_episode(const RobotModel& model, const EpisodeSpec& spec, const RobotModel& plant,
                          EpisodeTrace& trace);

}  // namespace seaic
