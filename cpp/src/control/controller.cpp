#include "seaic/control/controller.hpp"

#include "detail/small_dense.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace seaic {

const char* to_string(Fault fault) noexcept {
  switch (fault) {
    case Fault::none: return "none";
    case Fault::nonfinite_state: return "nonfinite_state";
    case Fault::nonfinite_reference: return "nonfinite_reference";
    case Fault::invalid_reference: return "invalid_reference";
    case Fault::wrong_size: return "wrong_size";
    case Fault::model_failure: return "model_failure";
    case Fault::nonfinite_output: return "nonfinite_output";
    case Fault::no_reference: return "no_reference";
    case Fault::energy_overdraft: return "energy_overdraft";
  }
  return "unknown";
}

Telemetry::Telemetry(int dof)
    : tank_energy(Eigen::VectorXd::Zero(dof)),
      tank_deficit(Eigen::VectorXd::Zero(dof)),
      damping_torque(Eigen::VectorXd::Zero(dof)),
      torque_before_tanks(Eigen::VectorXd::Zero(dof)),
      gravity_torque(Eigen::VectorXd::Zero(dof)),
      torque(Eigen::VectorXd::Zero(dof)),
      external_torque(Eigen::VectorXd::Zero(dof)) {
  status.tank_depleted = VectorXb::Constant(dof, false);
}

bool Telemetry::fits(int n) const noexcept {
  return torque.size() == n && gravity_torque.size() == n && torque_before_tanks.size() == n &&
         damping_torque.size() == n && tank_energy.size() == n && tank_deficit.size() == n &&
         status.tank_depleted.size() == n && external_torque.size() == n;
}

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::shared_ptr<const RobotModel> checked(std::shared_ptr<const RobotModel> model) {
  if (!model) throw InvalidParameter("model", "is null");
  return model;
}
const ControllerParams& validated(const ControllerParams& p, const RobotModel& model) {
  p.validate(model);
  return p;
}
double max_energy_of(const ControllerParams& p) {
  return p.tank_max_energy ? *p.tank_max_energy : kInf;
}
// Rotation angle of R ∈ SO(3), robust near 0 and π.
double rotation_angle(const Eigen::Matrix3d& R) noexcept {
  const double s = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)).norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(s, c);
}
}  // namespace

Controller::Controller(const RobotModel& model, const ControllerParams& params)
    : Controller(std::make_shared<const RobotModel>(model), params) {}

Controller::Controller(std::shared_ptr<const RobotModel> model, const ControllerParams& params)
    : model_(checked(std::move(model))),
      n_(model_->dof()),
      params_box_(Stamped<Published>{resolved(validated(params, *model_), *model_), 0}),
      reference_box_(Stamped<Eigen::Matrix4d>{Eigen::Matrix4d::Identity(), 0}),
      spring_(SpatialSpring::prevalidated(params.K_o, params.K_t, params.K_c)),  // validated above
      data_(*model_),
      stop_data_(*model_),
      damping_(n_),
      reflected_mass_(n_),
      observer_(*model_),
      tanks_(n_),
      task_rate_(n_),
      telemetry_(n_),
      initial_tank_energy_(Eigen::VectorXd::Zero(n_)),
      q_previous_(Eigen::VectorXd::Zero(n_)),
      output_previous_(Eigen::VectorXd::Zero(n_)),
      dq_(Eigen::VectorXd::Zero(n_)),
      sent_previous_(Eigen::VectorXd::Zero(n_)),
      port_energy_(Eigen::VectorXd::Zero(n_)),
      inertia_(Eigen::VectorXd::Zero(n_)),
      lower_(Eigen::VectorXd::Zero(n_)),
      upper_(Eigen::VectorXd::Zero(n_)),
      q_rest_(Eigen::VectorXd::Zero(n_)),
      posture_torque_(Eigen::VectorXd::Zero(n_)),
      energy_mass_(Eigen::MatrixXd::Zero(n_, n_)),
      bound_mass_(Eigen::MatrixXd::Zero(n_, n_)),
      foreseen_joint_work_(Eigen::VectorXd::Zero(n_)),
      foresight_joint_scale_(Eigen::VectorXd::Zero(n_)),
      qd_previous_(Eigen::VectorXd::Zero(n_)),
      barrier_torque_(Eigen::VectorXd::Zero(n_)),
      unfaded_(Eigen::VectorXd::Zero(n_)),
      scratch_(Eigen::VectorXd::Zero(n_)),
      scratch2_(Eigen::VectorXd::Zero(n_)),
      speed_brake_torque_(Eigen::VectorXd::Zero(n_)),
      barrier_stiffness_(Eigen::VectorXd::Zero(n_)),
      hold_q_rest_(Eigen::VectorXd::Zero(n_)),
      zone_point_jacobian_(Matrix3Xd::Zero(3, n_)) {
  apply_params();
  tanks_.reset(initial_tank_energy_, params.tank_policy);
  telemetry_.tank_energy = tanks_.energy();
  telemetry_.total_tank_energy = tanks_.total_energy();
}

// ---------------------------------------------------------------- changes
void Controller::apply_params() noexcept {
  const ControllerParams& p = params();
  spring_ = SpatialSpring::prevalidated(p.K_o, p.K_t, p.K_c);  // validated when published
  p.initial_tank_energies(initial_tank_energy_);
  if (tanks_.policy() != p.tank_policy) tanks_.set_policy(p.tank_policy, initial_tank_energy_);  // energy kept
  tanks_.cap(max_energy_of(p));  // a lowered upper bound applies at once
  data_.set_payload(p.payload);
  damping_.set_damping(p.B);  // validated: n×n
  if (p.contact.reaction != ContactReaction::retract && p.contact.reaction != ContactReaction::stop)
    contact_reaction_.unlatch();  // a reaction that is no longer configured lets go
  if (p.q_rest.size() == n_) q_rest_ = p.q_rest;
  if (p.joint_limit_margin > 0.0)
    joint_barrier_stiffness(p.E_max, p.joint_limit_margin, p.torque_limit, barrier_stiffness_);
}

Fault Controller::check_reference(const Eigen::Matrix4d& H) noexcept {
  if (!H.allFinite()) return Fault::nonfinite_reference;
  const bool rigid = is_rigid_transform(H, 1e-6, 0.0);  // a reference's bottom row is exact
  if (!rigid || !(H.topRightCorner<3, 1>().norm() <= max_reference_distance)) return Fault::invalid_reference;
  return Fault::none;
}

void Controller::apply_reference() noexcept {
  const Eigen::Matrix4d& H = reference();
  has_reference_ = true;
  reference_fault_ = check_reference(H);
  if (reference_fault_ != Fault::none) return;
  reference_inverse_ = rigid_inverse(H);
}

Controller::Published Controller::resolved(const ControllerParams& params, const RobotModel& model) {
  Published out{params, {}};
  for (std::size_t i = 0; i < params.zones.size(); ++i)
    for (const std::string& link : params.zones[i].frames) {
      const LinkFrame frame = model.link_frame(link);  // validate(model) checked the names
      out.zone_frames.push_back(ZoneFrame{i, frame.segment, frame.in_segment});
    }
  return out;
}

