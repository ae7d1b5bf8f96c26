// seaic: the controller, the independent monitor and a watchdog in one loop over a robot's link.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "seaic/control/controller.hpp"
#include "seaic/hw/latency.hpp"
#include "seaic/hw/robot_interface.hpp"
#include "seaic/model/robot_data.hpp"
#include "seaic/safety/energy_monitor.hpp"

namespace seaic::hw {

/// The loop's settings.
struct LoopConfig {
  /// Periods in a row without a state (the robot holds the last torque meanwhile) before the watchdog starts a
  /// protective stop; libfranka stops the robot itself after 20 lost packets.
  int hold_periods = 20;
  /// A state is missed when none came within (1 + wait_margin) periods of the last one.
  double wait_margin = 0.5;
  /// The category of every stop the loop starts (watchdog, degraded link, the robot leaving command mode).
  Controller::StopCategory stop_category = Controller::StopCategory::category_1;

  /// @throws InvalidParameter naming the field.
  void validate() const;
};

/// What one cycle did.
enum class CycleStatus : std::uint8_t {
  stepped,     ///< a state came; the controller stepped; its torque went out
  idle,        ///< a state came but the robot takes no torque (answered with none; the controller not stepped)
  missed,      ///< no state within the period: the robot holds the last torque
  link_error,  ///< the link failed
};

/// What the loop counted since start().
struct LoopCounters {
  std::uint64_t cycles = 0;
  std::uint64_t stepped = 0;
  std::uint64_t idle = 0;
  std::uint64_t missed = 0;              ///< periods without a state
  std::uint64_t longest_miss_run = 0;    ///< the most periods in a row without a state
  std::uint64_t watchdog_stops = 0;      ///< protective stops the watchdog started
  std::uint64_t degraded_stops = 0;      ///< protective stops for a degraded link or the robot leaving command mode
  std::uint64_t fault_steps = 0;         ///< steps in the controller's fault state
  std::uint64_t monitor_violations = 0;  ///< samples the independent monitor found in violation
  std::uint64_t send_failures = 0;
  std::uint64_t link_errors = 0;
};

/// One control loop over a RobotInterface:
///   1. wait for the robot's state (at most (1 + wait_margin) periods);
///   2. none: count the miss (the robot holds the last torque); after hold_periods in a row the watchdog starts a
///      protective stop (Controller::protective_stop), which every later state's step carries out;
///   3. a state the robot takes torque for: Controller::step(q, q̇), the independent EnergyMonitor on the same
///      sample and torque, send the torque; a degraded link (Commanding::degraded), or a robot that left command
///      mode after start(), latches a protective stop first. The loop never resumes a stop: that is the host's
///      decision (Controller::resume()).
/// cycle() and start() are noexcept and allocation-free; start() may wait long.
/// The robot, the controller and the monitor must outlive the loop; the loop calls the controller from its own
/// thread only (other threads publish through Controller::publish_params / publish_reference / protective_stop).
class ControlLoop {
 public:
  /// @param monitor the independent monitor, or null. @throws InvalidParameter("gravity_compensation") when the
  /// robot compensates gravity and the controller's params add it too; InvalidParameter("dof") when the sizes
  /// differ; InvalidParameter naming a LoopConfig field.
  ControlLoop(RobotInterface& robot, Controller& controller, EnergyMonitor* monitor, const LoopConfig& config = {});

  /// Waits up to `timeout` s for the first state the robot takes torque for (answering earlier ones with none),
  /// resets the controller and the monitor at its q, with `hold_first_pose` sets the controller's reference to the
  /// tip pose there (otherwise the host set one before), and answers that state with the first step.
  /// @return false on timeout or a link error.
  bool start(double timeout, bool hold_first_pose = true) noexcept;
  /// One cycle (see the class comment).
  CycleStatus cycle() noexcept;

  /// The last state received.
  const RobotState& state() const noexcept { return state_; }
  const LoopCounters& counters() const noexcept { return counters_; }
  /// Controller::step's duration, s.
  const LatencyHistogram& step_time() const noexcept { return step_time_; }
  /// From the state's arrival to the torque handed to the link (step, monitor, send), s.
  const LatencyHistogram& work_time() const noexcept { return work_time_; }
  /// |arrival − (previous arrival + period)| between consecutive states, s: the link's and the scheduler's jitter.
  const LatencyHistogram& arrival_jitter() const noexcept { return arrival_jitter_; }

 private:
  void step_and_send(double arrival) noexcept;
  void miss() noexcept;
  void latch_stop(std::uint64_t& counter) noexcept;

  RobotInterface& robot_;
  Controller& controller_;
  EnergyMonitor* monitor_;
  LoopConfig config_;
  RobotState state_;
  RobotData data_;  // the first pose's forward kinematics (start)
  Eigen::VectorXd zero_;
  LoopCounters counters_;
  LatencyHistogram step_time_, work_time_, arrival_jitter_;
  std::uint64_t miss_run_ = 0;
  double last_arrival_ = 0;
  bool started_ = false, has_arrival_ = false, stop_latched_ = false;
};

}  // namespace seaic::hw
