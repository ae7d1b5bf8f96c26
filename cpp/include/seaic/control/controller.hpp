// seaic: the Safety- and Energy-Aware Impedance Controller for an n-joint arm (paper §III-B, §IV-B).
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>

#include "seaic/control/contact.hpp"
#include "seaic/control/controller_params.hpp"
#include "seaic/control/energy_tanks.hpp"
#include "seaic/control/safety_layer.hpp"
#include "seaic/control/spatial_spring.hpp"
#include "seaic/control/telemetry.hpp"
#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"
#include "seaic/triple_buffer.hpp"

namespace seaic {

/// The Safety- and Energy-Aware Impedance Controller of Raiola et al. (RA-L 2018), as corrected in
/// docs/controller.md.
///
/// Frames: 0 = the model's base link, t = its tip link, v = the virtual (reference) frame.
/// H_v^0 is given by set_reference(); H_t^v = (H_v^0)⁻¹ H_t^0.
///
/// Each step, with the measured q, q̇ (rad, rad/s), M = M(q) + diag(armature) of the model:
///   1. tanks:   H_n ← H_n − τ_o,n(k−1)·(q_n(k) − q_n(k−1))   (exact port energy of the last period; a total
///               deficit above overdraft_tolerance latches energy_overdraft; under TankPolicy::shared one
///               reservoir H ← H − τ_o(k−1)ᵀΔq; telemetry names the joint). The same port energies feed the task's
///               energy rate
///               (TaskEnergyRate). Budgeted: the tanks are topped up toward H_n(0) by at most
///               min(tank_refill_power·period, budget left), in proportion to their shortfall
///  1b. model:   the period's work τ_o(k−1)ᵀΔq against the most it could do on M_lo (foreseen at step k−1,
///               stage 8): beyond it by more than inertia_mismatch_tolerance + ½ × the foresight's size
///               (mismatch_scale_factor), the plant is lighter than declared and
///               the step counts on the links only until reset (status.inertia_fallback)
///  2a. contact: the momentum observer's τ_ext (MomentumObserver, when contact.observer_gain > 0) and the TCP
///               wrench W_ext = (J Jᵀ + μ² I)⁻¹ J τ_ext; detection with hysteresis; the reaction sets the limits
///               in force (lower_limits) or the reference the spring pulls to (retract, stop: latched)
///  2b. stop:    a protective stop in force (protective_stop) brakes until ½ q̇ᵀMq̇ is within the last bound's rest
///               energy, then holds (category 2: the spring at that pose and posture; category 1: τ = Ĝ − B_a(1) q̇ +
///               τ_b)
///   2. spring:  W_i^t, V_pi from the initial stiffnesses (SpatialSpring), plus the posture spring
///               V_q = ½ (q − q_rest)ᵀ K_q (q − q_rest);  T_k = ½ q̇ᵀ M q̇
///  2c. barriers: the joint ranges' and the zones' potential V_b and torque τ_b (joint_limit_barrier; zone_barrier on
///               the TCP or its points through J, zone_point_barrier on each listed link frame through its own J_p)
///   3. energy:  λ = energy_scale(T_k + V_b, V_pi, E_max)   (λ = 1 if T_k + V_pi ≤ E_max, else clamp((E_max −
///   T_k)/V_pi, 0, 1))
///   4. torque:  τ_s = λ (Jᵀ [R_t^0 f_i; R_t^0 m_i] − K_q (q − q_rest))   (J: base frame, tip origin, rows [v; ω])
///               + Jᵀ [R_t^0 f_ff; R_t^0 m_ff] (the wrench feedforward, not scaled by λ; stop: τ_s = 0)
///   5. damping: B_a(β) = B̄ with every mode of M_lo⁻¹B̄ held at the sampled-data bound (SampledDamping), on the
///               lightest plant declared, M_lo = M + c·diag(armature) − diag(armature) (c = armature_certainty;
///               0 after the inertia fallback of stage 1b);
///               β = smallest β ≥ 1 with τ_sᵀq̇ − q̇ᵀB_a(β)q̇ ≤ P_max (limit_power; if even the bounded damping
///               cannot, the spring is scaled by α as well)
///  5a. speed:   with tcp_speed_limit, τ_s ← σ τ_s (speed_scale: the TCP speed foreseen a period ahead on M_lo)
///               before β; a stop replaces 5-6 by τ_c = −κ M_lo q̇ + τ_b (Controller::protective_stop)
///   6. τ_c = α τ_s + τ_b − B_a(β) q̇;  P_c = α τ_sᵀq̇ + τ_bᵀq̇ − q̇ᵀB_a(β)q̇   (= P_max exactly when the limit acts)
///  6b. brake:   with tcp_speed_limit, a Cartesian damper −γ J_vᵀu if τ_c still foresees the TCP beyond it
///   7. tanks:   τ_o = tank gate of τ_c (gate_tank: law (28), guard; shared: the reservoir's H/ε and one
///               guard factor for the arm); a depleted tank does not fade τ_b, the stop's brake or 6b's damper
///   8. output:  τ_o clamped to the rate limit's and the torque limit's boxes; then the joints that deliver
///               power are lowered until τ_oᵀq̇ ≤ P_max (and ≤ 0 while T_k ≥ E_max); τ = τ_o + Ĝ(q). The most
///               the held τ_o can do over h = tank_guard_horizon·period on any plant ≥ M_lo is foreseen for 1b:
///               max(0, τ_oᵀq̇ h + ½ h² τ_oᵀM_lo⁻¹τ_o) + 2δ Σ|τ_o|
///  8c. bound:   stop_time_bound, stop_distance_bound: what a protective stop started now needs at most (stop_bound)
///  10. payload: at rest for contact.payload_settle_time, the observer's force along gravity (payload_error_N)
///               against contact.payload_threshold (status.payload_mismatch; a report only)
///   9. collision: along u = v/‖v‖ (v = J_v q̇; or the spring force's direction at rest) the reflected mass
///               m_u = 1/(uᵀ J_v M⁻¹ J_vᵀ u), E_c = ½ μ ‖v‖² with μ for params.body_region, F_c = √(2 k E_c)
///               (telemetry only: ISO/TS 15066's two-body model, iso15066.hpp)
///
/// Preconditions: set_reference() before the first step; reset(q) before the first step of a run (a
/// step without reset starts the run at its own q). The step is noexcept, allocates nothing and takes
/// no lock. On non-finite or wrong-size input, a bad reference, an overdraft or a non-finite result it
/// enters a fault state (Telemetry::status; latched until reset() except no_reference) whose output is the
/// safe stop: τ = Ĝ(q) − B_a(1) q̇ when q and q̇ are finite (gravity compensation plus damping, paid by no tank,
/// within the torque limits), Ĝ(q) when only q is, else zero. It never returns NaN. The stop's damping is bounded
/// on the links alone (no armature, no declared payload), so that it removes energy from every plant at least as
/// heavy as the model's links, whatever the drives: the model a fault has just proved wrong is not trusted.
///
/// Model error: the promises (E_max on T_k, P_max, the tanks' balance) hold for plants between M_lo and M;
/// docs/safety.md, "Model error", gives the ranges measured.
///
/// Threads: one thread steps it (and may call every function). Other threads may only call
/// publish_params() and publish_reference(): the step takes the latest published value whole at its start,
/// through a lock-free triple buffer, without blocking. Every change, from whichever entry point and thread,
/// is ordered by one counter: the last call wins.
class Controller {
 public:
  /// @throws InvalidParameter if `params.validate(model->dof())` fails.
  Controller(std::shared_ptr<const RobotModel> model, const ControllerParams& params);
  Controller(const RobotModel& model, const ControllerParams& params);