void Controller::publish_params(const ControllerParams& params) {
  params.validate(*model_);
  Published published = resolved(params, *model_);  // before the lock: it allocates
  std::lock_guard<std::mutex> lock(publishing_);
  params_box_.publish(Stamped<Published>{std::move(published), next_order()});
}

void Controller::publish_reference(const Eigen::Matrix4d& H_v0) {
  const Fault f = check_reference(H_v0);
  if (f == Fault::nonfinite_reference) throw InvalidParameter("H_v0", "contains NaN or Inf");
  if (f == Fault::invalid_reference)
    throw InvalidParameter("H_v0",
                           "is not a rigid transform (orthonormal rotation with det 1, last row [0 0 0 1]) "
                           "within 1e6 m of the base");
  std::lock_guard<std::mutex> lock(publishing_);
  reference_box_.publish(Stamped<Eigen::Matrix4d>{H_v0, next_order()});
}

void Controller::set_params(const ControllerParams& params) {
  publish_params(params);
  take_published_changes();  // ours, or a newer one published since: the last call wins
}

void Controller::protective_stop(StopCategory category) noexcept {
  stop_request_.store(category == StopCategory::category_1 ? 1 : 2, std::memory_order_release);
}

void Controller::resume() noexcept {
  stop_request_.store(kResume, std::memory_order_release);
}

void Controller::set_energy_limit(bool on) noexcept {
  energy_limit_override_ = Override{on, next_order()};
  params_box_.front().value.params.energy_limit = on;
}

void Controller::set_power_limit(bool on) noexcept {
  power_limit_override_ = Override{on, next_order()};
  params_box_.front().value.params.power_limit = on;
}

bool Controller::set_reference(const Eigen::Matrix4d& H) noexcept {
  reference_box_.front() = Stamped<Eigen::Matrix4d>{H, next_order()};
  apply_reference();
  return reference_fault_ == Fault::none;
}

void Controller::take_published_changes() noexcept {
  if (params_box_.take()) {
    Stamped<Published>& taken = params_box_.front();
    if (energy_limit_override_.order > taken.order) taken.value.params.energy_limit = energy_limit_override_.value;
    if (power_limit_override_.order > taken.order) taken.value.params.power_limit = power_limit_override_.value;
    apply_params();
  }
  const int request = stop_request_.exchange(kNoRequest, std::memory_order_acq_rel);
  if (request == kResume) {
    stop_phase_ = StopPhase::none;
  } else if (request != kNoRequest) {
    stop_phase_ = StopPhase::braking;
    stop_category_ = request == 1 ? StopCategory::category_1 : StopCategory::category_2;
  }
  const Stamped<Eigen::Matrix4d> before = reference_box_.front();
  if (reference_box_.take()) {
    if (reference_box_.front().order < before.order) reference_box_.front() = before;  // set_reference() was later
    apply_reference();
  }
}

void Controller::reset(const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  tanks_.reset(initial_tank_energy_, params().tank_policy);
  task_rate_.reset();
  observer_.reset();
  delivered_energy_ = refill_ = 0.0;
  contact_reaction_.reset();
  steps_since_reset_ = 0;
  latched_ = Fault::none;
  has_previous_ = bill_previous_ = false;
  inertia_fallback_ = has_foresight_ = false;
  unforeseen_work_ = kNaN;
  inertia_mismatch_joint_ = overdraft_joint_ = -1;
  rest_time_ = 0.0;
  stop_rest_energy_ = 0.0;
  if (stop_phase_ != StopPhase::none) stop_phase_ = StopPhase::braking;  // a stop in force brakes the new run first
  if (q.size() != n_) {
    latched_ = Fault::wrong_size;
    return;
  }
  if (!q.allFinite()) {
    latched_ = Fault::nonfinite_state;
    return;
  }
  q_previous_ = q;
  has_previous_ = true;  // the drive holds output_previous_ until the next step: it is delivered energy
  if (params().q_rest.size() == 0) q_rest_ = q;  // the posture rests where the run starts
}

// ---------------------------------------------------------------- the step
const Eigen::VectorXd& Controller::step(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  step(q, qd, telemetry_);
  return telemetry_.torque;
}

Fault Controller::check_inputs(const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& qd) const noexcept {
  if (latched_ != Fault::none) return latched_;
  if (q.size() != n_ || qd.size() != n_) return Fault::wrong_size;
  if (!q.allFinite() || !qd.allFinite()) return Fault::nonfinite_state;
  if (!has_reference_) return Fault::no_reference;
  return reference_fault_;
}

// 1. The port energy of the period just ended: into the delivered energy, the task's rate and the tanks; then
// the budget's refill. @return false on an overdraft.
bool Controller::charge_tanks(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  if (!has_previous_) return true;
  const ControllerParams& p = params();
  dq_ = q - q_previous_;
  const double delivered = tanks_.bill(output_previous_, dq_, bill_previous_, max_energy_of(p), port_energy_);
  delivered_energy_ += delivered;
  task_rate_.add(port_energy_, p.period, p.task_energy_window);
  check_foresight(p, delivered, qd);
  if (!(tanks_.total_deficit() > p.overdraft_tolerance)) {
    if (p.tanks && p.tank_policy == TankPolicy::budgeted) refill_budget(p);
    return true;
  }
  // The joint to name: the tank overdrawn most, or under one reservoir the joint that drew most.
  Eigen::Index worst = 0;
  if (tanks_.policy() == TankPolicy::shared)
    port_energy_.maxCoeff(&worst);
  else
    tanks_.deficit().maxCoeff(&worst);
  overdraft_joint_ = static_cast<int>(worst);
  return false;
}

// 1b. The period's work against the most the held torque could do on the declared plant M_lo (foreseen by the
// last step, foresee_work): beyond it by more than the tolerance, the plant is lighter than declared, and from the
// next stage on the step counts on the links only (until reset).
void Controller::check_foresight(const ControllerParams& p, double delivered,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd) noexcept {
  if (!has_foresight_) {
    unforeseen_work_ = kNaN;
    return;
  }
  unforeseen_work_ = delivered - foreseen_work_;
  if (inertia_fallback_) return;
  // Beyond the tolerance and half the foresight's own size: a held torque that overshoots on a lighter plant does
  // a multiple of it (for b·Δt/m = r, (r/2 − 1) b q̇² Δt), while forces the foresight leaves out (friction, a push,
  // a velocity that is not the positions' derivative) do work of second order in the period. The arm's total, and
  // each joint (a pumping light joint is not hidden by the energy the others' damping removes); and only on a
  // joint that came out of the period more than twice as fast as it went in: an overshoot of r > 3 does that (|q̇|
  // grows by r − 1), while a force that reverses a joint within the period (friction near rest, an impact's bounce)
  // leaves it at most as fast. A slower pump (2 < r ≤ 3) is left to the tanks' guard and the overdraft stop.
  const double tolerance = p.inertia_mismatch_tolerance;
  const bool total = unforeseen_work_ > tolerance + mismatch_scale_factor * foresight_scale_;
  int worst = -1;
  double most = -kInf;
  bool joint = false;
  for (int i = 0; i < n_; ++i) {
    if (!(std::abs(qd(i)) > mismatch_speed_growth * std::abs(qd_previous_(i)))) continue;
    const double excess = port_energy_(i) - foreseen_joint_work_(i) - mismatch_scale_factor * foresight_joint_scale_(i);
    if (excess > most) most = excess, worst = i;
    joint |= excess > tolerance;
  }
  if (!(joint || (total && worst >= 0 && most > 0.0))) return;
  inertia_fallback_ = true;
  inertia_mismatch_joint_ = worst;
}

