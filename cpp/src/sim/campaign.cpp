#include "seaic/sim/campaign.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "seaic/checks.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/control/monitor_config.hpp"
#include "seaic/errors.hpp"
#include "seaic/model/algorithms.hpp"
#include "seaic/safety/energy_monitor.hpp"
#include "seaic/safety/invariants.hpp"
#include "seaic/sim/exact_plant.hpp"

namespace seaic {

void EpisodeSpec::validate(int dof) const {
  params.validate(dof);
  if (q0.size() != dof) throw InvalidParameter("q0", "expected " + std::to_string(dof) + " values");
  if (!q0.allFinite()) throw InvalidParameter("q0", "must be finite");
  if (qd0.size() != 0 && (qd0.size() != dof || !qd0.allFinite()))
    throw InvalidParameter("qd0", "expected " + std::to_string(dof) + " finite values (or none)");
  checks::positive(duration, "duration", "s");
  if (duration / params.period > 1e9)
    throw InvalidParameter("duration", "must be at most 1e9 control periods (" + std::to_string(1e9 * params.period) +
                                           " s at this period)");
  if (substeps < 1 || substeps > 1000) throw InvalidParameter("substeps", "must be in 1..1000");
  if (reference_times.size() != reference_poses.size())
    throw InvalidParameter("reference_times", "needs one pose per time (reference_poses)");
  for (std::size_t i = 0; i < reference_times.size(); ++i) {
    if (!std::isfinite(reference_times[i]) || (i > 0 && !(reference_times[i] > reference_times[i - 1])))
      throw InvalidParameter("reference_times", "must be finite and increasing");
    if (Controller::check_reference(reference_poses[i]) != Fault::none)
      throw InvalidParameter("reference_poses", "entry " + std::to_string(i) + " is not a rigid transform");
  }
  if (!sway_amplitude.allFinite()) throw InvalidParameter("sway_amplitude", "must be finite");
  checks::positive(sway_period, "sway_period", "s");
  for (const Push& p : pushes)
    if (!std::isfinite(p.start) || !(p.end > p.start) || !p.force.allFinite())
      throw InvalidParameter("pushes", "each needs finite start < end and a finite force");
  checks::non_negative(noise_q, "noise_q", "rad");
  checks::non_negative(noise_qd, "noise_qd", "rad/s");
  if (!(drop_probability >= 0.0 && drop_probability < 1.0))
    throw InvalidParameter("drop_probability", "must be in [0, 1)");
  if (!(jitter >= 0.0 && jitter < 1.0)) throw InvalidParameter("jitter", "must be in [0, 1)");
  if (!std::isfinite(fault_power)) throw InvalidParameter("fault_power", "must be finite");
  if (!std::isnan(stop_time) && !(std::isfinite(stop_time) && stop_time >= 0.0))
    throw InvalidParameter("stop_time", "must be a time >= 0 s, or NaN for none");
  if (stop_category != 1 && stop_category != 2) throw InvalidParameter("stop_category", "must be 1 or 2");
  if (!std::isnan(resume_time) && !(std::isfinite(resume_time) && resume_time > stop_time))
    throw InvalidParameter("resume_time", "must be a time after stop_time, or NaN for never");
}

namespace {

// The episode's state and checks, one period at a time.
class Episode {
 public:
  Episode(const RobotModel& model, const EpisodeSpec& spec, const RobotModel& plant, EpisodeTrace* trace)
      : trace_(trace),
        spec_(spec),
        n_(model.dof()),
        model_(std::make_shared<const RobotModel>(model)),
        controller_(model_, spec.params),
        monitor_(model_, monitor_config(spec.params)),
        plant_(plant, spec.gravity),
        data_(*model_),
        rng_(spec.noise_seed),
        tau_(Eigen::VectorXd::Zero(n_)),
        tau_ext_(Eigen::VectorXd::Zero(n_)),
        q_meas_(Eigen::VectorXd::Zero(n_)),
        qd_meas_(Eigen::VectorXd::Zero(n_)),
        q_true_(Eigen::VectorXd::Zero(n_)),
        tau_o_held_(Eigen::VectorXd::Zero(n_)),
        gravity_cut_(Eigen::VectorXd::Zero(n_)),
        tau_o_(Eigen::VectorXd::Zero(n_)),
        tau_o_previous_(Eigen::VectorXd::Zero(n_)),
        crossed_guarded_(VectorXb::Constant(n_, false)) {
    for (std::size_t i = 0; i < spec.params.zones.size(); ++i)
      for (const std::string& link : spec.params.zones[i].frames)
        zone_frames_.emplace_back(i, model_->link_frame(link));  // the controller checked the names
    if (spec.coulomb.size() != 0 || spec.viscous.size() != 0)
      plant_.set_friction(spec.coulomb.size() ? spec.coulomb : Eigen::VectorXd::Zero(1),
                          spec.viscous.size() ? spec.viscous : Eigen::VectorXd::Zero(1));
    plant_.set_payload(spec.plant_payload ? *spec.plant_payload : spec.params.payload);
    data_.set_payload(spec.params.payload);  // the controller's Ĝ (gravity_cut_); kinematics are the same
    plant_.q = spec.q0;
    plant_.qd = spec.qd0.size() ? spec.qd0 : Eigen::VectorXd::Zero(n_);
    start_pose_ = forward_kinematics(*model_, data_, spec.q0);
    Eigen::VectorXd H0(n_);
    spec.params.initial_tank_energies(H0);
    initial_total_ = H0.sum();  // the reservoir's energy under shared, the sum of the tanks otherwise
  }