  /// Checks a reference H_v^0 (4×4, base frame): Fault::none, nonfinite_reference, or invalid_reference (not a
  /// rigid transform to 1e-6, or a translation beyond max_reference_distance). noexcept.
  static Fault check_reference(const Eigen::Matrix4d& H_v0) noexcept;
  /// The inertia check's relative margin: a period's work beyond the foresight by more than
  /// inertia_mismatch_tolerance + this × the foresight's size (h Σ|τ_n q̇_n| + ½ h² τᵀM_lo⁻¹τ) starts the fallback.
  static constexpr double mismatch_scale_factor = 0.5;
  /// ... and only on a joint whose speed grew more than this many times over the period (an overshoot of
  /// b·Δt/m = r multiplies it by r − 1; a reversal by an outside force does not make it faster).
  static constexpr double mismatch_speed_growth = 2.0;
  /// References farther than this from the base are refused (the spring's energy would overflow), m.
  static constexpr double max_reference_distance = 1e6;
  /// A protective stop's brake −κ M_lo q̇ is one factor κ for all joints, sized within each joint's room between the
  /// gravity compensation sent and the torque limit it pushes toward. A joint with less room than this fraction of
  /// its limit (gravity cut by the limit, the brake pushing the same way) is left out of κ and clipped instead, the
  /// stop's power still capped at 0: otherwise one saturated joint would hold every other joint's brake at nothing.
  static constexpr double stop_saturated_room = 0.1;