// M_lo = M − (1 − c)·diag(armature): the lightest plant the damping bound and the tank guard count on.
const Eigen::MatrixXd& Controller::lightest_mass(const ControllerParams& p) noexcept {
  const double c = inertia_fallback_ ? 0.0 : p.armature_certainty;
  const Eigen::VectorXd& armature = model_->armature();
  damping_on_model_mass_ = c >= 1.0 || !(armature.array() > 0.0).any();
  if (damping_on_model_mass_) return data_.mass_matrix;
  bound_mass_ = data_.mass_matrix;
  bound_mass_.diagonal() -= (1.0 - c) * armature;
  return bound_mass_;
}

// SampledDamping::prepare on M. An M_lo without the armature is singular where massless links are carried by their
// drives alone: it gets a floor far below any real inertia, so that the bound leaves such a mode (nearly) undamped
// instead of failing. The model's own M is not repaired (model_failure).
bool Controller::prepare_damping(const Eigen::MatrixXd& M, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const ControllerParams& p) noexcept {
  if (damping_.prepare(M, qd, p.period, p.damping_bound)) return true;
  if (&M == &data_.mass_matrix || !M.allFinite()) return false;
  const double floor = 1e-9 * std::max(1.0, M.diagonal().cwiseAbs().maxCoeff());
  if (&M != &bound_mass_) bound_mass_ = M;
  bound_mass_.diagonal().array() += floor;
  damping_on_model_mass_ = false;
  return damping_.prepare(bound_mass_, qd, p.period, p.damping_bound);
}

// 1b. Budgeted tanks: topped up toward their initial energy by at most tank_refill_power·period from what is
// left of the budget.
void Controller::refill_budget(const ControllerParams& p) noexcept {
  refill_ = tanks_.refill_from_budget(initial_tank_energy_, p.tank_budget, p.tank_refill_power * p.period);
}

double Controller::full_kinetic_energy(const Eigen::Ref<const Eigen::VectorXd>& qd) const noexcept {
  const auto& M = data_.mass_matrix;
  return 0.5 * dense::with_dof(n_, [&](auto size) {
           return dense::symmetric_quadratic_form<decltype(size)::value>(M.data(), M.outerStride(), n_, qd.data());
         });
}

double Controller::kinetic_energy(double full, const Eigen::Ref<const Eigen::VectorXd>& qd) const noexcept {
  if (!params().kinetic_energy_includes_armature) full -= 0.5 * qd.cwiseAbs2().dot(model_->armature());
  return full;
}

bool Controller::step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                      Telemetry& out) noexcept {
  if (!out.fits(n_)) {  // nothing can be written safely: refuse the record, leave the controller as it is
    out.status.fault = true;
    out.status.fault_code = Fault::wrong_size;
    return false;
  }
  take_published_changes();
  const ControllerParams& p = params();
  refill_ = 0.0;
  const Fault input = check_inputs(q, qd);
  if (input != Fault::none) {
    if (has_previous_ && q.size() == n_ && q.allFinite()) delivered_energy_ += output_previous_.dot(q - q_previous_);
    return fault_step(q, qd, input, out), true;
  }
  StepState s;
  if (!charge_tanks(q, qd)) return fault_step(q, qd, Fault::energy_overdraft, out), true;  // 1
  data_.compute_all(q);                 // the model at q, one pass (pose, J, M, G); sizes checked above: it cannot fail
  observe_contact(p, q, qd, s, out);    // 2a
  advance_stop(p, q, qd, s);            // 2b
  evaluate_spring(p, q, qd, s, out);    // 2
  evaluate_barriers(p, q, qd, s, out);  // 2c
  scale_spring(p, qd, s, out);          // 3-4
  if (!damp(p, qd, s, out)) return fault_step(q, qd, Fault::model_failure, out), true;  // 5-6
  s.guarded = gate_tanks(p, qd, s, out);                                                // 7
  limit_output(p, qd, s.T_k + s.V_barrier, s.E_max, s.P_max, s.braking, out);           // 8
  foresee_work(p, qd, out.torque);
  bound_stop(p, qd, s, out);  // 8c
  s.delivered_power = out.torque.dot(qd);
  out.torque += out.gravity_torque;
  if (!out.torque.allFinite() || !std::isfinite(s.T_k) || !std::isfinite(s.V_initial))
    return fault_step(q, qd, Fault::nonfinite_output, out), true;
  report(s, out);
  estimate_collision(p, qd, out);  // 9
  check_payload(p, out);           // 10
  record(q, out);
  return true;
}

// 2a. The contact, on the model computed at q (data_): the observer's τ_ext and TCP wrench, detection with
// hysteresis, the reaction (the limits in force, the reference the spring pulls to).
void Controller::observe_contact(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s, Telemetry& out) noexcept {
  s.E_max = p.E_max;
  s.P_max = p.P_max;
  const ContactParams& c = p.contact;
  if (c.observer_gain > 0.0 &&
      observer_.update(data_, q, qd, sent_previous_, p.gravity_compensation, p.period, c.observer_gain)) {
    out.external_torque = observer_.external_torque();
    out.external_wrench = tip_wrench_from_torque(data_.jacobian, data_.tip_pose, out.external_torque, c.wrench_damping);
  } else {
    observer_.reset();
    out.external_torque.setZero();
    out.external_wrench.setZero();
  }
  contact_reaction_.detect(c, out.external_torque, out.external_wrench,
                           static_cast<double>(steps_since_reset_) * p.period);
  s.spring_released = contact_reaction_.react(c, data_.tip_pose, data_.jacobian.topRows<3>(), qd, out.external_wrench,
                                              s.E_max, s.P_max);
}

void Controller::release_contact() noexcept {
  contact_reaction_.release();
}

// The gravity compensation sent: Ĝ(q), each joint's within ±torque_limit (a drive sends no more). What a limit cuts
// off is gravity the arm is left to, not energy the controller delivers: τ_o = τ − gravity_torque is the controller's
// part everywhere (its power, the tanks' bill, the rate limit), and 0 always lies in its torque-limit box.
void Controller::send_gravity(const ControllerParams& p, Telemetry& out) const noexcept {
  out.status.gravity_limited = false;
  if (!p.gravity_compensation) {
    out.gravity_torque.setZero();
    return;
  }
  out.gravity_torque = data_.gravity_torques;
  if (p.torque_limit.size() != n_) return;
  for (int i = 0; i < n_; ++i) {
    const double lim = p.torque_limit(i);
    double& g = out.gravity_torque(i);
    if (std::abs(g) > lim) {
      g = std::copysign(lim, g);
      out.status.gravity_limited = true;
    }
  }
}