  // Longer than 60 lines: one period of the episode in the order it happens (measure, drop,
  // controller, monitor, checks, plant), each stage a line or a call; split, the order would be spread over files.
  // NOLINTNEXTLINE(readability-function-size)
  EpisodeResult run() {
    const double dt = spec_.params.period;
    const auto steps = static_cast<std::int64_t>(std::llround(spec_.duration / dt));
    controller_.set_reference(reference(0.0));
    controller_.reset(plant_.q);
    monitor_.reset(plant_.q);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    double time = 0.0, error_sum = 0.0;
    for (std::int64_t k = 0; k < steps; ++k) {
      measure();
      q_true_ = plant_.q;
      const double plant_T = plant_.kinetic_energy();
      r_.max_plant_kinetic_energy = std::max(r_.max_plant_kinetic_energy, plant_T);
      request_stop(time, dt);
      measure_stop(time);
      const bool dropped = spec_.drop_probability > 0.0 && u01(rng_) < spec_.drop_probability;
      if (!dropped) {
        controller_.set_reference(reference(time));
        const Eigen::VectorXd& out = controller_.step(q_meas_, qd_meas_);
        tau_ = out;
        // The gravity compensation a torque limit cut off (Ĝ at the measured q less what was sent), held with τ.
        const Telemetry& sent = controller_.telemetry();
        if (sent.status.gravity_limited && data_.compute_all(q_meas_) && data_.gravity_torques.allFinite())
          gravity_cut_ = data_.gravity_torques - sent.gravity_torque;
        else
          gravity_cut_.setZero();
        const double speed2 = qd_meas_.squaredNorm();
        if (spec_.fault_power != 0.0 && speed2 > 1e-12) tau_ += (spec_.fault_power / speed2) * qd_meas_;
      }
      // The monitor sees what the controller measured and what the drive sends (a safety PLC on the same
      // encoders); a dropped period is not a step of the controller: its energy and power are not checked.
      if (spec_.monitor) {
        // A step the torque-rate limit held is not held to the power limits (their documented exception: the
        // runner measures it as rate_held_excess), by the monitor either.
        const bool held = !dropped && rate_held(controller_.telemetry().status);
        monitor_.arm(spec_.params.energy_limit && !dropped && !held, spec_.params.power_limit && !dropped && !held);
        if (dropped) monitor_.mark_held();
        const Telemetry& tel = controller_.telemetry();  // the stored energy: the springs' and the barriers'
        monitor_.update(time, q_meas_, qd_meas_, tau_, tel.potential_energy + tel.barrier_energy);
      }
      if (!dropped) {
        check(time);
        check_plant(time, plant_T);
        check_safety_functions(time);
        check_stop(time);
        stretched_ = false;
      } else {
        stretched_ = true;
      }
      error_sum += controller_.telemetry().position_error;
      if (trace_ != nullptr) record(time, dropped);
      const double h = dt * (1.0 + (spec_.jitter > 0.0 ? spec_.jitter * (2.0 * u01(rng_) - 1.0) : 0.0));
      if (!plant_.advance(tau_, h, spec_.substeps, tau_ext_, tip_force(time))) {
        violate(time, "the plant failed (singular M or a non-finite state)");
        break;
      }
      if (h > dt * (1.0 + 1e-12)) stretched_ = true;
      if (stop_measuring_) r_.stop_distance += stop_speed_ * h;   // the TCP's path, at the period's initial speed
      gravity_cut_work_ -= gravity_cut_.dot(plant_.q - q_true_);  // the work of −(Ĝ − Ĝ_sent) on the plant
      if (after_fault_) {  // the work of the controller's part of the held torque, on the true increment
        r_.stop_work += tau_o_held_.dot(plant_.q - q_true_);
        if (r_.stop_work > 0.05) violate(time, "the stop did more than 0.05 J of work on the plant after the fault");
      }
      time += h;
      ++r_.steps;
    }
    const MonitorReport& m = monitor_.report();
    // The monitor's energy count also sees energy that pushes put into the arm (T ≥ E_max is then not the
    // controller's doing; check() holds the controller to its part): its power and tank counts are violations.
    // After an expected overdraft stop the monitor's ledger is short by that deficit for good: its tank count from
    // the period the overdraft began is the same event, not another violation.
    const bool tank_expected = m.tank.count > 0 && m.tank.first_time >= expected_overdraft_from_ - 1e-12;
    r_.monitor_violations = m.power.count + (tank_expected ? 0 : m.tank.count);
    if (r_.monitor_violations > 0 && !r_.violated)
      violate(m.power.count ? m.power.first_time : m.tank.first_time, "the independent monitor counted violations");
    r_.mean_position_error = r_.steps ? error_sum / static_cast<double>(r_.steps) : 0.0;
    if (stop_measuring_) {  // the episode ended before the TCP came to rest
      r_.stop_distance = std::numeric_limits<double>::quiet_NaN();
      if (r_.stop_judged && time - stop_origin_ > r_.stop_time_bound && !r_.violated)
        violate(time, "the protective stop not at rest within its reported time bound");
    }
    return r_;
  }