  /// Sets the reference H_v^0 (4×4, base frame). noexcept and allocation-free, for use every cycle.
  /// @return false if check_reference() refuses it; the next step then faults (latched).
  bool set_reference(const Eigen::Matrix4d& H_v0) noexcept;
  const Eigen::Matrix4d& reference() const noexcept { return reference_box_.front().value; }

  /// Starts a run at q: tanks to their initial energy, the delivered energy to zero, fault cleared. The last
  /// torque sent is kept: the rate limit ramps from it. noexcept and allocation-free; a q of the wrong size or
  /// non-finite latches a fault.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

  /// One control step; returns the torque to send (n), also in telemetry().torque.
  const Eigen::VectorXd& step(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;
  /// One control step writing into a caller-owned record made with Telemetry(dof()).
  /// @return false, with out.status.fault set and fault_code wrong_size but nothing else written and the
  ///         controller untouched (no latch), if `out` does not have dof() entries.
  bool step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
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
  /// From any other thread: validates H_v^0 in the caller's thread and hands it to the step (taken at its
  /// next start, then as set_reference()). Never blocks the step.
  /// @throws InvalidParameter("H_v0") if check_reference() refuses it (nothing is published).
  void publish_reference(const Eigen::Matrix4d& H_v0);
  /// The parameters in force. The stepping thread only (another thread reads a value the step may replace).
  const ControllerParams& params() const noexcept { return params_box_.front().value.params; }
  /// Lets a latched contact reaction (retract, stop) go: the spring pulls to set_reference()'s reference again
  /// from the next step on (a contact still detected does not latch again until it has been released by the
  /// hysteresis). noexcept; the stepping thread.
  void release_contact() noexcept;
  /// The protective stop's categories (IEC 60204-1): both brake the arm to rest, then category 2 holds it there with
  /// the spring at the stopped pose (power kept) and category 1 sends gravity compensation, the damping at its bound
  /// and the barriers only (the safe stop's output, with the joint ranges and zones held through the stop).
  enum class StopCategory { category_1 = 1, category_2 = 2 };
  /// Starts a protective stop from the next step on: the spring, the posture spring and the feedforward are dropped
  /// and the arm is braked by τ = −κ M_lo q̇, κ = min(r/period, the largest value within the torque limits less
  /// |Ĝ|), r = min(1, damping_bound): dissipative on every plant from M_lo to M (each mode slowed, never reversed),
  /// passed with empty tanks (billed to them, guarded), with the barriers still acting. Once ½ q̇ᵀMq̇ ≤
  /// stop_bound's rest energy (TCP speed ≤ stop_rest_speed) it holds (category 2: a spring at the pose and posture
  /// of that step, under λ, β and the tanks; category 1: τ = Ĝ(q) − B_a(1) q̇ + τ_b). With velocity_noise δ, rest is
  /// declared where the measured ½ q̇ᵀMq̇ is within the rest energy plus what δ on each joint can add (a brake on noise
  /// would never end). Every step reports the bounds a stop started then would keep (Telemetry::stop_time_bound,
  /// stop_distance_bound; stop_bound). In force until resume(), across reset() (which brakes again). noexcept,
  /// allocation-free, from any thread (taken at the next step's start; the last call of protective_stop/resume wins).
  void protective_stop(StopCategory category) noexcept;
  /// Ends a protective stop from the next step on: the spring pulls to the reference again (under λ). noexcept,
  /// from any thread.
  void resume() noexcept;
  /// Switches the energy limit (λ) on or off from the next step on. noexcept; the stepping thread.
  void set_energy_limit(bool on) noexcept;
  /// Switches the power limit (β) on or off from the next step on. noexcept; the stepping thread.
  void set_power_limit(bool on) noexcept;

  const RobotModel& model() const noexcept { return *model_; }
  int dof() const noexcept { return n_; }
  /// Tank energies now, J.
  const EnergyTanks& tanks() const noexcept { return tanks_; }
  /// What the budgeted tanks received from tank_budget since reset, J.
  double budget_spent() const noexcept { return tanks_.budget_spent(); }

 private:
  // A zone's link frame, resolved when the params are published (RobotModel::link_frame): which zone, the segment
  // that carries it and its origin in that segment's frame.
  struct ZoneFrame {
    std::size_t zone = 0;
    int segment = -1;
    Eigen::Isometry3d in_segment = Eigen::Isometry3d::Identity();
  };
  // The params as published, with what the step needs resolved from them against the model.
  struct Published {
    ControllerParams params;
    std::vector<ZoneFrame> zone_frames;
  };
  static Published resolved(const ControllerParams& params, const RobotModel& model);

  template <typename T>
  struct Stamped {
    T value;
    std::uint64_t order = 0;  // position of the call that made this value in the order of every change
  };

  // What the stages of one step hand on to each other.
  struct StepState {
    Eigen::Matrix4d H_tv = Eigen::Matrix4d::Identity();
    Vector6d W_initial = Vector6d::Zero();
    double V_initial = 0, V_posture = 0, T_k = 0, lambda = 1, spring_power = 0, delivered_power = 0;
    double E_max = 0, P_max = 0;   // the limits in force this step (lowered by the contact reaction)
    bool spring_released = false;  // the stop reaction: damping only
    PowerScaling scaling;
    bool guarded = false;
    double V_barrier = 0, barrier_power = 0;  // the barriers' potential and power at q̇
    double speed_scale = 1;                   // σ of the TCP speed limit
    double damping_power = 0;                 // what the damping (or the protective stop) removes at q̇
    double full_kinetic_energy = 0;           // ½ q̇ᵀMq̇ on the whole M (armature included)
    bool barrier = false;                     // a barrier acts (barrier_torque_ holds its torque)
    bool speed_brake = false;                 // the speed limit's brake acts (speed_brake_torque_)
    bool braking = false;                     // the protective stop brakes this step
    bool gravity_only = false;                // category 1, at rest: τ_o = 0
  };
  enum class StopPhase { none, braking, holding };

  // The stages of step(), in order.
  void take_published_changes() noexcept;
  Fault check_inputs(const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd) const noexcept;
  bool charge_tanks(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;
  void observe_contact(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s, Telemetry& out) noexcept;
  void refill_budget(const ControllerParams& p) noexcept;
  void evaluate_spring(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s, Telemetry& out) noexcept;
  void advance_stop(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s) noexcept;
  void evaluate_barriers(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s, Telemetry& out) noexcept;
  double zone_frame_barriers(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, bool have,
                             bool& active) noexcept;
  void scale_spring(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s,
                    Telemetry& out) noexcept;
  void limit_speed(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s,
                   Telemetry& out) noexcept;
  void brake_speed(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s,
                   Telemetry& out) noexcept;
  void brake(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::MatrixXd& M_lo,
             StepState& s, Telemetry& out) noexcept;
  void bound_stop(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, const StepState& s,
                  Telemetry& out) noexcept;
  void send_gravity(const ControllerParams& p, Telemetry& out) const noexcept;   // Ĝ within ±torque_limit
  void solve_lightest(const Eigen::VectorXd& tau, Eigen::VectorXd& x) noexcept;  // x = M_lo⁻¹ τ (uses scratch2_)
  void jacobian_transpose_times(const Vector6d& W, Eigen::Ref<Eigen::VectorXd> tau) const noexcept;
  bool damp(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s,
            Telemetry& out) noexcept;
  bool gate_tanks(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, const StepState& s,
                  Telemetry& out) noexcept;
  void report(const StepState& s, Telemetry& out) noexcept;
  void estimate_collision(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd,
                          Telemetry& out) noexcept;
  double full_kinetic_energy(const Eigen::Ref<const Eigen::VectorXd>& qd) const noexcept;  // ½ q̇ᵀMq̇, whole M
  double kinetic_energy(double full, const Eigen::Ref<const Eigen::VectorXd>& qd) const noexcept;  // T_k
  void limit_output(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, double T_k, double E_max,
                    double P_max, bool braking, Telemetry& out) noexcept;
  void clip_to_limits(const ControllerParams& p, bool rate, Telemetry& out) noexcept;
  void check_payload(const ControllerParams& p, Telemetry& out) noexcept;
  void record(const Eigen::Ref<const Eigen::VectorXd>& q, Telemetry& out) noexcept;
  void fault_step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd, Fault why,
                  Telemetry& out) noexcept;

  const Eigen::MatrixXd& lightest_mass(const ControllerParams& p) noexcept;
  bool prepare_damping(const Eigen::MatrixXd& M, const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const ControllerParams& p) noexcept;
  void check_foresight(const ControllerParams& p, double delivered,
                       const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept;
  void foresee_work(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd,
                    const Eigen::VectorXd& tau) noexcept;

  void apply_params() noexcept;  // derived state from the parameters in force
  void apply_reference() noexcept;
  std::uint64_t next_order() noexcept { return order_.fetch_add(1, std::memory_order_relaxed) + 1; }

  struct Override {  // a switch set by set_energy_limit()/set_power_limit(), kept over older publications
    bool value = false;
    std::uint64_t order = 0;
  };

  std::shared_ptr<const RobotModel> model_;
  int n_;
  std::atomic<std::uint64_t> order_{0};
  std::mutex publishing_;  // orders publications among writer threads (the step never takes it)
  Override energy_limit_override_, power_limit_override_;
  TripleBuffer<Stamped<Published>> params_box_;
  TripleBuffer<Stamped<Eigen::Matrix4d>> reference_box_;
  SpatialSpring spring_;
  RobotData data_;
  RobotData stop_data_;  // the links alone (no payload): the fault stop's damping bound
  SampledDamping damping_;
  iso15066::ReflectedMass reflected_mass_;
  MomentumObserver observer_;
  EnergyTanks tanks_;
  TaskEnergyRate task_rate_;
  Telemetry telemetry_;

  Eigen::Matrix4d reference_inverse_ = Eigen::Matrix4d::Identity();
  bool has_reference_ = false;
  Fault reference_fault_ = Fault::none;
  Fault latched_ = Fault::none;

  bool has_previous_ = false;   // q_previous_ and output_previous_ describe the period just ended
  bool bill_previous_ = false;  // the tanks were on when output_previous_ was sent: they pay for it
  double delivered_energy_ = 0.0;
  double refill_ = 0.0;                    // this step's refill, J
  ContactReactionState contact_reaction_;  // detection with hysteresis, the latched reaction and its reference
  std::int64_t steps_since_reset_ = 0;
  Eigen::VectorXd initial_tank_energy_, q_previous_, output_previous_, dq_, sent_previous_, port_energy_, inertia_,
      lower_, upper_;
  Eigen::VectorXd q_rest_, posture_torque_;  // the posture's rest configuration, −K_q (q − q_rest)
  Eigen::MatrixXd energy_mass_;              // the M that T_k uses (without the armature when it leaves it out)
  Eigen::MatrixXd bound_mass_;               // M_lo: the lightest plant the damping bound counts on
  bool damping_on_model_mass_ = true;        // damping_ was prepared on data_.mass_matrix itself
  bool inertia_fallback_ = false;            // a period proved the plant lighter than M_lo: links only until reset
  bool has_foresight_ = false;               // foreseen_work_ describes output_previous_ on the last period
  double foreseen_work_ = 0.0;               // the most output_previous_ could do on M_lo over the horizon, J
  double foresight_scale_ = 0.0;             // its size: h Σ|τ_n q̇_n| + ½ h² τᵀM_lo⁻¹τ, J
  double unforeseen_work_ = std::numeric_limits<double>::quiet_NaN();
  int inertia_mismatch_joint_ = -1, overdraft_joint_ = -1;
  double rest_time_ = 0.0;                                       // s the tip has been at rest with the observer running
  Eigen::VectorXd foreseen_joint_work_, foresight_joint_scale_;  // the same per joint
  Eigen::VectorXd qd_previous_;                                  // the q̇ the foresight was made with

  // The safety functions (safety_functions.hpp): the barriers' torque, the protective stop's state.
  static constexpr int kNoRequest = 0, kResume = -1;
  std::atomic<int> stop_request_{kNoRequest};  // 1, 2: protective_stop(category); kResume; taken by the step
  StopPhase stop_phase_ = StopPhase::none;
  StopCategory stop_category_ = StopCategory::category_2;
  double stop_rest_energy_ = 0.0;  // the last bound's rest energy, J
  Eigen::Matrix4d hold_reference_inverse_ = Eigen::Matrix4d::Identity();
  Eigen::VectorXd barrier_torque_, unfaded_, scratch_, scratch2_, speed_brake_torque_, barrier_stiffness_, hold_q_rest_;
  Matrix3Xd zone_point_jacobian_;             // evaluate_barriers: a zone frame's point Jacobian (3×n)
  const Eigen::MatrixXd* mass_lo_ = nullptr;  // the M_lo the damping stage factored this step
};

}  // namespace seaic