// 2. Kinematics, dynamics, the spring at the initial stiffnesses, the kinetic energy; Ĝ(q) into the record.
void Controller::evaluate_spring(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s, Telemetry& out) noexcept {
  send_gravity(p, out);
  const bool holding = stop_phase_ == StopPhase::holding;  // category 2 holds the stopped pose and posture
  s.H_tv = (contact_reaction_.latched() ? contact_reaction_.reference_inverse()
            : holding                   ? hold_reference_inverse_
                                        : reference_inverse_) *
           data_.tip_pose;
  spring_.evaluate(s.H_tv, s.W_initial, s.V_initial);
  s.V_posture = 0.0;
  if (p.K_q.size() != 0) {  // the posture spring: part of V_pi, scaled by λ with the spatial spring
    dq_ = q - (holding ? hold_q_rest_ : q_rest_);
    posture_torque_.noalias() = p.K_q * dq_;  // −(K_q dq) in one expression would evaluate the product into a
    posture_torque_ = -posture_torque_;       // heap temporary: an allocation in every step with a posture spring
    s.V_posture = -0.5 * dq_.dot(posture_torque_);
    s.V_initial += s.V_posture;
  }
  s.T_k = kinetic_energy(s.full_kinetic_energy, qd);
}

// 2b. The protective stop: braking until ½ q̇ᵀMq̇ is within the last bound's rest energy, then holding.
void Controller::advance_stop(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s) noexcept {
  (void)p;
  s.full_kinetic_energy = full_kinetic_energy(qd);
  if (stop_phase_ == StopPhase::braking && s.full_kinetic_energy <= stop_rest_energy_) {
    stop_phase_ = StopPhase::holding;
    hold_reference_inverse_ = rigid_inverse(data_.tip_pose);
    hold_q_rest_ = q;
  }
  s.braking = stop_phase_ == StopPhase::braking;
  s.gravity_only = stop_phase_ == StopPhase::holding && stop_category_ == StopCategory::category_1;
  s.spring_released |= s.braking || s.gravity_only;
}

// 2c. The barriers of the joint ranges and the zones: their torque (barrier_torque_), potential and power.
void Controller::evaluate_barriers(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s, Telemetry& out) noexcept {
  bool joints = false, zones = false;
  s.V_barrier = s.barrier_power = 0.0;
  if (p.joint_limit_margin > 0.0)
    s.V_barrier += joint_limit_barrier(q, qd, model_->lower_limits(), model_->upper_limits(), p.joint_limit_margin,
                                       barrier_stiffness_, p.period, barrier_torque_, joints);
  if (!p.zones.empty()) {
    const Vector6d twist = data_.jacobian * qd;
    Vector6d wrench;
    s.V_barrier += zone_barrier(p.zones, data_.tip_pose, twist, p.E_max, p.period, wrench, zones);
    if (zones) {
      jacobian_transpose_times(wrench, scratch_);
      if (joints)
        barrier_torque_ += scratch_;
      else
        barrier_torque_ = scratch_;
    }
    s.V_barrier += zone_frame_barriers(p, qd, joints || zones, zones);
  }
  out.status.joint_limit_active = joints;
  out.status.zone_active = zones;
  s.barrier = joints || zones;
  if (s.barrier) s.barrier_power = barrier_torque_.dot(qd);
}

// 2c (links). The zones' barriers on the link frames they list: each point's force through its own Jacobian, added
// to barrier_torque_ (set, if `have` is false and a point is inside). @return their potential.
double Controller::zone_frame_barriers(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                       bool have, bool& active) noexcept {
  double V = 0.0;
  for (const ZoneFrame& frame : params_box_.front().value.zone_frames) {
    Eigen::Matrix4d pose;
    data_.frame_pose(frame.segment, frame.in_segment, pose);  // data_ is at q (compute_all)
    const Eigen::Vector3d x = pose.topRightCorner<3, 1>();
    data_.point_jacobian(frame.segment, x, zone_point_jacobian_);
    const Eigen::Vector3d xd = zone_point_jacobian_ * qd;
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
    bool inside = false;
    V += zone_point_barrier(p.zones[frame.zone], x, xd, Eigen::Vector3d::Zero(), p.E_max, p.period, force, moment,
                            inside);
    if (!inside) continue;
    active = true;
    if (have)
      barrier_torque_.noalias() += zone_point_jacobian_.transpose() * force;
    else
      barrier_torque_.noalias() = zone_point_jacobian_.transpose() * force;
    have = true;
  }
  return V;
}

// 3-4. λ (19, corrected) and the spring torque τ_s = Jᵀ [R_t^0 λ f; R_t^0 λ m] (into out.torque_before_tanks).
void Controller::scale_spring(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s,
                              Telemetry& out) noexcept {
  // The barriers' energy is part of what E_max bounds: λ gives the spring what is left, never the barriers less.
  s.lambda = s.spring_released ? 0.0 : energy_scale(s.T_k + s.V_barrier, s.V_initial, s.E_max, p.energy_limit);
  const Eigen::Matrix3d R_t0 = data_.tip_pose.topLeftCorner<3, 3>();
  Vector6d W_base;  // [f; m] in base coordinates, KDL's row order
  W_base.head<3>() = s.lambda * (R_t0 * s.W_initial.tail<3>());
  W_base.tail<3>() = s.lambda * (R_t0 * s.W_initial.head<3>());
  if (!s.spring_released && !p.wrench_feedforward.isZero(0.0)) {  // W_ff: not a potential, not scaled by λ
    W_base.head<3>() += R_t0 * p.wrench_feedforward.tail<3>();
    W_base.tail<3>() += R_t0 * p.wrench_feedforward.head<3>();
  }
  jacobian_transpose_times(W_base, out.torque_before_tanks);
  if (p.K_q.size() != 0) out.torque_before_tanks += s.lambda * posture_torque_;
  s.spring_power = out.torque_before_tanks.dot(qd);
}

// Jᵀ W (W = [f; m] in base coordinates) into tau.
void Controller::jacobian_transpose_times(const Vector6d& W, Eigen::Ref<Eigen::VectorXd> tau) const noexcept {
  dense::with_dof(n_, [&](auto size) {
    dense::transpose_product<6, decltype(size)::value>(data_.jacobian.data(), 6, n_, W.data(), tau.data());
  });
}

// 5-6. The damping the sampled loop can absorb, β for the power limit (21-23), τ_c = α τ_s − B_a(β) q̇.
// A protective stop replaces them by its braking (brake); the speed limit scales τ_s first (limit_speed).
bool Controller::damp(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s,
                      Telemetry& out) noexcept {
  if (!prepare_damping(lightest_mass(p), qd, p)) return false;
  mass_lo_ = damping_on_model_mass_ ? &data_.mass_matrix : &bound_mass_;
  if (s.braking || s.gravity_only) return brake(p, qd, *mass_lo_, s, out), true;
  limit_speed(p, qd, s, out);
  s.scaling = limit_power(s.spring_power + s.barrier_power, damping_, s.P_max, p.power_limit);
  damping_.torque(s.scaling.damping_scale, out.damping_torque);
  const double alpha = s.scaling.spring_scale;
  for (int i = 0; i < n_; ++i) {
    out.damping_torque(i) = -out.damping_torque(i);
    out.torque_before_tanks(i) = alpha * out.torque_before_tanks(i) + out.damping_torque(i);
  }
  if (s.barrier) out.torque_before_tanks += barrier_torque_;
  s.damping_power = damping_.power(s.scaling.damping_scale);
  if (p.tcp_speed_limit) brake_speed(p, qd, s, out);
  return true;
}