 private:
  // One row of the trace (EpisodeTrace): the plant's true state, what was applied, the controller's telemetry.
  void record(double time, bool dropped) {
    EpisodeTrace& tr = *trace_;
    const Telemetry& tel = controller_.telemetry();
    tr.time.push_back(time);
    for (int i = 0; i < n_; ++i) {
      tr.q.push_back(q_true_(i));
      tr.qd.push_back(plant_.qd(i));
      tr.torque.push_back(tau_(i));
      tr.tank_energy.push_back(tel.tank_energy(i));
    }
    const Eigen::Matrix4d H = reference(time);
    tr.reference.insert(tr.reference.end(), H.data(), H.data() + 16);
    const Eigen::Vector3d f = tip_force(time);
    tr.tip_force.insert(tr.tip_force.end(), f.data(), f.data() + 3);
    for (auto [column, value] : {std::pair{&tr.total_energy, tel.total_energy},
                                 {&tr.kinetic_energy, tel.kinetic_energy},
                                 {&tr.potential_energy, tel.potential_energy},
                                 {&tr.controller_power, tel.controller_power},
                                 {&tr.delivered_power, tel.delivered_power},
                                 {&tr.energy_scale, tel.energy_scale},
                                 {&tr.damping_scale, tel.damping_scale},
                                 {&tr.total_tank_energy, tel.total_tank_energy},
                                 {&tr.total_tank_deficit, tel.total_tank_deficit},
                                 {&tr.position_error, tel.position_error}})
      column->push_back(value);
    for (auto [column, flag] : {std::pair{&tr.fault, tel.status.fault},
                                {&tr.dropped, dropped},
                                {&tr.contact, tel.status.contact},
                                {&tr.protective_stop, tel.status.protective_stop},
                                {&tr.energy_limit_active, tel.status.energy_limit_active},
                                {&tr.power_limit_active, tel.status.power_limit_active}})
      column->push_back(flag ? 1 : 0);
  }

  Eigen::Matrix4d reference(double t) const {
    Eigen::Matrix4d H = start_pose_;
    for (std::size_t i = 0; i < spec_.reference_times.size() && spec_.reference_times[i] <= t; ++i)
      H = spec_.reference_poses[i];
    H.topRightCorner<3, 1>() += spec_.sway_amplitude * std::sin(2.0 * M_PI * t / spec_.sway_period);
    return H;
  }

  // The torque-rate limit bounded this step's output: it clipped a joint, or it bounded the box in which the
  // delivered-power guard lowered the joints delivering power.
  bool rate_held(const StepStatus& st) const {
    return spec_.params.torque_rate_limit.has_value() && (st.torque_rate_limit_active || st.delivered_power_limited);
  }

