#include "seaic/hw/control_loop.hpp"

#include <cmath>

#include "seaic/errors.hpp"

namespace seaic::hw {

void LoopConfig::validate() const {
  if (!(hold_periods >= 1 && hold_periods <= 100000)) throw InvalidParameter("hold_periods", "must be in 1..100000");
  if (!(wait_margin >= 0.0 && wait_margin <= 1000.0)) throw InvalidParameter("wait_margin", "must be in [0, 1000]");
}

ControlLoop::ControlLoop(RobotInterface& robot, Controller& controller, EnergyMonitor* monitor,
                         const LoopConfig& config)
    : robot_(robot), controller_(controller), monitor_(monitor), config_(config), data_(controller.model()) {
  config.validate();
  if (robot.dof() != controller.dof())
    throw InvalidParameter("dof", "the robot has " + std::to_string(robot.dof()) + " joints, the controller's model " +
                                      std::to_string(controller.dof()));
  if (robot.compensates_gravity() && controller.params().gravity_compensation)
    throw InvalidParameter("gravity_compensation",
                           "must be off: the robot compensates gravity itself (it would be added twice)");
  state_.q = Eigen::VectorXd::Zero(robot.dof());
  state_.qd = Eigen::VectorXd::Zero(robot.dof());
  zero_ = Eigen::VectorXd::Zero(robot.dof());
}

bool ControlLoop::start(double timeout, bool hold_first_pose) noexcept {
  const double deadline = monotonic_seconds() + timeout;
  for (;;) {
    const double left = deadline - monotonic_seconds();
    if (!(left > 0.0)) return false;
    const WaitStatus w = robot_.wait_for_state(left, state_);
    if (w == WaitStatus::error) return ++counters_.link_errors, false;
    if (w != WaitStatus::state) continue;
    if (state_.commanding == Commanding::ready) break;
    robot_.send_torque(zero_);  // answered, with no torque, until the robot takes it
  }
  controller_.reset(state_.q);
  if (monitor_ != nullptr) monitor_->reset(state_.q);
  if (hold_first_pose) {
    // A q the model cannot take (not finite: the step faults on it anyway) leaves the reference as it was.
    if (data_.compute_forward_kinematics(state_.q)) controller_.set_reference(data_.tip_pose);
  }
  counters_ = LoopCounters{};
  step_time_.clear(), work_time_.clear(), arrival_jitter_.clear();
  miss_run_ = 0;
  started_ = true;
  has_arrival_ = false;
  stop_latched_ = false;
  step_and_send(monotonic_seconds());  // the first state is answered by the first step
  ++counters_.cycles;
  return true;
}

CycleStatus ControlLoop::cycle() noexcept {
  ++counters_.cycles;
  const double period = robot_.period();
  const double wait = std::isfinite(period) && period > 0.0 ? (1.0 + config_.wait_margin) * period : 0.1;
  const WaitStatus w = robot_.wait_for_state(wait, state_);
  const double arrival = monotonic_seconds();
  if (w == WaitStatus::error) return ++counters_.link_errors, CycleStatus::link_error;
  if (w == WaitStatus::timeout) return miss(), CycleStatus::missed;
  if (has_arrival_ && std::isfinite(period))
    arrival_jitter_.add(std::abs(arrival - (last_arrival_ + period * static_cast<double>(miss_run_ + 1))));
  last_arrival_ = arrival;
  has_arrival_ = true;
  miss_run_ = 0;
  if (state_.commanding == Commanding::off) {
    if (started_) latch_stop(counters_.degraded_stops);  // whatever comes back is braked first
    robot_.send_torque(zero_);
    ++counters_.idle;
    return CycleStatus::idle;
  }
  if (state_.commanding == Commanding::degraded) latch_stop(counters_.degraded_stops);
  step_and_send(arrival);
  return CycleStatus::stepped;
}

void ControlLoop::step_and_send(double arrival) noexcept {
  const double t0 = monotonic_seconds();
  const Eigen::VectorXd& torque = controller_.step(state_.q, state_.qd);
  step_time_.add(monotonic_seconds() - t0);
  const Telemetry& tel = controller_.telemetry();
  if (tel.status.fault) ++counters_.fault_steps;
  if (monitor_ != nullptr && !monitor_->update(state_.time, state_.q, state_.qd, torque, tel.potential_energy))
    ++counters_.monitor_violations;
  if (!robot_.send_torque(torque)) ++counters_.send_failures;
  work_time_.add(monotonic_seconds() - arrival);
  ++counters_.stepped;
}

void ControlLoop::miss() noexcept {
  ++counters_.missed;
  ++miss_run_;
  if (miss_run_ > counters_.longest_miss_run) counters_.longest_miss_run = miss_run_;
  // The robot holds the last torque until the next state: both the controller and the monitor bill that torque over
  // the whole gap at the next state (τ(k−1)·Δq), so neither is told anything here.
  if (miss_run_ == static_cast<std::uint64_t>(config_.hold_periods)) latch_stop(counters_.watchdog_stops);
}

void ControlLoop::latch_stop(std::uint64_t& counter) noexcept {
  if (stop_latched_) return;
  stop_latched_ = true;
  ++counter;
  controller_.protective_stop(config_.stop_category);
}

}  // namespace seaic::hw