// 6b. The TCP speed limit's brake: if the whole τ_c still foresees a TCP speed ‖c‖ beyond the limit (joint damping
// can pass the proximal joints' momentum on to the tip), a damper −γ J_vᵀu along u = c/‖c‖ (γ ≥ 0: the least that
// brings ‖c‖ to the limit, at most deadbeat on the reflected mass 1/(uᵀJ_v M_lo⁻¹J_vᵀu)); only while u·v > 0, so that
// its power −γ u·v is never positive. It is damping: paid with the rest, not faded by empty tanks.
void Controller::brake_speed(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s,
                             Telemetry& out) noexcept {
  const auto Jv = data_.jacobian.topRows<3>();
  const double L = *p.tcp_speed_limit;
  solve_lightest(out.torque_before_tanks, unfaded_);
  const Eigen::Vector3d v = Jv * qd, c = v + p.period * (Jv * unfaded_);
  const double cn = c.norm();
  if (!(cn > L) || !(c.dot(v) > 0.0)) return;
  const Eigen::Vector3d u = c / cn;
  scratch_.noalias() = Jv.transpose() * u;
  solve_lightest(scratch_, unfaded_);
  const Eigen::Vector3d g = p.period * (Jv * unfaded_);  // the change of c per unit γ, reversed
  const double gg = g.squaredNorm(), cg = c.dot(g), reach = u.dot(g);
  if (!(gg > 0.0) || !(reach > 0.0)) return;
  const double disc = cg * cg - gg * (cn * cn - L * L);
  double gamma = disc >= 0.0 ? (cg - std::sqrt(disc)) / gg : cg / gg;
  gamma = std::clamp(gamma, 0.0, std::min(1.0, p.damping_bound) * u.dot(v) / reach);
  if (!(gamma > 0.0)) return;
  speed_brake_torque_ = -gamma * scratch_;
  out.damping_torque += speed_brake_torque_;
  out.torque_before_tanks += speed_brake_torque_;
  s.damping_power += gamma * u.dot(v);
  s.speed_brake = true;
}

// x = M_lo⁻¹ τ = L⁻ᵀ (L⁻¹ τ), from the damping stage's factor (scratch2_ holds L⁻¹τ).
void Controller::solve_lightest(const Eigen::VectorXd& tau, Eigen::VectorXd& x) noexcept {
  const Eigen::MatrixXd& Linv = damping_.inverse_factor();
  Eigen::VectorXd& y = scratch2_;
  for (int i = 0; i < n_; ++i) {
    double sum = 0.0;
    for (int j = 0; j <= i; ++j) sum += Linv(i, j) * tau(j);
    y(i) = sum;
  }
  for (int j = 0; j < n_; ++j) {
    double sum = 0.0;
    for (int i = j; i < n_; ++i) sum += Linv(i, j) * y(i);
    x(j) = sum;
  }
}

// 5a. The TCP speed limit: the largest σ ∈ [0, 1] with ‖v + h J_v M_lo⁻¹(τ_rest + σ τ_s)‖ ≤ limit (h: one period;
// τ_rest: the damping at β = 1 and the barriers), applied to τ_s. The damping is never scaled for it.
void Controller::limit_speed(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, StepState& s,
                             Telemetry& out) noexcept {
  s.speed_scale = 1.0;
  if (!p.tcp_speed_limit) return;
  const auto Jv = data_.jacobian.topRows<3>();
  damping_.torque(1.0, scratch_);  // B_a(1) q̇
  scratch_ = -scratch_;
  if (s.barrier) scratch_ += barrier_torque_;
  solve_lightest(scratch_, unfaded_);  // unfaded_ is free until the gate
  const Eigen::Vector3d c = Jv * qd + p.period * (Jv * unfaded_);
  solve_lightest(out.torque_before_tanks, unfaded_);
  // Under a torque rate limit the spring's share cannot be withdrawn at once: it is foreseen over the time the
  // rate limit needs to bring the torque last sent to zero as well.
  double horizon = p.period;
  if (p.torque_rate_limit) horizon += output_previous_.cwiseAbs().maxCoeff() / *p.torque_rate_limit;
  const Eigen::Vector3d d = horizon * (Jv * unfaded_);
  s.speed_scale = speed_scale(c, d, *p.tcp_speed_limit);
  if (s.speed_scale < 1.0) {
    out.torque_before_tanks *= s.speed_scale;
    s.spring_power *= s.speed_scale;
  }
}

// 5-6 under a protective stop: τ_c = −κ M_lo q̇ with κ = min(r/period, min_n τ̄_n/|(M_lo q̇)_n|), τ̄_n the room
// between the gravity compensation sent and the torque limit the brake pushes toward (one factor for every joint:
// the torque stays along M_lo q̇, so its power −κ q̇ᵀM_lo q̇ ≤ 0), plus the barriers; category 1 at rest: −B_a(1) q̇ and
// the barriers. A joint left out of κ (its room below stop_saturated_room) is clipped by limit_output, whose cap keeps
// the stop's power at 0.
void Controller::brake(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::MatrixXd& M_lo, StepState& s, Telemetry& out) noexcept {
  s.scaling = PowerScaling{};
  s.speed_scale = 1.0;
  if (s.gravity_only) {  // no task torque and no brake: the safe stop's damping −B_a(1) q̇, and the barriers keep the
    damping_.torque(1.0, out.damping_torque);  // joints and points in range (a push meets them as in motion)
    out.damping_torque = -out.damping_torque;
    s.damping_power = damping_.power(1.0);
    out.torque_before_tanks = out.damping_torque;
    if (s.barrier) out.torque_before_tanks += barrier_torque_;
    return;
  }
  scratch_.noalias() = M_lo * qd;
  double kappa = std::min(1.0, p.damping_bound) / p.period;
  if (p.torque_limit.size() == n_) {
    for (int i = 0; i < n_; ++i) {
      // The room the brake −κ (M_lo q̇)_i has on joint i: to +lim if it raises the torque, to −lim if it lowers it,
      // from the gravity compensation sent (|g| ≤ lim). A joint with less than stop_saturated_room of its limit
      // there (gravity cut by the limit, the brake pushing the same way) is left to the output stage's clip and its
      // no-power cap instead of holding every other joint's brake at nearly nothing.
      const double g = out.gravity_torque(i), lim = p.torque_limit(i);
      const double room = scratch_(i) < 0.0 ? lim - g : lim + g;
      if (room < stop_saturated_room * lim) continue;
      if (std::abs(scratch_(i)) * kappa > room) kappa = room / std::abs(scratch_(i));
    }
  }
  if (p.torque_rate_limit) {  // a torque falling with the speed at κ|τ| = κ²|M_lo q̇| within the rate limit
    const double most = scratch_.cwiseAbs().maxCoeff();
    if (most > 0.0) kappa = std::min(kappa, std::sqrt(*p.torque_rate_limit / most));
  }
  out.damping_torque = -kappa * scratch_;
  s.damping_power = kappa * qd.dot(scratch_);
  out.torque_before_tanks = out.damping_torque;
  if (s.barrier) out.torque_before_tanks += barrier_torque_;
}