  // The plant's side of the stop and of the energy limit (model error), after check() on a controller step.
  void check_plant(double t, double plant_T) {
    const Telemetry& tel = controller_.telemetry();
    const ControllerParams& p = spec_.params;
    if (tel.status.inertia_fallback && r_.inertia_fallback_time < 0) r_.inertia_fallback_time = t;
    const bool latched = tel.status.fault && tel.status.fault_code != Fault::no_reference;
    if (latched && !after_fault_) {
      after_fault_ = true;
      fault_time_ = t;
      r_.first_fault = to_string(tel.status.fault_code);
      r_.first_fault_time = t;
      kinetic_at_fault_ = plant_T;
      cut_work_at_fault_ = gravity_cut_work_;
      r_.kinetic_rise_after_fault = 0.0;
    }
    if (after_fault_) tau_o_held_ = tel.torque - tel.gravity_torque;
    const bool pushed = push_after(after_fault_ ? fault_time_ : 0.0);
    // Where a torque limit cut gravity compensation the arm is left to the part cut (status.gravity_limited,
    // documented): the plant's kinetic energy is judged less the work of that part (gravity_cut_work_); the
    // controller's own part is held to its limits as everywhere (check(): the monitor subtracts the gravity
    // compensation a drive can send).
    if (after_fault_ && tel.status.gravity_limited) gravity_cut_after_fault_ = true;
    const double own_T = plant_T - (gravity_cut_work_ - (after_fault_ ? cut_work_at_fault_ : 0.0));
    if (after_fault_) {
      r_.kinetic_rise_after_fault = std::max(r_.kinetic_rise_after_fault, plant_T - kinetic_at_fault_);
      if (t >= fault_time_ + 2.0 - 1e-9 && r_.kinetic_2s_after_fault < 0.0) r_.kinetic_2s_after_fault = plant_T;
      if (spec_.plant_gravity_exact && !pushed) {
        if (own_T > kinetic_at_fault_ + 0.05) violate(t, "the plant's kinetic energy rose 0.05 J after the fault");
        // An arm whose gravity is cut is never at rest (the plant has no end stops).
        if (!gravity_cut_after_fault_ && t >= fault_time_ + 2.0 - 1e-9 && t < fault_time_ + 2.0 + p.period &&
            plant_T >= 1e-3)
          violate(t, "the plant still holds 1e-3 J 2 s after the fault");
      }
    } else if (p.energy_limit && spec_.plant_within_declared && spec_.plant_gravity_exact && !pushed &&
               spec_.plant_not_heavier && spec_.noise_qd == 0.0 && own_T > 1.02 * p.E_max) {
      violate(t, "the plant's kinetic energy above 1.02 E_max");
    }
  }