// 7. The tanks gate τ_c into τ_o (out.torque holds τ_o until gravity compensation is added). @return guarded.
bool Controller::gate_tanks(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, const StepState& s,
                            Telemetry& out) noexcept {
  if (!p.tanks) {
    out.torque = out.torque_before_tanks;
    out.status.tank_depleted = (tanks_.energy().array() <= p.tank_epsilon);
    return false;
  }
  damping_.effective_inertia(inertia_);
  // The barriers and the protective stop act with empty tanks: a depleted tank does not fade them (the guard, which
  // keeps every tank from paying beyond what it holds, still acts on the whole torque).
  const Eigen::VectorXd* unfaded = nullptr;
  if (s.braking) {
    unfaded = &out.torque_before_tanks;
  } else if (s.barrier || s.speed_brake) {
    unfaded_.setZero();
    if (s.barrier) unfaded_ = barrier_torque_;
    if (s.speed_brake) unfaded_ += speed_brake_torque_;
    unfaded = &unfaded_;
  }
  return tanks_.gate(out.torque_before_tanks, qd, inertia_, p.tank_epsilon, p.period, DepletedLaw::fade, out.torque,
                     out.status.tank_depleted, p.position_noise, unfaded);
}

// 8b. The most the held τ_o can do over the guard's horizon h on any plant at least as heavy as M_lo (convex in
// the time held: its largest value on [0, h] is at an end): max(0, τᵀq̇ h + ½ h² τᵀM_lo⁻¹τ) + 2δ Σ|τ|, with
// τᵀM_lo⁻¹τ = ‖L⁻¹τ‖² from the damping stage's factor; per joint with (M_lo⁻¹)_nn. Checked by the next step (1b).
void Controller::foresee_work(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd,
                              const Eigen::VectorXd& tau) noexcept {
  const double h = tank_guard_horizon * p.period, noise = 2.0 * p.position_noise + h * p.velocity_noise;
  const Eigen::MatrixXd& Linv = damping_.inverse_factor();
  damping_.effective_inertia(inertia_);
  double quadratic = 0.0, linear = 0.0, margin = 0.0, absolute = 0.0;
  for (int i = 0; i < n_; ++i) {
    double y = 0.0;  // (L⁻¹τ)_i: L⁻¹ is lower triangular
    for (int j = 0; j <= i; ++j) y += Linv(i, j) * tau(j);
    quadratic += y * y;
    linear += tau(i) * qd(i);
    absolute += std::abs(tau(i) * qd(i));
    margin += noise * std::abs(tau(i));
  }
  // Per joint, the acceleration (M_p⁻¹τ)_n of any plant M_p ≥ M_lo is at most √((M_lo⁻¹)_nn · τᵀM_lo⁻¹τ) (Cauchy-
  // Schwarz in the M_p⁻¹ inner product, and M_p⁻¹ ≤ M_lo⁻¹): the other joints' coupling included.
  for (int i = 0; i < n_; ++i) {
    const double reach = 0.5 * h * h * std::abs(tau(i)) * std::sqrt(quadratic / inertia_(i));
    foreseen_joint_work_(i) = std::max(0.0, tau(i) * qd(i) * h + reach) + noise * std::abs(tau(i));
    foresight_joint_scale_(i) = std::abs(tau(i) * qd(i)) * h + reach;
  }
  foreseen_work_ = std::max(0.0, linear * h + 0.5 * h * h * quadratic) + margin;
  foresight_scale_ = absolute * h + 0.5 * h * h * quadratic;
  qd_previous_ = qd;  // the velocity the period went in with
  has_foresight_ = true;
}

// 8c. What a protective stop started now would need at most (stop_bound), from this step's M, M_lo and limits.
void Controller::bound_stop(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, const StepState& s,
                            Telemetry& out) noexcept {
  const Eigen::MatrixXd& M_lo = *mass_lo_;
  const Eigen::MatrixXd& Linv = damping_.inverse_factor();
  double Phi = 0.0;  // tr(J_v M_lo⁻¹ J_vᵀ) = ‖L⁻¹ J_vᵀ‖_F²
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < n_; ++i) {
      double y = 0.0;
      for (int j = 0; j <= i; ++j) y += Linv(i, j) * data_.jacobian(c, j);
      Phi += y * y;
    }
  }
  damping_.effective_inertia(inertia_);  // 1/(M_lo⁻¹)_nn
  double spread = 0.0;                   // Σ_n D_n (M_lo⁻¹)_nn, D = diag(M − M_lo)
  for (int i = 0; i < n_; ++i) spread += std::max(0.0, data_.mass_matrix(i, i) - M_lo(i, i)) / inertia_(i);
  const double rho = 1.0 / (1.0 + spread), r = std::min(1.0, p.damping_bound);
  const bool limited = p.torque_limit.size() == n_;
  double a = kInf, b = kInf, ramp = 0.0;
  if (p.torque_rate_limit) {  // the law's first κ and the ramp to its torque from the one just computed
    scratch_.noalias() = M_lo * qd;
    const double rate = *p.torque_rate_limit, most = scratch_.cwiseAbs().maxCoeff();
    const double kappa = most > 0.0 ? std::min(r / p.period, std::sqrt(rate / most)) : r / p.period;
    double widest = 0.0;
    for (int i = 0; i < n_; ++i) {
      const double room = limited ? std::max(0.0, p.torque_limit(i) - std::abs(out.gravity_torque(i))) : kInf;
      ramp = std::max(ramp, (std::abs(out.torque(i)) + std::min(room, kappa * std::abs(scratch_(i)))) / rate);
      widest = std::max(widest, std::sqrt(M_lo(i, i)));
    }
    b = std::sqrt(rate / widest);
  }
  if (limited) {
    for (int i = 0; i < n_; ++i)
      a = std::min(a, std::max(0.0, p.torque_limit(i) - std::abs(out.gravity_torque(i))) / std::sqrt(M_lo(i, i)));
  }
  const StopBound bound =
      stop_bound(s.full_kinetic_energy, Phi, rho, a, b, r, p.period, p.stop_rest_speed, ramp, p.P_max);
  out.stop_time_bound = bound.time;
  out.stop_distance_bound = bound.distance;
  // At rest once ½ q̇ᵀMq̇ ≤ the rest energy; with velocity_noise δ, measured velocities within δ of the true ones
  // on each joint add at most δ √(½ 1ᵀ|M|1) to √(½ q̇ᵀMq̇): rest is then declared there (below it no measurement can
  // tell rest from motion, and a brake on the noise would never end).
  stop_rest_energy_ = bound.rest_energy;
  if (p.velocity_noise > 0.0) {
    const double noise = p.velocity_noise * std::sqrt(0.5 * data_.mass_matrix.cwiseAbs().sum());
    stop_rest_energy_ = (std::sqrt(stop_rest_energy_) + noise) * (std::sqrt(stop_rest_energy_) + noise);
  }
}

// 9. The collision estimate along the tip's motion (or, at rest, the spring's push), for the body region.
void Controller::estimate_collision(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                    Telemetry& out) noexcept {
  Eigen::Vector3d v;  // the tip's linear velocity J_v q̇
  dense::with_dof(n_, [&](auto size) {
    dense::rows_product<3, decltype(size)::value>(data_.jacobian.data(), 6, n_, qd.data(), v.data());
  });
  const Eigen::Vector3d force = data_.tip_pose.topLeftCorner<3, 3>() * out.spring_wrench.tail<3>();
  out.tip_speed = v.norm();
  out.reflected_mass = out.collision_energy = out.collision_force = 0.0;
  Eigen::Vector3d u;
  if (out.tip_speed > 1e-4)
    u = v / out.tip_speed;
  else if (force.norm() > 1e-9)
    u = force.normalized();
  else
    return;
  if (p.kinetic_energy_includes_armature && damping_on_model_mass_) {  // the damping stage's factor of this M
    out.reflected_mass = reflected_mass_.along_factored(damping_.inverse_factor(), data_.jacobian.topRows<3>(), u);
  } else {
    energy_mass_ = data_.mass_matrix;
    if (!p.kinetic_energy_includes_armature) energy_mass_.diagonal() -= model_->armature();
    out.reflected_mass = reflected_mass_.along(energy_mass_, data_.jacobian.topRows<3>(), u);
  }
  const double mu =
      p.body_region.empty() ? out.reflected_mass : iso15066::reduced_mass(p.body_region, out.reflected_mass);
  out.collision_energy = 0.5 * mu * out.tip_speed * out.tip_speed;
  out.collision_force = iso15066::contact_force(p.body_region, out.collision_energy);
}

// 10. At rest, the observer's steady external force along gravity is the weight carried beyond the declared payload.
void Controller::check_payload(const ControllerParams& p, Telemetry& out) noexcept {
  const ContactParams& c = p.contact;
  out.status.payload_mismatch = false;
  const Eigen::Vector3d& g = model_->gravity();
  const double g_norm = g.norm();
  if (!(c.observer_gain > 0.0) || !(g_norm > 0.0)) {
    out.payload_error_N = kNaN;
    rest_time_ = 0.0;
    return;
  }
  const Eigen::Vector3d f = data_.tip_pose.topLeftCorner<3, 3>() * out.external_wrench.tail<3>();
  out.payload_error_N = f.dot(g) / g_norm;
  rest_time_ = out.tip_speed < c.rest_speed ? rest_time_ + p.period : 0.0;
  out.status.payload_mismatch = c.payload_threshold && rest_time_ >= c.payload_settle_time &&
                                std::abs(out.payload_error_N) > *c.payload_threshold;
}

// The record of a step that did not fault.
void Controller::report(const StepState& s, Telemetry& out) noexcept {
  const bool stop = s.braking || s.gravity_only;  // the stop's braking is not the damping law: no β, no bound acting
  const double beta = s.scaling.damping_scale, damping_power = s.damping_power;
  const double requested = stop ? damping_power : beta * damping_.requested_power();
  const double spring_scale = s.lambda * s.scaling.spring_scale * s.speed_scale;
  out.kinetic_energy = s.T_k;
  out.initial_potential_energy = s.V_initial;
  out.potential_energy = spring_scale * s.V_initial;
  out.posture_energy = spring_scale * s.V_posture;
  out.total_energy = s.T_k + spring_scale * s.V_initial + s.V_barrier;
  out.barrier_energy = s.V_barrier;
  out.speed_scale = s.speed_scale;
  out.energy_scale = spring_scale;
  out.damping_scale = beta;
  out.damping_power = damping_power;
  out.damping_cap_ratio = requested > 0.0 ? damping_power / requested : 1.0;
  out.controller_power = s.scaling.spring_scale * s.spring_power - damping_power + s.barrier_power;
  out.delivered_power = s.delivered_power;
  out.position_error = s.H_tv.topRightCorner<3, 1>().norm();
  out.orientation_error = rotation_angle(s.H_tv.topLeftCorner<3, 3>());
  out.spring_wrench = spring_scale * s.W_initial;
  out.tip_pose = data_.tip_pose;
  out.status.energy_limit_active = spring_scale < 1.0;
  out.status.power_limit_active = beta > 1.0;
  out.status.damping_capped = !stop && damping_.capped(beta);
  out.status.speed_limit_active = s.speed_scale < 1.0;
  out.status.spring_power_limited = s.scaling.spring_scale < 1.0;
  out.status.tank_guard_active = s.guarded;
  // tr R ≈ −1 only within a few 1e-5 rad of π: the saddle's test (an acos and a product) runs only there.
  out.status.rotational_saddle =
      s.H_tv.topLeftCorner<3, 3>().trace() < -1.0 + 1e-9 && spring_.at_rotational_saddle(s.H_tv);
  out.status.fault = false;
  out.status.fault_code = Fault::none;
}

void Controller::limit_output(const ControllerParams& p, const Eigen::Ref<const Eigen::VectorXd>& qd, double T_k,
                              double E_max, double P_max, bool braking, Telemetry& out) noexcept {
  StepStatus& s = out.status;
  s.torque_rate_limit_active = s.torque_limit_active = s.delivered_power_limited =
      false;  // gravity_limited: send_gravity
  clip_to_limits(p, p.torque_rate_limit.has_value(), out);
  double cap = kInf;
  if (p.power_limit) cap = P_max;
  if (p.energy_limit && T_k >= E_max) cap = std::min(cap, 0.0);  // λ = 0: no power into the arm
  if (braking) cap = std::min(cap, 0.0);                         // a protective stop never delivers power
  if (cap < kInf) s.delivered_power_limited = limit_delivered_power(out.torque, qd, lower_, upper_, cap).acted;
}

// The box of τ_o per joint, into lower_ and upper_, and τ_o clipped to it (flagging which limit clipped): the rate
// limit around the last τ_o sent (when `rate`), and the torque limit less the gravity compensation sent.
void Controller::clip_to_limits(const ControllerParams& p, bool rate, Telemetry& out) noexcept {
  StepStatus& s = out.status;
  const bool torque = p.torque_limit.size() == n_;
  const double step_max = rate ? *p.torque_rate_limit * p.period : kInf;
  for (int i = 0; i < n_; ++i) {
    // The box of τ_o: the rate limit around the last τ_o sent, and the torque limit less gravity compensation.
    double lo = rate ? output_previous_(i) - step_max : -kInf, hi = rate ? output_previous_(i) + step_max : kInf;
    bool lo_rate = rate, hi_rate = rate;
    if (torque) {
      const double g = out.gravity_torque(i), lim = p.torque_limit(i);  // |g| ≤ lim (send_gravity)
      const double lo_t = -lim - g, hi_t = lim - g;
      if (lo_t > lo) lo = lo_t, lo_rate = false;
      if (hi_t < hi) hi = hi_t, hi_rate = false;
      if (lo > hi) {  // the rate box lies outside the torque limit's: the torque limit has priority
        lo = hi = (output_previous_(i) + step_max < lo_t) ? lo_t : hi_t;
        lo_rate = hi_rate = false;
      }
    }
    double& tau = out.torque(i);
    if (tau < lo) {
      tau = lo;
      (lo_rate ? s.torque_rate_limit_active : s.torque_limit_active) = true;
    } else if (tau > hi) {
      tau = hi;
      (hi_rate ? s.torque_rate_limit_active : s.torque_limit_active) = true;
    }
    lower_(i) = lo;
    upper_(i) = hi;
  }
}