  // The safety functions on the plant's own state (the controller's model gives its kinematics: the plant differs
  // in inertia only), until the first fault (the stop keeps no barrier).
  void check_safety_functions(double t) {
    const ControllerParams& p = spec_.params;
    if (after_fault_) return;
    // The barriers' and the speed limit's promises assume exact gravity compensation and a plant as heavy as declared.
    // The tanks' guard and the torque limit have priority over a barrier (documented): where either cut this step's
    // torque (a tank that cannot pay what the held torque may draw, its position-noise margin included; a push that
    // needs more than a joint may give) a barrier may give way.
    const bool judged = spec_.plant_within_declared && spec_.plant_gravity_exact;
    const StepStatus& status = controller_.telemetry().status;
    const bool guarded = status.tank_guard_active || status.torque_limit_active || status.gravity_limited;
    if (p.joint_limit_margin > 0.0) {
      // A joint that crossed on a step where a limit had priority is judged again once it is back in its range: its
      // way back (under a rate limit, say) is not a crossing of its own.
      double past = -std::numeric_limits<double>::infinity();
      bool crossed = false;
      for (int i = 0; i < n_; ++i) {
        const double beyond =
            std::max(plant_.q(i) - model_->upper_limits()(i), model_->lower_limits()(i) - plant_.q(i));
        past = std::max(past, beyond);
        const bool out = beyond > 0.0;
        if (!out) crossed_guarded_(i) = false;
        if (out && guarded) crossed_guarded_(i) = true;
        crossed |= out && !crossed_guarded_(i);
      }
      r_.joint_limit_excess = std::isnan(r_.joint_limit_excess) ? past : std::max(r_.joint_limit_excess, past);
      if (crossed && judged && !guarded) violate(t, "a joint past its URDF limit");
    }
    if (p.zones.empty() && !p.tcp_speed_limit) return;
    data_.compute_all(plant_.q);
    const Eigen::Matrix3d R = data_.tip_pose.topLeftCorner<3, 3>();
    const Eigen::Vector3d origin = data_.tip_pose.topRightCorner<3, 1>();
    const bool pushed = !spec_.pushes.empty();
    for (const Zone& zone : p.zones) {
      const std::size_t count = zone.points.empty() ? 1 : zone.points.size();
      for (std::size_t j = 0; j < count; ++j)
        judge_zone_point(zone,
                         origin + (zone.points.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(R * zone.points[j])),
                         t, judged && !pushed && !guarded);
    }
    for (const auto& [zone, frame] : zone_frames_) {  // the link frames the zones list, on the plant's q
      Eigen::Matrix4d H;
      data_.frame_pose(frame.segment, frame.in_segment, H);
      judge_zone_point(p.zones[zone], H.topRightCorner<3, 1>(), t, judged && !pushed && !guarded);
    }
    if (p.tcp_speed_limit) {
      const double over = (data_.jacobian.topRows<3>() * plant_.qd).norm() - *p.tcp_speed_limit;
      if (over <= 0.0) speed_armed_ = true;
      if (speed_armed_) {
        r_.speed_excess = std::isnan(r_.speed_excess) ? over : std::max(r_.speed_excess, over);
        if (over > 5e-3 && judged && !pushed && spec_.noise_qd == 0.0 && !p.torque_rate_limit)
          violate(t, "the TCP more than 5 mm/s above tcp_speed_limit");
      }
    }
  }

  // How far x is beyond each face of `zone` (zone_excess), and a violation past 5 mm where `held`.
  void judge_zone_point(const Zone& zone, const Eigen::Vector3d& x, double t, bool held) {
    for (int i = 0; i < zone.faces(); ++i) {
      Eigen::Vector3d n, p0;
      zone.face(i, n, p0);
      const double beyond = -(x - p0).dot(n);
      r_.zone_excess = std::isnan(r_.zone_excess) ? beyond : std::max(r_.zone_excess, beyond);
      if (beyond > 5e-3 && held) violate(t, "a point more than 5 mm beyond a zone");
    }
  }