void Controller::record(const Eigen::Ref<const Eigen::VectorXd>& q, Telemetry& out) noexcept {
  const ControllerParams& p = params();
  out.tank_energy = tanks_.energy();
  out.tank_deficit = tanks_.deficit();
  out.total_tank_deficit = tanks_.total_deficit();
  out.total_tank_energy = tanks_.total_energy();
  out.task_energy_rate = task_rate_.rate(p.tank_policy == TankPolicy::shared);
  out.budget_remaining =
      p.tank_policy == TankPolicy::budgeted ? std::max(0.0, p.tank_budget - tanks_.budget_spent()) : 0.0;
  out.refill_power = refill_ / p.period;
  out.delivered_energy = delivered_energy_;
  out.unforeseen_work = unforeseen_work_;
  out.inertia_mismatch_joint = inertia_mismatch_joint_;
  out.overdraft_joint = overdraft_joint_;
  out.status.inertia_fallback = inertia_fallback_;
  out.status.stopping = stop_phase_ == StopPhase::braking;
  out.status.protective_stop = stop_phase_ != StopPhase::none;
  output_previous_ = out.torque - out.gravity_torque;
  sent_previous_ = out.torque;
  ++steps_since_reset_;
  out.status.contact = contact_reaction_.contact();
  out.status.contact_reaction_active =
      contact_reaction_.latched() ||
      (contact_reaction_.contact() && p.contact.reaction == ContactReaction::lower_limits);
  out.contact_time = contact_reaction_.contact_time();
  q_previous_ = q;
  has_previous_ = true;
  bill_previous_ = p.tanks && !out.status.fault;
}

// Longer than 60 lines: the protective stop writes every telemetry field in one place, so that
// reading it shows that no field of a fault step is left over from the last good step.
// NOLINTNEXTLINE(readability-function-size)
void Controller::fault_step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                            Fault why, Telemetry& out) noexcept {
  const ControllerParams& p = params();
  if (why != Fault::no_reference) latched_ = why;
  observer_.reset();  // the observer starts again at the next good step
  rest_time_ = 0.0;
  out.payload_error_N = kNaN;
  out.external_torque.setZero();
  out.external_wrench.setZero();
  StepStatus& s = out.status;
  s.energy_limit_active = s.power_limit_active = s.damping_capped = s.spring_power_limited = false;
  s.delivered_power_limited = s.tank_guard_active = s.torque_limit_active = s.torque_rate_limit_active = false;
  s.gravity_limited = s.rotational_saddle = s.payload_mismatch = false;
  s.joint_limit_active = s.zone_active = s.speed_limit_active = false;
  out.barrier_energy = 0.0;
  out.speed_scale = 1.0;
  out.stop_time_bound = out.stop_distance_bound = kNaN;
  s.fault = true;
  s.fault_code = why;
  const bool q_ok = q.size() == n_ && q.allFinite(), qd_ok = qd.size() == n_ && qd.allFinite();
  out.kinetic_energy = out.initial_potential_energy = kNaN;
  out.position_error = out.orientation_error = kNaN;
  out.tip_speed = out.reflected_mass = out.collision_energy = out.collision_force = kNaN;
  out.tip_pose.setConstant(kNaN);
  out.damping_power = 0.0;
  out.damping_cap_ratio = 1.0;
  out.spring_wrench.setZero();
  out.gravity_torque.setZero();
  out.damping_torque.setZero();
  if (q_ok && data_.compute_all(q) && data_.tip_pose.allFinite()) {
    out.tip_pose = data_.tip_pose;
    if (has_reference_ && reference_fault_ == Fault::none) {
      const Eigen::Matrix4d H_tv = reference_inverse_ * data_.tip_pose;
      out.position_error = H_tv.topRightCorner<3, 1>().norm();
      out.orientation_error = rotation_angle(H_tv.topLeftCorner<3, 3>());
      out.initial_potential_energy = spring_.energy(H_tv);
    }
    if (data_.gravity_torques.allFinite()) send_gravity(p, out);
    // The safe stop's damping: B̄ at β = 1 bounded for the sampled loop on the links alone (no armature, no
    // payload), so that it removes energy from any plant at least as heavy as the links.
    bool stop_ready = qd_ok && stop_data_.compute_all(q);
    if (stop_ready) {
      bound_mass_ = stop_data_.mass_matrix;
      bound_mass_.diagonal() -= model_->armature();
      stop_ready = prepare_damping(bound_mass_, qd, p);
      damping_on_model_mass_ = false;
    }
    if (stop_ready) {
      out.kinetic_energy = kinetic_energy(full_kinetic_energy(qd), qd);
      damping_.torque(1.0, out.damping_torque);
      out.damping_torque = -out.damping_torque;
      out.damping_power = damping_.power(1.0);
      const double requested = damping_.requested_power();
      out.damping_cap_ratio = requested > 0.0 ? out.damping_power / requested : 1.0;
      s.damping_capped = damping_.capped(1.0);
      if (!out.damping_torque.allFinite()) out.damping_torque.setZero();
      estimate_collision(p, qd, out);  // the arm may still move: along its velocity
    }
  }
  out.torque_before_tanks = out.damping_torque;
  out.torque = out.damping_torque;
  has_foresight_ = false;
  if (why == Fault::no_reference) {
    limit_output(p, qd, 0.0, p.E_max, p.P_max, false,
                 out);  // not latched (q̇ was checked before): the rate limit still holds
  } else if (p.torque_limit.size() == n_) {
    clip_to_limits(p, false, out);  // latched: the torque limit only (the controller's part drops at once)
    // A joint clipped out of the coupled brake −B_a q̇ can leave the rest delivering power: the stop delivers none.
    if (qd_ok && s.torque_limit_active)
      s.delivered_power_limited = limit_delivered_power(out.torque, qd, lower_, upper_, 0.0).acted;
  }
  out.delivered_power = qd_ok ? out.torque.dot(qd) : kNaN;
  out.torque += out.gravity_torque;
  out.potential_energy = out.posture_energy = 0.0;
  out.total_energy = out.kinetic_energy;
  out.energy_scale = 0.0;
  out.damping_scale = 1.0;
  out.controller_power = qd_ok ? out.torque_before_tanks.dot(qd) : kNaN;
  s.tank_depleted = (tanks_.energy().array() <= p.tank_epsilon);
  // Nothing passed through the tanks: the next charge must not bill this period (the tanks are frozen).
  if (q_ok)
    record(q, out);
  else
    record(q_previous_, out);
  has_previous_ = q_ok;
}

}  // namespace seaic