  // The protective stop of the spec: requested (and resumed) at its times; the bounds reported by the last step
  // before it began are the ones it is held to, from that step's time on.
  void request_stop(double t, double dt) {
    if (!stop_requested_ && std::isfinite(spec_.stop_time) && t >= spec_.stop_time - 1e-12) {
      stop_requested_ = stop_measuring_ = true;
      controller_.protective_stop(spec_.stop_category == 1 ? Controller::StopCategory::category_1
                                                           : Controller::StopCategory::category_2);
      const Telemetry& last = controller_.telemetry();
      r_.stop_time_bound = last.stop_time_bound;
      r_.stop_distance_bound = last.stop_distance_bound;
      r_.stop_distance = 0.0;
      stop_origin_ = t - dt;
      r_.stop_judged = spec_.plant_within_declared && spec_.plant_gravity_exact && spec_.noise_q == 0.0 &&
                       spec_.noise_qd == 0.0 && spec_.drop_probability == 0.0 && spec_.jitter == 0.0 &&
                       std::isfinite(r_.stop_time_bound) && std::isfinite(r_.stop_distance_bound);
    }
    if (stop_requested_ && !resumed_ && std::isfinite(spec_.resume_time) && t >= spec_.resume_time - 1e-12) {
      controller_.resume();
      resumed_ = true;
      if (stop_measuring_) {  // resumed before rest: nothing to hold it to
        stop_measuring_ = r_.stop_judged = false;
        r_.stop_distance = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }

  // The plant's TCP speed while the stop is measured: at rest below stop_rest_speed, then held to its bounds.
  void measure_stop(double t) {
    if (!stop_measuring_) return;
    data_.compute_all(plant_.q);
    stop_speed_ = (data_.jacobian.topRows<3>() * plant_.qd).norm();
    for (const Push& push : spec_.pushes)
      if (push.start <= t && push.end > t) r_.stop_judged = false;
    if (stop_speed_ >= spec_.params.stop_rest_speed) return;
    stop_measuring_ = false;
    r_.stop_time_to_rest = t - stop_origin_;
    if (!r_.stop_judged) return;
    if (r_.stop_time_to_rest > r_.stop_time_bound * (1.0 + 1e-9))
      violate(t, "the protective stop came to rest later than its reported time bound");
    else if (r_.stop_distance > r_.stop_distance_bound * (1.0 + 1e-9))
      violate(t, "the protective stop travelled farther than its reported distance bound");
  }

  // While the stop brakes: no power delivered (where the rate limit did not hold the torque), and what takes it
  // out of its bounds' assumptions.
  void check_stop(double t) {
    if (!stop_measuring_) return;
    const Telemetry& tel = controller_.telemetry();
    const StepStatus& st = tel.status;
    if (st.fault || st.gravity_limited || st.joint_limit_active || st.zone_active) r_.stop_judged = false;
    if (!st.stopping || st.fault || rate_held(st)) return;
    const double power = (tel.torque - tel.gravity_torque).dot(qd_meas_);
    if (power > 1e-9 * (1.0 + tel.torque.norm() * qd_meas_.norm())) violate(t, "the protective stop delivered power");
  }

  // A push acts at some time from t on.
  bool push_after(double t) const {
    for (const Push& p : spec_.pushes)
      if (p.end > t) return true;
    return false;
  }

  void measure() {
    q_meas_ = plant_.q;
    qd_meas_ = plant_.qd;
    if (spec_.noise_q > 0.0 || spec_.noise_qd > 0.0) {
      for (int i = 0; i < n_; ++i) {
        q_meas_(i) += spec_.noise_q * normal_(rng_);
        qd_meas_(i) += spec_.noise_qd * normal_(rng_);
      }
    }
  }

  // The pushes active at t: their sum, at the tip (the plant applies it through its own J_v at each substep).
  Eigen::Vector3d tip_force(double t) const {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (const Push& p : spec_.pushes)
      if (t >= p.start && t < p.end) f += p.force;
    return f;
  }

  // Longer than 60 lines: every promise judged on a controller step, each with its documented
  // exception next to it (a held period, the rate limit, a lighter plant), read as one list.
  // NOLINTNEXTLINE(readability-function-size)
  void check(double t) {
    const Telemetry& tel = controller_.telemetry();
    const ControllerParams& p = spec_.params;
    // The monitor's own numbers, or (monitor off) the controller's: T_k, E_tot and τ_oᵀq̇ of its record.
    const double T = spec_.monitor ? monitor_.kinetic_energy() : tel.kinetic_energy;
    const double E = spec_.monitor ? monitor_.total_energy() : tel.total_energy;
    const double P = spec_.monitor ? monitor_.delivered_power() : tel.delivered_power;
    r_.max_kinetic_energy = std::max(r_.max_kinetic_energy, T);
    r_.max_position_error = std::max(r_.max_position_error, std::isfinite(tel.position_error) ? tel.position_error : 0);
    if (tel.status.fault) ++r_.faults;
    // An overdraft beyond overdraft_tolerance latches energy_overdraft: the tank invariant broke (the balance
    // checks below pause at the first fault, so it is caught here).
    // After a period longer than the guard foresees (a dropped cycle or a stretched period) the fault is the
    // documented response (the deficit it leaves is beyond the tolerance the spec gives it): a protective stop,
    // counted in faults. After a nominal period it is a broken invariant.
    // The same after a step whose torque the rate limit held (documented: the held torque is billed to the tanks
    // even when they refused it, and an overdraft beyond the tolerance is this fault).
    if (tel.status.fault && tel.status.fault_code == Fault::energy_overdraft && !overdraft_seen_) {
      overdraft_seen_ = true;
      // On a plant lighter than declared the guard's foresight does not hold: the overdraft stop is its documented
      // response there (the inertia fallback is not an excuse on a plant within the declared range).
      if (stretched_ || rate_held_ || !spec_.plant_within_declared)
        expected_overdraft_from_ = last_step_time_;
      else
        violate(t, "tank deficit beyond overdraft_tolerance (energy_overdraft) after a nominal, unheld period");
    }
    rate_held_ = tel.status.torque_rate_limit_active;
    last_step_time_ = t;
    if (tel.status.contact) ++r_.contact_steps;
    // The torque-rate limit has priority over the power limits (a drive cannot follow a faster change): on a step
    // it held, what the power limits allow is measured apart (rate_held_excess), not held to them.
    const bool held = rate_held(tel.status);
    // On such a step the power measured (the monitor's, from the torque the drive sent) is still the controller's
    // own: the excuse covers the rate limit's priority, not a drive that adds power.
    if (held && P - tel.delivered_power > 1e-9 * (1.0 + std::abs(P)))
      violate(t, "delivered power above the controller's own while the rate limit held");
    if (p.energy_limit) {
      // The barriers' stored energy is part of what E_max bounds: the regimes split at T_k + V_b (identical without).
      const invariants::EnergyVerdict energy = invariants::check_energy(T, tel.barrier_energy, E, P, p.E_max);
      if (energy.below_limit) {
        r_.energy_over = std::max(r_.energy_over, energy.energy_excess);
        if (!energy.ok) violate(t, "E_tot above E_max");
      } else if (held) {
        r_.rate_held_excess = std::max(r_.rate_held_excess, tel.delivered_power);
      } else {
        r_.injected_above = std::max(r_.injected_above, energy.injected_power);
        if (!energy.ok) violate(t, "power delivered while T >= E_max");
      }
    }
    if (p.power_limit) {
      if (held) {
        r_.rate_held_excess = std::max(r_.rate_held_excess, tel.delivered_power - p.P_max);
      } else {
        const invariants::PowerVerdict power = invariants::check_power(P, p.P_max);
        r_.power_over = std::max(r_.power_over, power.power_excess);
        if (!power.ok) violate(t, "delivered power above P_max");
      }
    }
    if (p.tanks && r_.faults == 0) {  // a fault step is not billed: the balance holds between faults only
      const EnergyTanks& tanks = controller_.tanks();
      r_.lowest_tank = r_.steps == 0 ? tanks.energy().minCoeff() : std::min(r_.lowest_tank, tanks.energy().minCoeff());
      // The balance (invariants::tank_balance_error) with the controller's delivered energy Σ τ_o·Δq, and the
      // stored energy and the deficit as the telemetry reports them.
      const double err =
          invariants::tank_balance_error(tel.total_tank_energy, initial_total_, tel.delivered_energy,
                                         tanks.discarded().sum(), tel.total_tank_deficit, tanks.refilled().sum());
      r_.balance_error = std::max(r_.balance_error, err);
      if (err > 1e-9) violate(t, "tank balance off");
      // A deficit within overdraft_tolerance is the documented slack of a period longer than the guard foresees
      // (a dropped cycle); beyond it the controller faults (energy_overdraft), which is a violation here.
      r_.deficit = tanks.total_deficit();
      if (r_.deficit > p.overdraft_tolerance) violate(t, "tank deficit beyond overdraft_tolerance");
    }
    if (r_.faults == 0) check_limits_and_ledgers(t, tel, p);
    if (!tau_.allFinite()) violate(t, "non-finite torque");
  }

  // What the step promises beyond E_max and P_max, each checked where a mutation of the step would show:
  // the output limits, λ as large as the energy limit allows, the tanks never below zero, the telemetry's
  // deficit and the monitor's ledger equal to the tanks' own (dropped cycles included).
  void check_limits_and_ledgers(double t, const Telemetry& tel, const ControllerParams& p) {
    const EnergyTanks& tanks = controller_.tanks();
    if (p.tanks && tanks.energy().minCoeff() < 0.0) violate(t, "a tank below zero");
    if (p.tanks && std::abs(tel.total_tank_deficit - tanks.total_deficit()) > 1e-12)
      violate(t, "the telemetry's tank deficit differs from the tanks'");
    const StepStatus& st = tel.status;
    tau_o_ = tel.torque - tel.gravity_torque;
    if (p.torque_limit.size() == n_ &&
        ((tel.torque.array().abs() - p.torque_limit.array()) > 1e-9 * (1.0 + p.torque_limit.array())).any())
      violate(t, "torque beyond torque_limit");
    if (p.torque_rate_limit && has_tau_o_ && !st.torque_limit_active && !st.gravity_limited &&
        (tau_o_ - tau_o_previous_).cwiseAbs().maxCoeff() > *p.torque_rate_limit * p.period * (1.0 + 1e-9) + 1e-12)
      violate(t, "torque_o changed faster than torque_rate_limit");
    tau_o_previous_ = tau_o_;
    has_tau_o_ = true;
    // λ from its closed form: when the energy limit alone scales the spring (no power scaling, no contact
    // reaction lowering E_max, no protective stop releasing it, T below E_max), the scaled total energy is E_max
    // exactly, not below it (a category-2 stop's hold is held to it: its spring is under λ).
    const bool released = st.protective_stop && (st.stopping || spec_.stop_category == 1);
    if (p.energy_limit && st.energy_limit_active && !st.spring_power_limited && !st.speed_limit_active &&
        !st.contact_reaction_active && !st.contact && !released && tel.kinetic_energy + tel.barrier_energy < p.E_max &&
        std::abs(tel.total_energy - p.E_max) > 1e-9 * p.E_max)
      violate(t, "the energy limit scaled the spring below what E_max allows");
    // The independent monitor's ledger of delivered energy (the held torque billed over dropped periods) is the
    // controller's own.
    if (spec_.monitor && spec_.fault_power == 0.0) {
      const double mon = monitor_.report().delivered_energy, own = tel.delivered_energy;
      if (std::abs(mon - own) > 1e-9 * (1.0 + std::abs(own)))
        violate(t, "the monitor's delivered energy differs from the controller's");
    }
  }

  void violate(double t, const char* what) {
    if (r_.violated) return;
    r_.violated = true;
    r_.first_violation_time = t;
    r_.what = what;
  }

  EpisodeTrace* trace_;  // every period written here, or null
  const EpisodeSpec& spec_;
  int n_;
  std::shared_ptr<const RobotModel> model_;
  Controller controller_;
  EnergyMonitor monitor_;
  ExactPlant plant_;
  RobotData data_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Matrix4d start_pose_;
  double initial_total_ = 0;
  Eigen::VectorXd tau_, tau_ext_, q_meas_, qd_meas_, q_true_, tau_o_held_;
  bool after_fault_ = false, gravity_cut_after_fault_ = false;
  double fault_time_ = 0, kinetic_at_fault_ = 0;
  Eigen::VectorXd gravity_cut_;  // Ĝ − what was sent of it, N·m (nonzero where a torque limit cut it)
  double gravity_cut_work_ = 0, cut_work_at_fault_ = 0;  // J, that part's work on the plant
  Eigen::VectorXd tau_o_, tau_o_previous_;  // τ_o = τ − Ĝ of this step and of the last one the controller sent
  bool has_tau_o_ = false;
  bool stretched_ = false;  // a period since the controller's last step was dropped or longer than nominal
  bool rate_held_ = false;  // the controller's last step held its torque at the rate limit
  bool overdraft_seen_ = false;
  bool speed_armed_ = false;  // the TCP has been within tcp_speed_limit (the start may be faster)
  bool stop_requested_ = false, resumed_ = false;
  bool stop_measuring_ = false;  // the stop began and the TCP is not yet at rest (nor resumed)
  double stop_origin_ = 0, stop_speed_ = 0;
  VectorXb crossed_guarded_;  // per joint: past its limit since a step where a limit had priority over the barrier
  std::vector<std::pair<std::size_t, LinkFrame>> zone_frames_;  // each zone's link frames, resolved once
  double last_step_time_ = 0;                                   // s, of the controller's last step
  // s: from here on an energy_overdraft stop is the documented response to a held period (none: +inf)
  double expected_overdraft_from_ = std::numeric_limits<double>::infinity();
  EpisodeResult r_;
};

EpisodeResult run_traced(const RobotModel& model, const EpisodeSpec& spec, const RobotModel& plant,
                         EpisodeTrace* trace) {
  spec.validate(model.dof());
  if (plant.dof() != model.dof())
    throw InvalidParameter("plant",
                           "has " + std::to_string(plant.dof()) + " joints, the model " + std::to_string(model.dof()));
  if (spec.plant_payload) spec.plant_payload->validate();
  Episode episode(model, spec, plant, trace);
  return episode.run();
}

}  // namespace

EpisodeResult run_episode(const RobotModel& model, const EpisodeSpec& spec) {
  return run_episode(model, spec, model);
}

EpisodeResult run_episode(const RobotModel& model, const EpisodeSpec& spec, const RobotModel& plant) {
  return run_traced(model, spec, plant, nullptr);
}

EpisodeResult run_episode(const RobotModel& model, const EpisodeSpec& spec, const RobotModel& plant,
                          EpisodeTrace& trace) {
  trace = EpisodeTrace{};
  trace.dof = model.dof();
  return run_traced(model, spec, plant, &trace);
}

}  // namespace seaic
